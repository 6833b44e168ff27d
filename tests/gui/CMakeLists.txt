# GUI tests: a real window under Xvfb, the full GUI frame through headless EGL against a golden
# image, scripted input, and the predicted trajectory against panservo sim.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc)
panservo_test(test_gui test_gui.cpp LIBS panservo_scene panservo_render panservo_plugins opencv_imgcodecs opencv_imgproc opencv_core util)
target_include_directories(test_gui PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(test_gui panservo)
