# Robot back-ends, one folder each. A plugin folder defines a STATIC library and calls
# panservo_add_plugin(<target>); its static BackendRegistrar is kept by whole-archive linking.
option(PANSERVO_WITH_BOX2D "Build the Box2D robot back-end" ON)
option(PANSERVO_WITH_SERIAL "Build the serial-link robot back-end" ON)
option(PANSERVO_WITH_VISION "Build the camera (synthetic and real) in front of the back-ends" ON)

add_library(panservo_plugins INTERFACE)
function(panservo_add_plugin target)
  target_link_libraries(panservo_plugins INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,${target}>")
endfunction()

if(PANSERVO_WITH_BOX2D)
  add_subdirectory(box2d)
endif()
if(PANSERVO_WITH_SERIAL)
  add_subdirectory(serial)
endif()
add_subdirectory(replay)
if(PANSERVO_WITH_VISION)
  add_subdirectory(vision)
endif()
