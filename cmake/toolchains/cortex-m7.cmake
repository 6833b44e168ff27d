# A Cortex-M7 microcontroller with a double-precision FPU (STM32F7/H7, i.MX RT, SAM E70), bare
# metal: Debian's gcc-arm-none-eabi with newlib and its libstdc++; the images run under
# qemu-system-arm on the MPS2 AN500 (robot/firmware/). docs/robot.md.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(cpu "-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb")
# What firmware cannot afford: exceptions, RTTI, thread-safe statics' locks, a heap
# (PANSERVO_NO_HEAP: the parameter table's text entries get no setter); unused functions and
# data dropped at link time.
set(CMAKE_C_FLAGS_INIT "${cpu} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT
    "${cpu} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics -DPANSERVO_NO_HEAP")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${cpu}")
# -O2: -Os makes the controller nearly three times as many instructions (docs/robot.md).
set(CMAKE_CXX_FLAGS_RELEASE_INIT "-O2 -DNDEBUG")
set(CMAKE_C_FLAGS_RELEASE_INIT "-O2 -DNDEBUG")
# Eigen is header-only: its config from the build machine.
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen's CMake config (header-only)")
