# Cross build for a Cortex-M7 with a double-precision FPU (FPv5-D16), bare metal: Arm's GNU
# toolchain as Debian packages it (gcc-arm-none-eabi, libnewlib-arm-none-eabi,
# libstdc++-arm-none-eabi-newlib), newlib-nano, no exceptions, no RTTI. The project then builds
# the real-time core and the firmware example (cpp/examples/firmware); ctest runs the image on
# QEMU's MPS2-AN500 board (a Cortex-M7 FPGA image), its output through semihosting.
#
#   cmake -S . -B build-m7 -G Ninja \
#     -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/arm-none-eabi-cortex-m7.cmake -DCMAKE_PREFIX_PATH=...
#
# Eigen (header-only) is the host's: packages and headers are searched on the host too.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
# No operating system to link a test program against: the compiler checks build a library.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(_strideplan_m7 "-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb")
# One section per function and object, so that the linker drops what the image does not call
# (--gc-sections), e.g. load_table's file reader.
set(_strideplan_sections "-ffunction-sections -fdata-sections")
set(CMAKE_C_FLAGS_INIT "${_strideplan_m7} ${_strideplan_sections}")
set(CMAKE_CXX_FLAGS_INIT "${_strideplan_m7} ${_strideplan_sections} -fno-exceptions -fno-rtti")
set(CMAKE_ASM_FLAGS_INIT "${_strideplan_m7}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "--specs=nano.specs --specs=nosys.specs -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH /usr/lib/arm-none-eabi)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# `<emulator> image.elf`: the board boots the ELF, semihosting writes to stdout and ends QEMU
# with the program's exit status (0 or 1).
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-system-arm -M mps2-an500 -nographic -semihosting -kernel)
