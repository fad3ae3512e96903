file(GLOB EOSTAB_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${EOSTAB_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${EOSTAB_WARNINGS})
  target_link_libraries(${name} PRIVATE eostab eostab_ctrl benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE EOSTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")  # the shipped scenarios
endforeach()
# The bare loop as a whole process: the yardstick of `eostab run` (docs/performance.md).
add_executable(eostab_bare_loop bare_loop_main.cpp)
set_target_properties(eostab_bare_loop PROPERTIES OUTPUT_NAME eostab-bare-loop)
target_compile_options(eostab_bare_loop PRIVATE ${EOSTAB_WARNINGS})
target_link_libraries(eostab_bare_loop PRIVATE eostab)
