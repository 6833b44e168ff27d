# The camera in front of a back-end (docs/vision.md): sensor.kind = "synthetic" or "camera".
# The section, the wrapper and the loader have no OpenCV; the renderer and the detectors are
# the module libpanservo_vision.so, loaded with dlopen only when a scene uses a camera, so
# that starting panservo maps none of OpenCV's aruco, calib3d, videoio or the AprilTag library.
# OpenCV's aruco (libopencv-contrib-dev) is optional: it is only the second detector,
# vision.detector = "aruco", kept for the comparison in docs/vision.md; the tags' images come
# from the AprilTag library.
option(PANSERVO_WITH_ARUCO "OpenCV's aruco detector, when libopencv-contrib-dev is installed" ON)
set(aruco)
if(PANSERVO_WITH_ARUCO)
  set(aruco OPTIONAL aruco)
endif()
panservo_opencv(REQUIRED core imgproc imgcodecs videoio calib3d ${aruco})
if(PANSERVO_WITH_ARUCO AND NOT PANSERVO_OPENCV_aruco_FOUND)
  message(STATUS "OpenCV's aruco not found (libopencv-contrib-dev): vision.detector = \"aruco\" "
                 "will be refused")
endif()
set(PANSERVO_VISION_ARUCO ${PANSERVO_OPENCV_aruco_FOUND} CACHE INTERNAL "aruco built in")
find_library(APRILTAG_LIBRARY apriltag REQUIRED)
find_path(APRILTAG_INCLUDE apriltag/apriltag.h REQUIRED)

add_library(panservo_plugin_vision STATIC src/vision.cpp)
target_include_directories(panservo_plugin_vision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(panservo_plugin_vision PUBLIC panservo_scene ${CMAKE_DL_LIBS})

# The section and the wrapper in their own archive, kept whole.
add_library(panservo_plugin_vision_registrar STATIC src/config.cpp)
target_link_libraries(panservo_plugin_vision_registrar PUBLIC panservo_plugin_vision)
if(PANSERVO_VISION_ARUCO)
  target_compile_definitions(panservo_plugin_vision_registrar PRIVATE PANSERVO_WITH_ARUCO=1)
endif()
panservo_add_plugin(panservo_plugin_vision_registrar)

add_library(panservo_vision MODULE src/module.cpp)
target_include_directories(panservo_vision PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                  ${PROJECT_SOURCE_DIR}/core/include)
target_include_directories(panservo_vision SYSTEM PRIVATE ${APRILTAG_INCLUDE})
target_link_libraries(panservo_vision PRIVATE opencv_core opencv_imgproc opencv_imgcodecs
                                              opencv_videoio opencv_calib3d ${APRILTAG_LIBRARY})
if(PANSERVO_VISION_ARUCO)
  target_link_libraries(panservo_vision PRIVATE opencv_aruco)
  target_compile_definitions(panservo_vision PRIVATE PANSERVO_WITH_ARUCO=1)
endif()
set_target_properties(panservo_vision PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
                                                 PREFIX "lib")
add_dependencies(panservo_plugin_vision panservo_vision)
