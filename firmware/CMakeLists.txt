# eostab firmware: the controller core cross-built for a Cortex-M4F with hard
# float, a QEMU mps2-an386 replay test and the 1 kHz example.
#
# Stand-alone (what .ci/firmware.sh does):
#   cmake -S firmware -B build-fw --toolchain cmake/arm-none-eabi.cmake
#   cmake --build build-fw -j2 && ctest --test-dir build-fw --output-on-failure
# or from the top level: cmake --preset cortex-m4f (see CMakePresets.json).
#
# The replay vectors are generated at build time by the host program
# eostab_record_replay (firmware/tools/). Give its path in
# EOSTAB_REPLAY_RECORDER, or leave it empty and it is built here for the host
# with ExternalProject (host compiler, the host library's sources).
cmake_minimum_required(VERSION 3.20)

if(NOT CMAKE_PROJECT_NAME OR CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  project(eostab_firmware LANGUAGES C CXX)
endif()

if(NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "firmware/ is the bare-metal build: configure it with "
                      "--toolchain cmake/arm-none-eabi.cmake (or the cortex-m4f preset)")
endif()

get_filename_component(EOSTAB_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
set(EOSTAB_REPLAY_SCENARIO "${EOSTAB_ROOT}/scenarios/sine-disturbed.toml"
    CACHE FILEPATH "scenario whose host simulation is replayed under QEMU")
set(EOSTAB_REPLAY_RECORDER "" CACHE FILEPATH
    "host eostab_record_replay executable (empty: build it with ExternalProject)")
set(EOSTAB_REPLAY_MAX_TICKS 40000 CACHE STRING
    "control ticks replayed per controller of the scenario (sine-disturbed runs at 10 kHz: 40000 = 4 s; ~24 B each)")
set(EOSTAB_REPLAY_REGISTRY_TICKS 15000 CACHE STRING
    "control ticks replayed for each law of the registry the scenario has none of (run with its defaults)")
set(EOSTAB_QEMU "qemu-system-arm" CACHE STRING "QEMU system emulator for Arm")
set(EOSTAB_HOST_CC "cc" CACHE STRING "host C compiler for the recorder")
set(EOSTAB_HOST_CXX "c++" CACHE STRING "host C++ compiler for the recorder")

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

set(EOSTAB_FW_WARNINGS -Wall -Wextra -Werror -Wshadow -Wdouble-promotion -Wconversion
                       -Wno-sign-conversion)
# The CPU and float-model flags also come from the toolchain's *_FLAGS_INIT;
# repeat them per target so that a user's CMAKE_C_FLAGS cannot drop them.
set(EOSTAB_FW_CPU_FLAGS -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard)
add_compile_options(${EOSTAB_FW_CPU_FLAGS} -ffp-contract=off -ffunction-sections -fdata-sections)
add_link_options(${EOSTAB_FW_CPU_FLAGS})
set(EOSTAB_REPLAY_TOL_REL "1e-6" CACHE STRING
    "replay tolerance: |du| <= TOL * (|u_host| + 1 V) when not bit-identical")
set(EOSTAB_FW_LINKER_SCRIPT "${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld")

# The C API over core::Controller<float>: the part a firmware project links.
add_library(eostab_ctrl_fw STATIC "${EOSTAB_ROOT}/src/c_api/c_api.cpp")
target_include_directories(eostab_ctrl_fw PUBLIC "${EOSTAB_ROOT}/include")
target_compile_options(eostab_ctrl_fw PRIVATE ${EOSTAB_FW_WARNINGS} -fno-exceptions -fno-rtti)

# Startup code, vector table, semihosting.
add_library(eostab_fw_board STATIC startup.c semihost.c)
target_include_directories(eostab_fw_board PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_options(eostab_fw_board PRIVATE ${EOSTAB_FW_WARNINGS})

function(eostab_fw_image name)
  add_executable(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  target_compile_options(${name} PRIVATE ${EOSTAB_FW_WARNINGS})
  # libm last: powf/expf/expm1f/tanhf come from newlib's libm.
  target_link_libraries(${name} PRIVATE eostab_ctrl_fw eostab_fw_board m)
  target_link_options(${name} PRIVATE -T "${EOSTAB_FW_LINKER_SCRIPT}"
                      "-Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map")
  set_property(TARGET ${name} APPEND PROPERTY LINK_DEPENDS "${EOSTAB_FW_LINKER_SCRIPT}")
  add_custom_command(TARGET ${name} POST_BUILD
                     COMMAND ${CMAKE_SIZE} "$<TARGET_FILE:${name}>"
                     COMMENT "arm-none-eabi-size ${name}.elf")
endfunction()

# ---- Replay vectors, generated at build time from a host simulation -------
if(EOSTAB_REPLAY_RECORDER)
  set(_recorder "${EOSTAB_REPLAY_RECORDER}")
  set(_recorder_dep "${EOSTAB_REPLAY_RECORDER}")
else()
  # Build the recorder for the host (host compiler, no toolchain file) from
  # firmware/tools, which adds eostab's libraries as a subproject.
  include(ExternalProject)
  set(_host_bin "${CMAKE_CURRENT_BINARY_DIR}/host-tools")
  ExternalProject_Add(eostab_host_tools
    SOURCE_DIR "${EOSTAB_ROOT}/firmware/tools"
    BINARY_DIR "${_host_bin}"
    CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DCMAKE_TOOLCHAIN_FILE=
               -DCMAKE_C_COMPILER=${EOSTAB_HOST_CC} -DCMAKE_CXX_COMPILER=${EOSTAB_HOST_CXX}
    BUILD_COMMAND ${CMAKE_COMMAND} --build "${_host_bin}" --target eostab_record_replay
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    BUILD_BYPRODUCTS "${_host_bin}/eostab_record_replay")
  set(_recorder "${_host_bin}/eostab_record_replay")
  set(_recorder_dep eostab_host_tools "${_recorder}")
endif()

set(_vectors "${CMAKE_CURRENT_BINARY_DIR}/replay_vectors.c")
add_custom_command(
  OUTPUT "${_vectors}"
  COMMAND "${_recorder}" "${EOSTAB_REPLAY_SCENARIO}" "${_vectors}"
          --max-ticks ${EOSTAB_REPLAY_MAX_TICKS} --registry-ticks ${EOSTAB_REPLAY_REGISTRY_TICKS}
  DEPENDS ${_recorder_dep} "${EOSTAB_REPLAY_SCENARIO}"
  COMMENT "Recording replay vectors from a host simulation of ${EOSTAB_REPLAY_SCENARIO}"
  VERBATIM)

eostab_fw_image(eostab_replay replay_main.c "${_vectors}")
target_compile_definitions(eostab_replay PRIVATE "EOSTAB_REPLAY_TOL_REL=((float)(${EOSTAB_REPLAY_TOL_REL}))")
# The generated data is one big initializer: no -Wconversion noise to vet there.
set_source_files_properties("${_vectors}" PROPERTIES COMPILE_OPTIONS "-Wno-conversion")

# ---- The 1 kHz example ------------------------------------------------------
eostab_fw_image(eostab_example
  "${EOSTAB_ROOT}/examples/firmware/main.c"
  "${EOSTAB_ROOT}/examples/firmware/board_stub.c")
target_include_directories(eostab_example PRIVATE "${EOSTAB_ROOT}/examples/firmware")

# ---- Sizes ------------------------------------------------------------------
add_custom_target(fw_size ALL
  COMMAND ${CMAKE_SIZE} -t "$<TARGET_FILE:eostab_ctrl_fw>"
  COMMAND ${CMAKE_SIZE} "$<TARGET_FILE:eostab_example>" "$<TARGET_FILE:eostab_replay>"
  DEPENDS eostab_ctrl_fw eostab_example eostab_replay
  COMMENT "Sizes: the C API + core (library), the example image, the replay image")

# ---- Run under QEMU -----------------------------------------------------------
# -icount shift=0: one instruction = 1 ns of virtual time, so SysTick counts
# instructions (deterministic, independent of the host's speed).
set(EOSTAB_QEMU_ARGS -M mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial none
                     -semihosting-config enable=on,target=native -icount shift=0,sleep=off)
enable_testing()
add_test(NAME qemu_replay
         COMMAND ${EOSTAB_QEMU} ${EOSTAB_QEMU_ARGS} -kernel "$<TARGET_FILE:eostab_replay>")
# Pass = exit status 0 (SYS_EXIT ApplicationExit); the image exits non-zero on
# any mismatch, and the output is also checked for the failure words.
set_tests_properties(qemu_replay PROPERTIES TIMEOUT 600
                     FAIL_REGULAR_EXPRESSION "REPLAY FAIL|MISMATCH|init failed")
add_test(NAME qemu_example
         COMMAND ${EOSTAB_QEMU} ${EOSTAB_QEMU_ARGS} -kernel "$<TARGET_FILE:eostab_example>")
set_tests_properties(qemu_example PROPERTIES TIMEOUT 300 FAIL_REGULAR_EXPRESSION "EXAMPLE FAIL")
