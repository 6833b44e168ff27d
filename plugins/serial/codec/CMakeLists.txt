# The wire codec of the serial link: framing, COBS, CRC, message layouts and a byte-at-a-time
# parser. C++20 standard library only, no I/O and no allocation, so a robot's firmware build
# can add this folder on its own (docs/protocol.md is the specification it implements).
cmake_minimum_required(VERSION 3.20)
if(NOT TARGET panservo_serial_codec)
  add_library(panservo_serial_codec STATIC src/crc.cpp src/cobs.cpp src/frame.cpp src/messages.cpp)
  target_include_directories(panservo_serial_codec PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_compile_features(panservo_serial_codec PUBLIC cxx_std_20)
  # Position-independent for the host's Python module; not on a microcontroller, whose startup
  # does not relocate a .got (docs/robot.md).
  if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
    set_target_properties(panservo_serial_codec PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
endif()
