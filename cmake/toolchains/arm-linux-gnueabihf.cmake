# A 32-bit Arm Linux computer with a hardware FPU (Raspberry Pi 2/3 on 32-bit Debian,
# BeagleBone, i.MX 6): Debian's g++-arm-linux-gnueabihf; tests run under qemu-arm. docs/robot.md.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(PANSERVO_TRIPLE arm-linux-gnueabihf)
include(${CMAKE_CURRENT_LIST_DIR}/linux-common.cmake)
# GCC's note that GCC 7.1 changed how some structures are passed on 32-bit Arm concerns only
# mixing objects built by GCC older than 7.1: not this build.
set(CMAKE_CXX_FLAGS_INIT "-Wno-psabi")
