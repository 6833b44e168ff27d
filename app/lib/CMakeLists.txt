# Sessions: a scene made runnable (back-end, controller, runner), shared by every front end.
add_library(panservo_app STATIC session.cpp sweep.cpp certify.cpp basin.cpp)
target_include_directories(panservo_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(panservo_app PUBLIC panservo_scene panservo_core PRIVATE Threads::Threads)
