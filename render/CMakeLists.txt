# The renderer: OpenGL 3.3 core views of a snapshot, an EGL context with no display, offscreen
# framebuffers, and PNG/video output (docs/rendering.md).
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
panservo_opencv(REQUIRED core imgproc videoio)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
find_path(STB_TRUETYPE_INCLUDE stb/stb_truetype.h REQUIRED)
find_package(Threads REQUIRED)

# Each view registers itself from its own source file at static initialisation (views.hpp),
# and nothing else refers to those object files: programs link the whole archive, through the
# interface target panservo_render, so that no view is left out.
add_library(panservo_render_lib STATIC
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
target_include_directories(panservo_render_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${STB_TRUETYPE_INCLUDE})
target_link_libraries(panservo_render_lib
  PUBLIC panservo_scene panservo_core opencv_core OpenGL::OpenGL OpenGL::EGL
  PRIVATE opencv_imgproc PkgConfig::SPNG Threads::Threads ${CMAKE_DL_LIBS})
target_compile_definitions(panservo_render_lib PRIVATE GL_GLEXT_PROTOTYPES=1)
add_library(panservo_render INTERFACE)
target_link_libraries(panservo_render INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,panservo_render_lib>")
set_property(SOURCE src/renderer.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             PANSERVO_SYSTEM_FONT="${PANSERVO_SYSTEM_FONT}")

# The video encoder, loaded by FrameWriter only when a video is asked for (its OpenCV videoio
# brings some 200 shared libraries that no other start of panservo needs).
add_library(panservo_video MODULE src/video_module.cpp)
target_link_libraries(panservo_video PRIVATE opencv_core opencv_imgproc opencv_videoio)
set_target_properties(panservo_video PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
                                                PREFIX "lib")
add_dependencies(panservo_render_lib panservo_video)
