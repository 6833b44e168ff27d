# The panservo executable starts without OpenCV's codecs and video I/O (imgcodecs, videoio and
# the ~200 libraries they bring): video output loads libpanservo_video.so on demand
# (docs/performance.md, "Start-up"). Run as: cmake -DEXE=... -P check_startup_libs.cmake
execute_process(COMMAND ldd ${EXE} OUTPUT_VARIABLE libs RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ldd ${EXE} failed")
endif()
foreach(heavy opencv_imgcodecs opencv_videoio libavcodec libgdal libgst)
  if(libs MATCHES "${heavy}")
    message(FATAL_ERROR "${EXE} links ${heavy} at start-up; load it on demand instead")
  endif()
endforeach()
string(REGEX MATCHALL "\n" lines "${libs}")
list(LENGTH lines n)
if(n GREATER 60)
  message(FATAL_ERROR "${EXE} loads ${n} shared libraries at start-up (at most 60)")
endif()
message(STATUS "${EXE}: ${n} shared libraries at start-up")
