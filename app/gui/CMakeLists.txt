# The GUI: GLFW + Dear ImGui (Debian's libimgui-dev, core and back-ends in one archive),
# drawing with render/.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui stb)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)

target_sources(panservo PRIVATE cmd_gui.cpp gui_app.cpp sim_thread.cpp settings.cpp script.cpp
                                robot_panel.cpp window.cpp)
target_link_libraries(panservo PRIVATE PkgConfig::IMGUI PkgConfig::GLFW panservo_render)
target_compile_definitions(panservo PRIVATE GL_GLEXT_PROTOTYPES=1)
if(TARGET panservo_plugin_serial)
  target_compile_definitions(panservo PRIVATE PANSERVO_HAVE_SERIAL=1)
endif()
