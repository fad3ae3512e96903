find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB EOSTAB_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# tests/hostile/: the hostile cases of issue 20, one group per class of the
# probe. Appended after the others, so that the unity batches of those stay as
# they were (their files' file-local helpers may share names).
file(GLOB EOSTAB_HOSTILE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hostile/test_*.cpp)
list(APPEND EOSTAB_TEST_SOURCES ${EOSTAB_HOSTILE_SOURCES})
add_executable(eostab_tests ${EOSTAB_TEST_SOURCES})
target_compile_options(eostab_tests PRIVATE ${EOSTAB_WARNINGS})
# The test program's own code (fixtures, expectations, independent references)
# at another level than the build type's, e.g. -O1 in .ci/release.sh: it
# compiles in about 3/4 of the time of -O3, and what it tests (the libraries,
# the core's headers it instantiates, the program it runs) is unchanged; without
# -ffast-math or FMA contraction no result depends on the level.
set(EOSTAB_TESTS_OPT "" CACHE STRING "extra compile options of the test program outside EOSTAB_SANITIZE (e.g. -O1)")
if(NOT EOSTAB_SANITIZE)
  target_compile_options(eostab_tests PRIVATE ${EOSTAB_TESTS_OPT})
endif()
if(EOSTAB_UNITY_BUILD)
  set_target_properties(eostab_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${EOSTAB_UNITY_BATCH_SIZE})
  # Compiled alone: Eigen's product kernels do not survive the other test files'
  # declarations in one unity blob (test_step_info.cpp), and these files kept
  # out leave the other files' batches as they were (two of them define the
  # same helper in an anonymous namespace, test_serve_api.cpp and test_theory.cpp).
  set_source_files_properties(test_step_info.cpp test_log_reader.cpp test_identify_errors.cpp test_cli_logs.cpp
                              PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  # The batch engine's tests (issue 26) alone too: the other files' batches stay as they were.
  set_source_files_properties(test_batch.cpp test_batch_accuracy.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
target_link_libraries(eostab_tests PRIVATE eostab eostab_ctrl GTest::gtest GTest::gtest_main Eigen3::Eigen)
# bench/bare_loop.hpp: the benchmarks' independent yardstick, checked against the simulator (test_bare_loop.cpp).
target_include_directories(eostab_tests PRIVATE ${PROJECT_SOURCE_DIR}/bench)
# Test-only paths into the source tree (the library and program have none).
target_compile_definitions(eostab_tests PRIVATE
  EOSTAB_CLI_PATH="$<TARGET_FILE:eostab_cli>"
  EOSTAB_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios"
  EOSTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  EOSTAB_TEST_PROJECT_VERSION="${PROJECT_VERSION}"
  EOSTAB_TEST_GIT="${GIT_EXECUTABLE}")
add_dependencies(eostab_tests eostab_cli)
gtest_discover_tests(eostab_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
# The git commit of --version: tarball, vendored, clean, dirty, given.
add_test(NAME build_info_script
         COMMAND ${CMAKE_COMMAND} "-DSCRIPT=${PROJECT_SOURCE_DIR}/cmake/eostab-build-info.cmake"
                 "-DGIT=${GIT_EXECUTABLE}" "-DWORK=${CMAKE_CURRENT_BINARY_DIR}/build-info-check"
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/check_build_info.cmake")
# Outputs against docs/schema/ (python3-jsonschema, pandas) and `eostab metrics`
# against an independent numpy implementation of python-control's step_info
# definitions: Debian's /usr/bin/python3 (scripts/deps.sh installs its packages).
if(EXISTS /usr/bin/python3)
  add_test(NAME output_schemas
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/validate_outputs.py $<TARGET_FILE:eostab_cli>
                   ${PROJECT_SOURCE_DIR}/scenarios ${PROJECT_SOURCE_DIR}/docs/schema
                   ${CMAKE_CURRENT_BINARY_DIR}/output-schemas)
  add_test(NAME step_info_reference
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/step_info_reference.py $<TARGET_FILE:eostab_cli>
                   ${CMAKE_CURRENT_BINARY_DIR}/step-info)
  set_tests_properties(output_schemas step_info_reference PROPERTIES TIMEOUT 300)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/firmware.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/serve.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake OPTIONAL)
# GCC 12 reports false -Wmaybe-uninitialized warnings inside <regex>'s
# std::function (libstdc++ code, not ours) in test files that use std::regex;
# with the sanitizers' instrumentation it does so in more of them (GCC's manual
# warns that -fsanitize makes this warning unreliable). The library and the
# program keep the warning as an error in every build.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  if(EOSTAB_SANITIZE)
    target_compile_options(eostab_tests PRIVATE -Wno-maybe-uninitialized ${EOSTAB_SANITIZE_DRIVER_OPT})
  else()
    set_source_files_properties(test_package.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")
  endif()
endif()
# test_cli_tune.cpp compiles the tuned_params.h that `eostab tune` writes as C99
# against the C API of the library.
set(EOSTAB_TEST_C_FLAGS "")
if(EOSTAB_SANITIZE)
  set(EOSTAB_TEST_C_FLAGS "-fsanitize=address,undefined")
endif()
target_compile_definitions(eostab_tests PRIVATE
  EOSTAB_C_COMPILER="${CMAKE_C_COMPILER}" EOSTAB_CXX_COMPILER="${CMAKE_CXX_COMPILER}"
  EOSTAB_INCLUDE_DIR="${PROJECT_SOURCE_DIR}/include" EOSTAB_LIBRARY="$<TARGET_FILE:eostab_ctrl>"
  EOSTAB_TEST_C_FLAGS="${EOSTAB_TEST_C_FLAGS}")
