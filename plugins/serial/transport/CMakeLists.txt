# The Transport interface and its POSIX termios port (standard library and libc only).
if(NOT TARGET panservo_serial_transport)
  add_library(panservo_serial_transport STATIC src/posix_serial.cpp src/trace_file.cpp)
  target_include_directories(panservo_serial_transport PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
endif()
