# CMake toolchain file: bare-metal Cortex-M4F with hard float, Debian's
# gcc-arm-none-eabi + libnewlib-arm-none-eabi (+ libstdc++-arm-none-eabi-newlib).
#
#   cmake -S firmware -B build-fw --toolchain cmake/arm-none-eabi.cmake
#   (or: cmake --preset cortex-m4f)
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m4)

set(EOSTAB_ARM_PREFIX "arm-none-eabi-" CACHE STRING "prefix of the cross tools")
find_program(EOSTAB_ARM_GCC ${EOSTAB_ARM_PREFIX}gcc REQUIRED)
find_program(EOSTAB_ARM_GXX ${EOSTAB_ARM_PREFIX}g++ REQUIRED)
set(CMAKE_C_COMPILER ${EOSTAB_ARM_GCC})
set(CMAKE_CXX_COMPILER ${EOSTAB_ARM_GXX})
set(CMAKE_ASM_COMPILER ${EOSTAB_ARM_GCC})
find_program(CMAKE_OBJCOPY ${EOSTAB_ARM_PREFIX}objcopy)
find_program(CMAKE_SIZE ${EOSTAB_ARM_PREFIX}size)

# try_compile() cannot link a bare-metal executable without a linker script.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# -ffp-contract=off: no fused multiply-add, so that every float operation is the
# same IEEE operation as on the x86-64 host (SSE, no FMA) and the replay can be
# bit-identical. The FPv4-SP unit has VFMA, which GCC would otherwise use.
set(EOSTAB_ARM_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${EOSTAB_ARM_CPU_FLAGS} -ffp-contract=off -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT
    "${EOSTAB_ARM_CPU_FLAGS} -ffp-contract=off -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${EOSTAB_ARM_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "${EOSTAB_ARM_CPU_FLAGS} -nostartfiles --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
