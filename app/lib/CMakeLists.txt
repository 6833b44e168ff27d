# Sessions: a scene made runnable (back-end, controller, runner), shared by every front end.
add_library(panservo_app STATIC session.cpp sweep.cpp certify.cpp basin.cpp prove.cpp
  observe.cpp)
# certify --prove: Boost.Interval (headers only). The compiler must not move or fold floating
# point operations across the rounding-mode changes.
find_package(Boost REQUIRED)
target_link_libraries(panservo_app PRIVATE Boost::headers)
set_source_files_properties(prove.cpp PROPERTIES COMPILE_OPTIONS -frounding-math)
target_include_directories(panservo_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(panservo_app PUBLIC panservo_scene panservo_core PRIVATE Threads::Threads)
