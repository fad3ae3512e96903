# Firmware-related host targets, included by tests/CMakeLists.txt.
#
#  * eostab_record_replay (firmware/tools/): records the QEMU replay vectors.
#  * eostab_no_alloc_tests: tests/test_no_alloc.cpp built on its own with the
#    malloc/calloc/realloc/free interposers switched on, so that C-level heap
#    use is counted too (the same file is also part of eostab_tests, where it
#    counts operator new/delete only).
add_subdirectory(${PROJECT_SOURCE_DIR}/firmware/tools ${PROJECT_BINARY_DIR}/firmware-tools)

add_executable(eostab_no_alloc_tests ${CMAKE_CURRENT_SOURCE_DIR}/test_no_alloc.cpp)
target_compile_options(eostab_no_alloc_tests PRIVATE ${EOSTAB_WARNINGS})
target_link_libraries(eostab_no_alloc_tests PRIVATE eostab eostab_ctrl GTest::gtest GTest::gtest_main)
if(NOT EOSTAB_SANITIZE)
  # Interposing malloc clashes with the sanitizers' own allocator.
  target_compile_definitions(eostab_no_alloc_tests PRIVATE EOSTAB_COUNT_MALLOC=1)
endif()
gtest_discover_tests(eostab_no_alloc_tests TEST_PREFIX "malloc_hooked." DISCOVERY_TIMEOUT 60)
