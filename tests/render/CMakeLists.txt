# Renderer tests: computed-pixel checks, golden images (assets/baselines), the registry of views,
# the render command; and the rendering benchmark (not a test: run it by hand, docs/rendering.md).
panservo_opencv(REQUIRED core imgcodecs imgproc)
panservo_test(test_render
  test_view.cpp test_pixels.cpp test_golden.cpp test_layout.cpp test_cli_render.cpp test_cli_check.cpp
  test_views.cpp
  LIBS panservo_render panservo_app panservo_plugins opencv_imgcodecs opencv_imgproc)
if(TARGET panservo)
  add_dependencies(test_render panservo)
endif()

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_render bench_render.cpp)
  target_link_libraries(bench_render PRIVATE panservo_render panservo_app benchmark::benchmark)
  target_compile_definitions(bench_render PRIVATE PANSERVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(bench_render PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endif()

# One of the project's golden sequences checked the way users check theirs (docs/regression.md).
if(TARGET panservo)
  add_test(NAME Check.DefaultSceneBaseline
           COMMAND panservo check --scene ${PROJECT_SOURCE_DIR}/assets/scenes/default.toml
                   --baseline ${PROJECT_SOURCE_DIR}/assets/baselines/check-default
                   --report ${CMAKE_CURRENT_BINARY_DIR}/check-default-report)
endif()
