# The renderer: OpenGL 3.3 core views of a snapshot, an EGL context with no display, offscreen
# framebuffers, and PNG/video output (docs/rendering.md).
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
panservo_opencv(REQUIRED core imgproc videoio)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
find_path(STB_TRUETYPE_INCLUDE stb/stb_truetype.h REQUIRED)
find_package(Threads REQUIRED)

add_library(panservo_render STATIC
  src/gl.cpp
  src/canvas.cpp
  src/levelset.cpp
  src/style.cpp
  src/view.cpp
  src/snapshot.cpp
  src/renderer.cpp
  src/views.cpp
  src/task_view.cpp
  src/image_view.cpp
  src/plots_view.cpp
  src/camera_view.cpp
  src/headless.cpp
  src/frame_writer.cpp
  src/image_compare.cpp
  src/charts.cpp)
target_include_directories(panservo_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${STB_TRUETYPE_INCLUDE})
target_link_libraries(panservo_render
  PUBLIC panservo_scene panservo_core opencv_core OpenGL::OpenGL OpenGL::EGL
  PRIVATE opencv_imgproc PkgConfig::SPNG Threads::Threads ${CMAKE_DL_LIBS})
target_compile_definitions(panservo_render PRIVATE GL_GLEXT_PROTOTYPES=1)
set_property(SOURCE src/renderer.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             PANSERVO_SYSTEM_FONT="${PANSERVO_SYSTEM_FONT}")

# The video encoder, loaded by FrameWriter only when a video is asked for (its OpenCV videoio
# brings some 200 shared libraries that no other start of panservo needs).
add_library(panservo_video MODULE src/video_module.cpp)
target_link_libraries(panservo_video PRIVATE opencv_core opencv_imgproc opencv_videoio)
set_target_properties(panservo_video PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
                                                PREFIX "lib")
add_dependencies(panservo_render panservo_video)
