cmake_minimum_required(VERSION 3.25)
project(eostab VERSION 0.1.0 LANGUAGES C CXX)

# The Cortex-M4F build (preset cortex-m4f, cmake/arm-none-eabi.cmake) builds only
# the freestanding core, the C API and the QEMU images.
if(CMAKE_CROSSCOMPILING)
  enable_testing()
  add_subdirectory(firmware)
  return()
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(EOSTAB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(EOSTAB_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(EOSTAB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(EOSTAB_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

set(EOSTAB_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror)
if(EOSTAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

file(GLOB EOSTAB_LIB_SOURCES CONFIGURE_DEPENDS src/*.cpp src/*/*.cpp)
list(FILTER EOSTAB_LIB_SOURCES EXCLUDE REGEX "/src/serve/")  # its own library: cmake/serve.cmake
add_library(eostab STATIC ${EOSTAB_LIB_SOURCES})
target_include_directories(eostab PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(eostab PRIVATE ${EOSTAB_WARNINGS})
target_link_libraries(eostab PUBLIC tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(eostab PUBLIC EOSTAB_VERSION="${PROJECT_VERSION}"
  EOSTAB_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

file(GLOB EOSTAB_APP_SOURCES CONFIGURE_DEPENDS app/*.cpp)
add_executable(eostab_cli ${EOSTAB_APP_SOURCES})
set_target_properties(eostab_cli PROPERTIES OUTPUT_NAME eostab)
target_compile_options(eostab_cli PRIVATE ${EOSTAB_WARNINGS})
target_link_libraries(eostab_cli PRIVATE eostab CLI11::CLI11)
include(cmake/serve.cmake)

if(EOSTAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(EOSTAB_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
if(EOSTAB_FUZZ)
  add_subdirectory(fuzz)
endif()
