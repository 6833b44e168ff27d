# panservo_opencv(REQUIRED <module>... [OPTIONAL <module>...]): OpenCV's modules as the imported
# targets opencv_<module> (global, headers as system headers), from OpenCVConfig.cmake when it
# is there (Debian: only in the meta package libopencv-dev) or else from the module packages'
# libraries and headers (libopencv-<module>-dev; aruco is in libopencv-contrib-dev). Sets
# PANSERVO_OPENCV_<module>_FOUND in the caller for every module asked for; a missing REQUIRED
# module stops the configuration naming the package to install.
function(panservo_opencv)
  cmake_parse_arguments(A "" "" "REQUIRED;OPTIONAL" ${ARGN})
  list(PREPEND A_REQUIRED core)  # every module links it
  list(REMOVE_DUPLICATES A_REQUIRED)
  get_property(tried GLOBAL PROPERTY PANSERVO_OPENCV_CONFIG_TRIED)
  if(NOT tried)
    find_package(OpenCV QUIET CONFIG GLOBAL)
    set_property(GLOBAL PROPERTY PANSERVO_OPENCV_CONFIG_TRIED TRUE)
  endif()
  find_path(PANSERVO_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4
            DOC "OpenCV 4's headers (libopencv-core-dev)")
  foreach(m IN LISTS A_REQUIRED A_OPTIONAL)
    if(NOT TARGET opencv_${m})
      find_library(PANSERVO_OPENCV_${m}_LIBRARY opencv_${m})
      if(PANSERVO_OPENCV_${m}_LIBRARY AND PANSERVO_OPENCV_INCLUDE_DIR AND
         EXISTS ${PANSERVO_OPENCV_INCLUDE_DIR}/opencv2/${m}.hpp)
        add_library(opencv_${m} SHARED IMPORTED GLOBAL)
        set_target_properties(opencv_${m} PROPERTIES
          IMPORTED_LOCATION ${PANSERVO_OPENCV_${m}_LIBRARY}
          INTERFACE_INCLUDE_DIRECTORIES ${PANSERVO_OPENCV_INCLUDE_DIR})
        if(NOT m STREQUAL "core")
          set_target_properties(opencv_${m} PROPERTIES INTERFACE_LINK_LIBRARIES opencv_core)
        endif()
      endif()
    endif()
    if(TARGET opencv_${m})
      set(PANSERVO_OPENCV_${m}_FOUND TRUE PARENT_SCOPE)
    else()
      set(PANSERVO_OPENCV_${m}_FOUND FALSE PARENT_SCOPE)
      if(m IN_LIST A_REQUIRED)
        set(pkg libopencv-${m}-dev)
        if(m STREQUAL "aruco")
          set(pkg libopencv-contrib-dev)
        endif()
        message(FATAL_ERROR "OpenCV's ${m} module was not found (Debian: ${pkg})")
      endif()
    endif()
  endforeach()
endfunction()
