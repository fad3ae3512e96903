# eostab::ctrl: the C API over core::Controller<float>. Built without
# exceptions and RTTI, as on the Cortex-M4F (firmware/), so a C program links
# it with the C compiler and libm alone. The core is a private (build-time)
# dependency: C users see only eostab/eostab_ctrl.h.
add_library(eostab_ctrl STATIC c_api.cpp)
add_library(eostab::ctrl ALIAS eostab_ctrl)
set_target_properties(eostab_ctrl PROPERTIES EXPORT_NAME ctrl)
target_include_directories(eostab_ctrl PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(eostab_ctrl PRIVATE eostab_core)
target_compile_options(eostab_ctrl PRIVATE ${EOSTAB_WARNINGS})
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(eostab_ctrl PRIVATE -fno-exceptions -fno-rtti)
endif()
if(UNIX)
  target_link_libraries(eostab_ctrl PUBLIC m)  # powf, expf, expm1f, tanhf
endif()
