# The back-end "replay" (docs/link.md): a trace CSV played back as a robot.
add_library(panservo_plugin_replay STATIC src/replay_backend.cpp)
target_include_directories(panservo_plugin_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(panservo_plugin_replay PUBLIC panservo_scene)

# The registrar in its own archive, kept whole, so that app/ may link the library by name.
add_library(panservo_plugin_replay_registrar STATIC src/register.cpp)
target_link_libraries(panservo_plugin_replay_registrar PUBLIC panservo_plugin_replay)
panservo_add_plugin(panservo_plugin_replay_registrar)
