# eostab_add_library(AREA [PUBLIC deps...] [PRIVATE deps...] [SOURCES extra...])
#
# One static library per folder of src/ (its own src/AREA/CMakeLists.txt):
# the target eostab_AREA, alias eostab::AREA, built from src/AREA/*.cpp, its
# headers under include/eostab/AREA/. The links between them are the
# one-way data path of docs/architecture.md: a folder links only the folders
# below it, so an include that runs back up fails to link.
#
# Every area library is listed in the global property EOSTAB_LIBRARIES, so that
# the settings of one kind of build (position-independent code for the Python
# module, the fuzzers' instrumentation) reach all of them.
function(eostab_add_library area)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "PUBLIC;PRIVATE;SOURCES")
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  set(target eostab_${area})
  add_library(${target} STATIC ${sources} ${arg_SOURCES})
  add_library(eostab::${area} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${area})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE ${EOSTAB_WARNINGS})
  target_link_libraries(${target} PUBLIC ${arg_PUBLIC} PRIVATE ${arg_PRIVATE})
  if(EOSTAB_UNITY_BUILD_LIBRARY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${EOSTAB_UNITY_BATCH_SIZE})
  endif()
  # As a subproject, a library is built only when a target of the parent links it: a
  # program on eostab::analysis compiles neither the identification (Ceres) nor the tuner.
  if(NOT PROJECT_IS_TOP_LEVEL)
    set_target_properties(${target} PROPERTIES EXCLUDE_FROM_ALL ON)
  endif()
  set_property(GLOBAL APPEND PROPERTY EOSTAB_LIBRARIES ${target})
endfunction()

# The files of an area that only format results (reports, tables, figures'
# data): driver code in the sanitizer build (EOSTAB_SANITIZE_DRIVER_OPT), no
# simulation runs in them.
function(eostab_driver_sources)
  if(EOSTAB_SANITIZE)
    set_source_files_properties(${ARGN} PROPERTIES COMPILE_OPTIONS "${EOSTAB_SANITIZE_DRIVER_OPT}")
  endif()
endfunction()
