# The libFuzzer target of the frame parser, as a project of its own: it needs clang, while the
# rest of panservo may be built with g++, so plugins/serial/CMakeLists.txt builds this folder
# as an external project with clang when PANSERVO_SERIAL_FUZZ is on. The codec depends on the
# standard library only, so nothing else is needed. By hand:
#   cmake -S plugins/serial/codec/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++-14
#   cmake --build build-fuzz && build-fuzz/panservo_fuzz_parser -max_total_time=60
cmake_minimum_required(VERSION 3.20)
project(panservo_serial_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the parser's fuzz target needs clang (-DCMAKE_CXX_COMPILER=clang++-14)")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# Coverage instrumentation and the sanitizers for the codec too (not only the entry point),
# and undefined behaviour aborts, so that libFuzzer reports it as a crash.
add_compile_options(-Wall -Wextra -Wpedantic -fsanitize=fuzzer-no-link,address,undefined
                    -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/.. codec)

add_executable(panservo_fuzz_parser fuzz_parser.cpp)
target_link_libraries(panservo_fuzz_parser PRIVATE panservo_serial_codec)
target_link_options(panservo_fuzz_parser PRIVATE -fsanitize=fuzzer,address,undefined)
