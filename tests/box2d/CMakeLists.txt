# The Box2D back-end's tests (real Box2D, real scenes) and its measurement programs.
panservo_test(test_box2d test_box2d.cpp test_box2d_cli.cpp
  LIBS panservo_app panservo_plugins)
if(TARGET panservo)
  add_dependencies(test_box2d panservo)  # the CLI tests run the binary
endif()

# docs/box2d.md: the success-rate-vs-disturbance table and the real-time factor.
add_executable(box2d_disturbance_table disturbance_table.cpp)
target_link_libraries(box2d_disturbance_table PRIVATE panservo_app panservo_plugins)
target_compile_definitions(box2d_disturbance_table PRIVATE PANSERVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(box2d_bench bench_box2d.cpp)
target_link_libraries(box2d_bench PRIVATE panservo_app panservo_plugins)
target_compile_definitions(box2d_bench PRIVATE PANSERVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
