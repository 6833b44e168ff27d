panservo_test(test_core
  test_sensor.cpp
  test_nav.cpp
  test_controller.cpp
  test_closed_loop.cpp
  test_backend.cpp
  LIBS panservo_core)

if(PANSERVO_ROBOT_ONLY)
  return()  # the benchmarks and measurements are the host's
endif()
find_package(benchmark REQUIRED)
add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE panservo_core benchmark::benchmark)

# Measurement behind docs/controller.md's table (not a test).
add_executable(table_stall table_stall.cpp)
target_link_libraries(table_stall PRIVATE panservo_core)
