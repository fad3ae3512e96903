cmake_minimum_required(VERSION 3.25)
project(eostab VERSION 0.2.0
  DESCRIPTION "Line-of-sight stabilization control for airborne electro-optical gimbals (I-NFTSMC + NDOB)"
  LANGUAGES C CXX)

# Targets (the same names whether eostab is installed, added with
# add_subdirectory or FetchContent; see docs/library.md):
#   eostab::core    header-only controller core, freestanding (no toml++, no threads, no heap)
#   eostab::ctrl    the C API (include/eostab/eostab_ctrl.h) over the core, a small static library
#   eostab::eostab  simulator, scenarios, metrics, sweeps, reports (static library)
# and the `eostab` program. As a subproject only the libraries the parent links are built, nothing else, no warning
# is an error and no global setting is changed: tests, benchmarks, fuzzers,
# -Werror and the program are on only when eostab is the top-level project.

include(GNUInstallDirs)

option(EOSTAB_BUILD_CLI "Build the eostab command-line program (needs CLI11)" ${PROJECT_IS_TOP_LEVEL})
option(EOSTAB_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(EOSTAB_BUILD_BENCH "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(EOSTAB_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(EOSTAB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(EOSTAB_WERROR "Treat compiler warnings as errors" ${PROJECT_IS_TOP_LEVEL})
option(EOSTAB_INSTALL "Generate the install rules (cmake --install)" ${PROJECT_IS_TOP_LEVEL})
option(EOSTAB_PYTHON "Build the Python module eostab (pybind11, docs/python.md)" OFF)
option(EOSTAB_UNITY_BUILD "Compile the program's, the tests' and the Python module's sources in batches (a unity build)" OFF)
# Not for a library that is installed: a pkg-config user links libeostab.a
# without Ceres and NLopt, which works only while the objects that need them
# are separate (a unity object that also holds what the user needs pulls them in).
option(EOSTAB_UNITY_BUILD_LIBRARY "The library's sources in batches too (the sanitizer and fuzzer builds)" OFF)
set(EOSTAB_UNITY_BATCH_SIZE 8 CACHE STRING "source files per batch of EOSTAB_UNITY_BUILD and EOSTAB_UNITY_BUILD_LIBRARY")
set(EOSTAB_GIT_COMMIT "" CACHE STRING
    "commit reported by --version when building without git metadata (a source tarball); empty: ask git")

# For eostab's own targets (directory scope: a parent project is not touched).
# Consumers get C++20 from the targets' compile features.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    message(STATUS "eostab: no CMAKE_BUILD_TYPE given, building Release")
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()

set(EOSTAB_WARNINGS "")
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(EOSTAB_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
  if(EOSTAB_WERROR)
    list(APPEND EOSTAB_WARNINGS -Werror)
  endif()
endif()
if(EOSTAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# The optimisation of the code that drives the library in the sanitizer build:
# the test files and the program's subcommand files (argument parsing, file
# output; the work is in the library, at the build type's level). -O0 compiles
# them in about 60 % of the time of -O1, under the same instrumentation.
set(EOSTAB_SANITIZE_DRIVER_OPT "" CACHE STRING
    "extra compile options of the tests and the program under EOSTAB_SANITIZE (e.g. -O0)")

# ---- eostab::core: header-only, freestanding ------------------------------
add_library(eostab_core INTERFACE)
add_library(eostab::core ALIAS eostab_core)
set_target_properties(eostab_core PROPERTIES EXPORT_NAME core)
target_include_directories(eostab_core INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(eostab_core INTERFACE cxx_std_20)

# ---- eostab::ctrl: the C API over core::Controller<float> ----------------
add_subdirectory(src/c_api)

# The Cortex-M4F build (preset cortex-m4f, cmake/arm-none-eabi.cmake): the
# core and the C API only, and, at the top level, the QEMU images of firmware/.
if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_NAME STREQUAL "Generic")
  if(PROJECT_IS_TOP_LEVEL)
    enable_testing()
    add_subdirectory(firmware)
  endif()
  return()
endif()

# ---- eostab::eostab: simulator, metrics, sweeps, reports -----------------
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(Ceres 2.1 REQUIRED)  # identification (src/ident): libceres-dev
find_package(NLopt REQUIRED)  # eostab tune: derivative-free optimisation (libnlopt-cxx-dev)
find_package(fmt REQUIRED)  # text tables (src/io/text.cpp): libfmt-dev; private
find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # header-only: the linear theory of src/freq/linear.cpp

# The version and the git commit: a generated source that changes only when
# the commit (or the dirty state) does; see cmake/eostab-build-info.cmake.
find_package(Git QUIET)
set(EOSTAB_BUILD_INFO_CPP "${CMAKE_CURRENT_BINARY_DIR}/generated/eostab_build_info.cpp")
set(_eostab_build_info_cmd "${CMAKE_COMMAND}" "-DEOSTAB_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}"
    "-DEOSTAB_OUTPUT=${EOSTAB_BUILD_INFO_CPP}" "-DEOSTAB_VERSION=${PROJECT_VERSION}"
    "-DEOSTAB_GIT=${GIT_EXECUTABLE}" "-DEOSTAB_GIT_COMMIT=${EOSTAB_GIT_COMMIT}"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/cmake/eostab-build-info.cmake")
execute_process(COMMAND ${_eostab_build_info_cmd} COMMAND_ERROR_IS_FATAL ANY)
add_custom_target(eostab_build_info COMMAND ${_eostab_build_info_cmd} BYPRODUCTS "${EOSTAB_BUILD_INFO_CPP}" VERBATIM)

# One static library per folder of src/ (src/CMakeLists.txt lists them from
# the ground floor up, cmake/eostab-library.cmake defines them), and
# eostab::eostab, all of them, for a program that wants the whole toolkit.
# A program that only simulates links eostab::sim (or eostab::analysis for the
# metrics) and needs neither Ceres nor NLopt (.ci/downstream.sh checks it).
set(EOSTAB_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/eostab")
cmake_path(ABSOLUTE_PATH CMAKE_INSTALL_BINDIR BASE_DIRECTORY "/eostab-prefix" OUTPUT_VARIABLE _eostab_bin)
cmake_path(ABSOLUTE_PATH EOSTAB_INSTALL_DATADIR BASE_DIRECTORY "/eostab-prefix" OUTPUT_VARIABLE _eostab_data)
cmake_path(RELATIVE_PATH _eostab_data BASE_DIRECTORY "${_eostab_bin}" OUTPUT_VARIABLE EOSTAB_BIN_TO_DATA_DIR)
include(cmake/eostab-library.cmake)
add_subdirectory(src)
get_property(EOSTAB_LIBRARIES GLOBAL PROPERTY EOSTAB_LIBRARIES)
add_library(eostab INTERFACE)
add_library(eostab::eostab ALIAS eostab)
set_target_properties(eostab PROPERTIES EXPORT_NAME eostab)
target_link_libraries(eostab INTERFACE ${EOSTAB_LIBRARIES})

if(EOSTAB_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  file(GLOB EOSTAB_APP_SOURCES CONFIGURE_DEPENDS app/*.cpp)
  add_executable(eostab_cli ${EOSTAB_APP_SOURCES})
  set_target_properties(eostab_cli PROPERTIES OUTPUT_NAME eostab)
  target_compile_options(eostab_cli PRIVATE ${EOSTAB_WARNINGS})
  target_link_libraries(eostab_cli PRIVATE eostab CLI11::CLI11 fmt::fmt)
  if(EOSTAB_UNITY_BUILD)
    set_target_properties(eostab_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${EOSTAB_UNITY_BATCH_SIZE})
  endif()
  if(EOSTAB_SANITIZE)
    target_compile_options(eostab_cli PRIVATE ${EOSTAB_SANITIZE_DRIVER_OPT})
  endif()
  # The build tree's program finds the scenarios of this source tree through
  # a locator next to it (kDataDirLocator); it is never installed.
  file(GENERATE OUTPUT "$<TARGET_FILE_DIR:eostab_cli>/eostab-data-dir.txt"
       CONTENT "${CMAKE_CURRENT_SOURCE_DIR}\n")
  add_subdirectory(src/serve)  # eostab serve: the page server's own library (cpp-httplib)
endif()

if(EOSTAB_BUILD_TESTS)
  if(NOT EOSTAB_BUILD_CLI)
    message(FATAL_ERROR "EOSTAB_BUILD_TESTS needs EOSTAB_BUILD_CLI=ON (the suite runs the eostab program)")
  endif()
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
if(EOSTAB_PYTHON)
  add_subdirectory(python)
endif()

if(EOSTAB_INSTALL)
  include(cmake/eostab-install.cmake)
endif()
