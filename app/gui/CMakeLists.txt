# The GUI: GLFW + Dear ImGui (Debian's libimgui-dev, core and back-ends in one archive),
# drawing with render/.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui stb)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)

target_sources(panservo PRIVATE cmd_gui.cpp gui_app.cpp prediction.cpp sim_thread.cpp settings.cpp
                                script.cpp window.cpp scene_editor.cpp message_log.cpp
                                panels/panel.cpp panels/widgets.cpp panels/controls_panel.cpp panels/menu_panel.cpp
                                panels/views_panel.cpp panels/trace_panel.cpp
                                panels/timeline_panel.cpp panels/link_panel.cpp
                                panels/camera_panel.cpp
                                panels/sweep_panel.cpp panels/status_panel.cpp sweep_job.cpp)
target_link_libraries(panservo PRIVATE PkgConfig::IMGUI PkgConfig::GLFW panservo_render)
target_compile_definitions(panservo PRIVATE GL_GLEXT_PROTOTYPES=1)
