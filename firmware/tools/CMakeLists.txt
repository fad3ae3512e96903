# Host tools of the firmware build: eostab_record_replay.
#
# Two ways in:
#  * from the host build (tests/firmware.cmake adds this directory): links the
#    host library targets `eostab` and `eostab_ctrl`;
#  * stand-alone (cmake -S firmware/tools): adds the eostab project itself as a
#    subproject (only its libraries are built then) and links the same targets.
cmake_minimum_required(VERSION 3.25)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  project(eostab_firmware_tools LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
endif()

get_filename_component(EOSTAB_FW_TOOLS_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

if(NOT TARGET eostab::eostab)
  add_subdirectory("${EOSTAB_FW_TOOLS_ROOT}" "${CMAKE_CURRENT_BINARY_DIR}/eostab")
endif()

add_executable(eostab_record_replay record_replay.cpp)
target_link_libraries(eostab_record_replay PRIVATE eostab::eostab eostab::ctrl)
if(DEFINED EOSTAB_WARNINGS)
  target_compile_options(eostab_record_replay PRIVATE ${EOSTAB_WARNINGS})
elseif(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(eostab_record_replay PRIVATE -Wall -Wextra -Wpedantic -Wconversion
                         -Wno-sign-conversion -Werror)
endif()
