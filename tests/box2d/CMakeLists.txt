# The Box2D back-end's tests (real Box2D, real scenes) and its measurement programs.
panservo_test(test_box2d test_box2d.cpp test_box2d_cli.cpp
  LIBS panservo_app panservo_plugins)
if(TARGET panservo)
  add_dependencies(test_box2d panservo)  # the CLI tests run the binary
endif()

# docs/box2d.md: the success-rate-vs-disturbance table and the real-time factor.
add_executable(table_box2d_disturbance table_box2d_disturbance.cpp)
target_link_libraries(table_box2d_disturbance PRIVATE panservo_app panservo_plugins)
target_compile_definitions(table_box2d_disturbance PRIVATE PANSERVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(bench_box2d bench_box2d.cpp)
target_link_libraries(bench_box2d PRIVATE panservo_app panservo_plugins)
target_compile_definitions(bench_box2d PRIVATE PANSERVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
