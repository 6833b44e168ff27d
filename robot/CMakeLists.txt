# panservo_robot, the robot's side as one library (docs/robot.md): core + codec + robot link,
# with the hardware interface, the C API (panservo_robot.h) and the simulated hardware; and
# panservo-robotd, the reference robot program for an embedded Linux computer. Built in the
# host's tree and on its own for a robot's computer or a microcontroller (PANSERVO_ROBOT_ONLY,
# cmake/toolchains/).
set(serial_dir ${PROJECT_SOURCE_DIR}/plugins/serial)
if(NOT TARGET panservo_serial_codec)
  add_subdirectory(${serial_dir}/codec ${PROJECT_BINARY_DIR}/plugins/serial/codec)
endif()
if(NOT TARGET panservo_robot_link)
  add_subdirectory(${serial_dir}/robot ${PROJECT_BINARY_DIR}/plugins/serial/robot)
endif()

add_library(panservo_robot STATIC src/robot.cpp src/sim_hardware.cpp src/c_api.cpp)
target_include_directories(panservo_robot PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(panservo_robot PUBLIC panservo_robot_link)

# The reference program needs a POSIX serial port: not on a microcontroller.
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  if(NOT TARGET panservo_serial_transport)
    add_subdirectory(${serial_dir}/transport ${PROJECT_BINARY_DIR}/plugins/serial/transport)
  endif()
  add_executable(panservo-robotd robotd/robotd.cpp)
  target_link_libraries(panservo-robotd PRIVATE panservo_robot panservo_serial_transport)
  set_target_properties(panservo-robotd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endif()
