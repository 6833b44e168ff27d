# The camera in front of the back-ends (docs/vision.md): accuracy over random poses, closed
# loops, the video path, bad input; and its benchmarks.
# Without OpenCV's aruco (plugins/vision) its tests are skipped, naming the package.
panservo_opencv(REQUIRED core imgproc imgcodecs)
find_package(benchmark REQUIRED)
panservo_test(test_vision test_vision.cpp
  LIBS panservo_app panservo_plugins opencv_core opencv_imgproc opencv_imgcodecs ${APRILTAG_LIBRARY})
target_include_directories(test_vision SYSTEM PRIVATE ${APRILTAG_INCLUDE})
if(PANSERVO_VISION_ARUCO)
  target_link_libraries(test_vision PRIVATE opencv_aruco)
  target_compile_definitions(test_vision PRIVATE PANSERVO_WITH_ARUCO=1)
endif()
if(TARGET panservo)
  add_dependencies(test_vision panservo)  # the CLI tests run the binary
endif()

add_executable(bench_vision bench_vision.cpp)
target_link_libraries(bench_vision PRIVATE panservo_app panservo_plugins benchmark::benchmark
                                           ${APRILTAG_LIBRARY})
target_include_directories(bench_vision SYSTEM PRIVATE ${APRILTAG_INCLUDE})
target_compile_definitions(bench_vision PRIVATE PANSERVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The camera views: the render view "camera" and the task view's drop-outs, in real GL (EGL).
if(TARGET panservo_render)
  panservo_test(test_camera_view test_camera_view.cpp
    LIBS panservo_render panservo_app panservo_plugins opencv_core opencv_imgcodecs)
  if(TARGET panservo)
    add_dependencies(test_camera_view panservo)  # the GUI tests run the binary
  endif()
endif()
