# The controller and its model. Eigen only: no GL, Box2D, OpenCV, threads or I/O.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(panservo_core STATIC
  src/sensor.cpp
  src/nav.cpp
  src/controller.cpp
  src/plant.cpp
  src/runner.cpp
  src/params.cpp)
target_include_directories(panservo_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(panservo_core PUBLIC Eigen3::Eigen)
# Position-independent for the host's Python module; not on a microcontroller, whose startup
# does not relocate a .got (docs/robot.md).
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set_target_properties(panservo_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
