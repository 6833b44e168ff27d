# A 64-bit Arm Linux computer (Raspberry Pi 4/5, Jetson, i.MX 8): Debian's
# g++-aarch64-linux-gnu; tests run under qemu-user (qemu-aarch64). docs/robot.md.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(PANSERVO_TRIPLE aarch64-linux-gnu)
include(${CMAKE_CURRENT_LIST_DIR}/linux-common.cmake)
