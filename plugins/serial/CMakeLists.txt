# The serial robot link (docs/protocol.md, docs/link.md), in layers:
#   codec/      panservo_serial_codec      framing, COBS, CRC, messages: standard library only
#   transport/  panservo_serial_transport  the Transport interface and its POSIX termios port
#   robot/      panservo_robot_link        the robot's side: core + codec, no I/O (firmware)
#   .           panservo_plugin_serial     the host back-end "serial" and its API (for the GUI)
# The registrars (BackendRegistrar) are in their own small archives, kept whole by
# panservo_add_plugin, so that app/ may also link panservo_plugin_serial by name (CMake does not
# allow one library both whole-archive and plain in the same link).
add_subdirectory(codec)
add_subdirectory(transport)
add_subdirectory(robot)

add_library(panservo_plugin_serial STATIC src/serial_backend.cpp src/host_link.cpp src/link_meters.cpp)
target_include_directories(panservo_plugin_serial PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(panservo_plugin_serial
  PUBLIC panservo_scene panservo_robot_link panservo_serial_transport)

add_library(panservo_plugin_serial_registrar STATIC src/register.cpp)
target_link_libraries(panservo_plugin_serial_registrar PUBLIC panservo_plugin_serial)
panservo_add_plugin(panservo_plugin_serial_registrar)

# A libFuzzer target for the frame parser (codec/fuzz/), built with clang when asked. The main
# build may use g++, so the fuzz target is an external project of its own with clang: only the
# codec's four sources and the entry point, a few seconds to build. tests/serial runs it.
option(PANSERVO_SERIAL_FUZZ "Build the libFuzzer target of the serial frame parser (clang)" OFF)
if(PANSERVO_SERIAL_FUZZ)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    set(fuzz_cxx ${CMAKE_CXX_COMPILER})
  else()
    find_program(PANSERVO_FUZZ_CXX NAMES clang++-14 clang++ DOC "clang++ for the fuzz target")
    if(NOT PANSERVO_FUZZ_CXX)
      message(FATAL_ERROR "PANSERVO_SERIAL_FUZZ needs clang++ (Debian: clang-14 libclang-rt-14-dev)"
                          "; or set PANSERVO_FUZZ_CXX")
    endif()
    set(fuzz_cxx ${PANSERVO_FUZZ_CXX})
  endif()
  include(ExternalProject)
  set(fuzz_dir ${CMAKE_CURRENT_BINARY_DIR}/fuzz)
  ExternalProject_Add(panservo_fuzz_parser_build
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/codec/fuzz
    BINARY_DIR ${fuzz_dir}
    CMAKE_ARGS -DCMAKE_CXX_COMPILER=${fuzz_cxx} -DCMAKE_BUILD_TYPE=RelWithDebInfo
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON  # the sub-build decides what changed; a no-op when nothing did
    BUILD_BYPRODUCTS ${fuzz_dir}/panservo_fuzz_parser)
  add_executable(panservo_fuzz_parser IMPORTED GLOBAL)
  set_target_properties(panservo_fuzz_parser PROPERTIES
    IMPORTED_LOCATION ${fuzz_dir}/panservo_fuzz_parser)
  add_dependencies(panservo_fuzz_parser panservo_fuzz_parser_build)
endif()
