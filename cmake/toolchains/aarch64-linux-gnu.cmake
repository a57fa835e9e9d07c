# Cross build for 64-bit ARM Linux with Debian's cross compiler (g++-aarch64-linux-gnu); ctest
# and add_custom_command run the target's programs under qemu-user (qemu-user, Debian's
# package), with the cross glibc as its library root.
#
#   cmake -S . -B build-aarch64 -G Ninja \
#     -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake -DCMAKE_PREFIX_PATH=...
#
# Header-only dependencies (Eigen from a cmeel prefix or /usr, doctest from doctest-dev) are the
# host's: packages and headers are searched on the host as well as in the target root; libraries
# and programs only in the target root and on the host respectively. (Debian's cross compiler
# searches the host's /usr/include last, after the target's own headers: doctest is found there.)
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(STRIDEPLAN_CROSS_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${STRIDEPLAN_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${STRIDEPLAN_CROSS_TRIPLE}-g++)

set(CMAKE_FIND_ROOT_PATH /usr/${STRIDEPLAN_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

set(CMAKE_CROSSCOMPILING_EMULATOR qemu-${CMAKE_SYSTEM_PROCESSOR} -L /usr/${STRIDEPLAN_CROSS_TRIPLE})
