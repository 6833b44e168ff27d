# The part of the Linux cross toolchain files they share (PANSERVO_TRIPLE set by the caller).
set(CMAKE_C_COMPILER ${PANSERVO_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${PANSERVO_TRIPLE}-g++)
set(CMAKE_FIND_ROOT_PATH /usr/${PANSERVO_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# Eigen is header-only: its config from the build machine.
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen's CMake config (header-only)")
# ctest (and gtest_discover_tests) run the target's programs through qemu-user, with the
# target's C and C++ libraries from Debian's cross packages.
if(PANSERVO_TRIPLE STREQUAL "aarch64-linux-gnu")
  set(qemu qemu-aarch64)
else()
  set(qemu qemu-arm)
endif()
set(CMAKE_CROSSCOMPILING_EMULATOR ${qemu} -L /usr/${PANSERVO_TRIPLE} CACHE STRING "")
