# The robot's side of the link: core + codec, no I/O, no allocation after construction
# (robot_link.hpp). Also added on its own by robot/ for a robot-only or firmware build.
if(NOT TARGET panservo_robot_link)
  add_library(panservo_robot_link STATIC src/robot_link.cpp src/params_wire.cpp src/done_line.cpp)
  target_include_directories(panservo_robot_link PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_link_libraries(panservo_robot_link PUBLIC panservo_core panservo_serial_codec)
endif()
