# The panservo executable. Each subcommand is one cmd_*.cpp that registers itself; the
# optional ones are built when their library is.
add_executable(panservo main.cpp cmd_sim.cpp cmd_params.cpp cmd_sweep.cpp cmd_certify.cpp
                        cmd_basin.cpp)
target_link_libraries(panservo PRIVATE panservo_app panservo_plugins CLI11::CLI11
                                       tomlplusplus::tomlplusplus)
set_target_properties(panservo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# The version, from project(VERSION) alone: --version, check's manifests, the Debian package.
target_compile_definitions(panservo PRIVATE PANSERVO_VERSION="${PROJECT_VERSION}")

if(TARGET panservo_render)
  target_sources(panservo PRIVATE cmd_render.cpp cmd_check.cpp check_baseline.cpp run_frames.cpp
                                  sweep_figures.cpp)
  target_link_libraries(panservo PRIVATE panservo_render opencv_imgproc)
  target_compile_definitions(panservo PRIVATE PANSERVO_WITH_RENDER=1)
endif()
if(TARGET panservo_plugin_serial)
  target_sources(panservo PRIVATE cmd_link.cpp cmd_emulate.cpp)
  target_link_libraries(panservo PRIVATE panservo_plugin_serial)
endif()
if(TARGET panservo_plugin_vision)
  target_sources(panservo PRIVATE cmd_vision.cpp)
  target_link_libraries(panservo PRIVATE panservo_plugin_vision)
endif()
if(PANSERVO_WITH_GUI AND TARGET panservo_render)
  add_subdirectory(gui)
endif()
