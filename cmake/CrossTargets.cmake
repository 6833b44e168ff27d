# The robot's side cross-built in the host's tree (docs/robot.md, "Cross builds"): each target
# of PANSERVO_CROSS_TARGETS is a build of its own in cross/<target>/ with the toolchain file
# cmake/toolchains/<target>.cmake and PANSERVO_ROBOT_ONLY, made whenever the host's tree is
# built. tests/robot runs its tests under qemu and talks to its panservo-robotd.
#   aarch64-linux-gnu, arm-linux-gnueabihf  Debian's cross g++, run by qemu-user
#   cortex-m7                               arm-none-eabi-gcc, run by qemu-system-arm
set(PANSERVO_CROSS_TARGETS "" CACHE STRING
    "Robot targets to cross-build and test: aarch64-linux-gnu;arm-linux-gnueabihf;cortex-m7")
include(ExternalProject)
set(launcher)
if(CMAKE_CXX_COMPILER_LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
               -DCMAKE_C_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
endif()
foreach(target IN LISTS PANSERVO_CROSS_TARGETS)
  set(toolchain ${PROJECT_SOURCE_DIR}/cmake/toolchains/${target}.cmake)
  if(NOT EXISTS ${toolchain})
    message(FATAL_ERROR "PANSERVO_CROSS_TARGETS: no toolchain file ${toolchain}")
  endif()
  ExternalProject_Add(panservo_cross_${target}
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${PROJECT_BINARY_DIR}/cross/${target}
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${toolchain} -DPANSERVO_ROBOT_ONLY=ON
               -DCMAKE_BUILD_TYPE=Release ${launcher}
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON)  # the sub-build decides what changed; a no-op when nothing did
endforeach()
