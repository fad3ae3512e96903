# Host tools of the firmware build: eostab_record_replay.
#
# Two ways in:
#  * from the host build (tests/firmware.cmake adds this directory): links the
#    host library target `eostab`;
#  * stand-alone, as the ExternalProject of firmware/CMakeLists.txt during the
#    cross build: builds the host library's sources (src/*.cpp, src/*/*.cpp)
#    itself, so the Cortex-M4F build needs nothing configured beforehand.
cmake_minimum_required(VERSION 3.20)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  project(eostab_firmware_tools LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
endif()

get_filename_component(EOSTAB_FW_TOOLS_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

if(NOT TARGET eostab)
  find_package(tomlplusplus REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(Threads REQUIRED)
  file(GLOB _eostab_host_sources CONFIGURE_DEPENDS
       "${EOSTAB_FW_TOOLS_ROOT}/src/*.cpp" "${EOSTAB_FW_TOOLS_ROOT}/src/*/*.cpp")
  add_library(eostab_fw_host_lib STATIC ${_eostab_host_sources})
  target_include_directories(eostab_fw_host_lib PUBLIC "${EOSTAB_FW_TOOLS_ROOT}/include")
  target_link_libraries(eostab_fw_host_lib PUBLIC tomlplusplus::tomlplusplus
                        nlohmann_json::nlohmann_json Threads::Threads)
  target_compile_definitions(eostab_fw_host_lib PUBLIC EOSTAB_VERSION="0.0.0"
                             EOSTAB_SOURCE_DIR="${EOSTAB_FW_TOOLS_ROOT}")
  set(_eostab_lib eostab_fw_host_lib)
else()
  set(_eostab_lib eostab)
endif()

add_executable(eostab_record_replay record_replay.cpp)
target_link_libraries(eostab_record_replay PRIVATE ${_eostab_lib})
target_include_directories(eostab_record_replay PRIVATE "${EOSTAB_FW_TOOLS_ROOT}/include")
if(DEFINED EOSTAB_WARNINGS)
  target_compile_options(eostab_record_replay PRIVATE ${EOSTAB_WARNINGS})
elseif(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(eostab_record_replay PRIVATE -Wall -Wextra -Wpedantic -Wconversion
                         -Wno-sign-conversion -Werror)
endif()
