# Scenes, the back-end registry, trace output: what every front end shares.
set(PANSERVO_DEFAULT_SCENE ${PROJECT_SOURCE_DIR}/assets/scenes/default.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PANSERVO_DEFAULT_SCENE})
file(READ ${PANSERVO_DEFAULT_SCENE} PANSERVO_DEFAULT_SCENE_TEXT)
configure_file(default_scene.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp @ONLY)

add_library(panservo_app STATIC
  scene.cpp
  registry.cpp
  session.cpp
  terrain.cpp
  trace_csv.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp)
target_include_directories(panservo_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(panservo_app PUBLIC panservo_core tomlplusplus::tomlplusplus)
target_compile_definitions(panservo_app PUBLIC PANSERVO_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
