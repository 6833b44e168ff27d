# The Box2D robot back-end (docs/box2d.md), registered as "box2d".
find_package(box2d REQUIRED)

add_library(panservo_plugin_box2d STATIC box2d_backend.cpp config.cpp)
target_include_directories(panservo_plugin_box2d PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(panservo_plugin_box2d PUBLIC panservo_scene box2d::box2d)
panservo_add_plugin(panservo_plugin_box2d)
