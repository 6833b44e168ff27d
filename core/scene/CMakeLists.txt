# The scene layer: scenes as TOML (toml++) read into the core's typed configurations and each
# section's, the parameter table's registry, the terrain and the back-end registry. Above
# core, below render, the plugins and app.
set(PANSERVO_DEFAULT_SCENE ${PROJECT_SOURCE_DIR}/assets/scenes/default.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PANSERVO_DEFAULT_SCENE})
file(READ ${PANSERVO_DEFAULT_SCENE} PANSERVO_DEFAULT_SCENE_TEXT)
configure_file(src/default_scene.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp @ONLY)

add_library(panservo_scene STATIC
  src/scene.cpp
  src/terrain.cpp
  src/backends.cpp
  src/docs.cpp
  src/trace.cpp
  src/grid.cpp
  src/locate.cpp
  src/keys.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp)
target_include_directories(panservo_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(panservo_scene PUBLIC panservo_core
                                     PRIVATE tomlplusplus::tomlplusplus ${CMAKE_DL_LIBS})
# Where the files are, installed (cmake/Install.cmake) or in the build tree (locate.hpp).
set_property(SOURCE src/locate.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  PANSERVO_BUILD_DIR="${PROJECT_BINARY_DIR}" PANSERVO_SOURCE_ASSETS="${PROJECT_SOURCE_DIR}/assets"
  PANSERVO_INSTALL_BINDIR="${CMAKE_INSTALL_BINDIR}"
  PANSERVO_INSTALL_PYDIR="${PANSERVO_PYTHON_DIR}/panservo"
  PANSERVO_INSTALL_DATADIR="${PANSERVO_INSTALL_DATADIR}"
  PANSERVO_INSTALL_MODULEDIR="${PANSERVO_INSTALL_MODULEDIR}")
