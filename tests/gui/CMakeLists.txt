# GUI tests: a real window under Xvfb, the full GUI frame through headless EGL against a golden
# image, scripted input, and the predicted trajectory against panservo sim.
panservo_opencv(REQUIRED core imgcodecs imgproc)
panservo_test(test_gui test_gui.cpp LIBS panservo_scene panservo_render panservo_plugins opencv_imgcodecs opencv_imgproc opencv_core util)
add_dependencies(test_gui panservo)
