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
include(${CMAKE_CURRENT_SOURCE_DIR}/serve.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake OPTIONAL)
