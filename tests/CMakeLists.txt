# Tests (ctest) and benchmarks. Each part's tests live in their own folder.
if(PANSERVO_ROBOT_ONLY)
  # A robot's sysroot has no GoogleTest: built for the target from Debian's sources.
  set(INSTALL_GTEST OFF CACHE BOOL "")
  set(BUILD_GMOCK OFF CACHE BOOL "")
  add_subdirectory(/usr/src/googletest ${PROJECT_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
  # Its own code, not this project's: GCC 12 warns falsely on it (-Wrestrict in std::string).
  target_compile_options(gtest PRIVATE -w)
  target_compile_options(gtest_main PRIVATE -w)
  if(NOT TARGET GTest::gtest_main)
    add_library(GTest::gtest_main ALIAS gtest_main)
  endif()
else()
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

# panservo_test(<name> <sources...> LIBS <libs...>): one GoogleTest binary, its tests in ctest.
function(panservo_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE PANSERVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             PANSERVO_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# A part's tests are built when the part is.
set(part_core TRUE)
set(part_app TRUE)
set(part_box2d TARGET panservo_plugin_box2d)
set(part_render TARGET panservo_render)
set(part_serial TARGET panservo_plugin_serial)
set(part_gui TARGET panservo_render AND PANSERVO_WITH_GUI)
set(part_vision TARGET panservo_plugin_vision)
set(part_python TARGET panservo_python)
# Not sanitized: it runs the installed program with a scrubbed environment, which the
# sanitizers' options and preloaded driver (dev.sh sanitize) would not pass.
set(part_install TARGET panservo_render AND PANSERVO_WITH_GUI AND TARGET panservo_plugin_vision
                 AND TARGET panservo_plugin_serial AND NOT PANSERVO_SANITIZE)
set(part_robot TARGET panservo_robot)
set(parts core app box2d render serial gui vision python robot install)
if(PANSERVO_ROBOT_ONLY)
  set(parts core robot)  # what runs on the robot's computer
endif()
foreach(part IN LISTS parts)
  if(${part_${part}})
    add_subdirectory(${part})
  endif()
endforeach()
if(NOT PANSERVO_ROBOT_ONLY)
  add_subdirectory(habits)
  add_subdirectory(tools)
endif()
