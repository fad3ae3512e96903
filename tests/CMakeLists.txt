find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB EOSTAB_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(eostab_tests ${EOSTAB_TEST_SOURCES})
target_compile_options(eostab_tests PRIVATE ${EOSTAB_WARNINGS})
target_link_libraries(eostab_tests PRIVATE eostab GTest::gtest GTest::gtest_main)
target_compile_definitions(eostab_tests PRIVATE
  EOSTAB_CLI_PATH="$<TARGET_FILE:eostab_cli>"
  EOSTAB_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
add_dependencies(eostab_tests eostab_cli)
gtest_discover_tests(eostab_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
include(${CMAKE_CURRENT_SOURCE_DIR}/firmware.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake OPTIONAL)
# test_cli_tune.cpp compiles the tuned_params.h that `eostab tune` writes as C99
# against the C API of the library.
set(EOSTAB_TEST_C_FLAGS "")
if(EOSTAB_SANITIZE)
  set(EOSTAB_TEST_C_FLAGS "-fsanitize=address,undefined")
endif()
target_compile_definitions(eostab_tests PRIVATE
  EOSTAB_C_COMPILER="${CMAKE_C_COMPILER}" EOSTAB_CXX_COMPILER="${CMAKE_CXX_COMPILER}"
  EOSTAB_INCLUDE_DIR="${PROJECT_SOURCE_DIR}/include" EOSTAB_LIBRARY="$<TARGET_FILE:eostab>"
  EOSTAB_TEST_C_FLAGS="${EOSTAB_TEST_C_FLAGS}")
