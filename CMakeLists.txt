# 3.24: $<LINK_LIBRARY:WHOLE_ARCHIVE,...> keeps the plugins' registrars (plugins/CMakeLists.txt).
cmake_minimum_required(VERSION 3.24)
project(panservo VERSION 0.1.0 LANGUAGES CXX)
# The install layout, cmake --install, find_package(panservo), the Debian packages.
include(${PROJECT_SOURCE_DIR}/cmake/Install.cmake)

option(PANSERVO_CORE_ONLY "Build only the controller core (for the robot's computer)" OFF)
option(PANSERVO_ROBOT_ONLY
       "Build only the robot's side: panservo_robot, panservo-robotd and their tests (docs/robot.md)"
       OFF)
option(PANSERVO_WITH_RENDER "Build the OpenGL/EGL renderer and headless mode" ON)
option(PANSERVO_WITH_GUI "Build the GLFW + Dear ImGui desktop GUI" ON)
option(PANSERVO_WITH_TESTS "Build tests and benchmarks" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Warnings on and clean, for every target of this project.
add_compile_options(-Wall -Wextra -Wpedantic)
# The same floating-point answers on the host and on every robot target (docs/robot.md).
include(${PROJECT_SOURCE_DIR}/cmake/FloatingPoint.cmake)

# ./dev.sh sanitize: AddressSanitizer and UndefinedBehaviorSanitizer, with the float-to-integer
# overflow check GCC's "undefined" leaves out; any report fails the test (docs/testing.md).
option(PANSERVO_SANITIZE "Build with ASan and UBSan (float-cast-overflow included)" OFF)
if(PANSERVO_SANITIZE)
  set(san -fsanitize=address,undefined,float-cast-overflow)
  add_compile_options(${san} -fno-sanitize-recover=undefined,float-cast-overflow
                      -fno-omit-frame-pointer
                      # GCC 12 warns falsely on code the sanitizers instrument (std::function
                      # inside std::regex, a test's malloc-backed operator new).
                      -Wno-maybe-uninitialized -Wno-mismatched-new-delete)
  add_link_options(${san})
endif()

# The Python module (app/python) links the core, the scene layer, the sessions and the plugins
# into a shared object: those are compiled position-independent, the rest is not. Also when
# the module is off, so that turning it off and on (./dev.sh run, ./dev.sh test) rebuilds
# nothing else.
option(PANSERVO_WITH_PYTHON "Build the Python module (pybind11, docs/python.md)" ON)
if(NOT PANSERVO_CORE_ONLY AND NOT PANSERVO_ROBOT_ONLY)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

add_subdirectory(core)
if(PANSERVO_CORE_ONLY)
  return()
endif()
# A robot's computer or a microcontroller (cmake/toolchains/): the robot's side and the tests
# of the core and of the robot library, which run there (under qemu in the suite).
if(PANSERVO_ROBOT_ONLY)
  add_subdirectory(robot)
  if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
    add_subdirectory(robot/firmware)
  elseif(PANSERVO_WITH_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
  return()
endif()

find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
# OpenCV's modules, each from its own Debian package (cmake/OpenCVParts.cmake).
include(${PROJECT_SOURCE_DIR}/cmake/OpenCVParts.cmake)

add_subdirectory(core/scene)
add_subdirectory(app/lib)
add_subdirectory(plugins)
add_subdirectory(robot)
set(CMAKE_POSITION_INDEPENDENT_CODE OFF)
if(PANSERVO_WITH_RENDER)
  add_subdirectory(render)
endif()
add_subdirectory(app)
if(PANSERVO_WITH_PYTHON)
  add_subdirectory(app/python)
endif()

if(PANSERVO_WITH_TESTS)
  enable_testing()
  # The robot's side cross-built for its computers, tested under qemu (PANSERVO_CROSS_TARGETS).
  include(${PROJECT_SOURCE_DIR}/cmake/CrossTargets.cmake)
  add_subdirectory(tests)
endif()
