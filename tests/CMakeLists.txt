# Tests (ctest) and benchmarks. Each part's tests live in their own folder.
find_package(GTest REQUIRED)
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
foreach(part core app box2d render serial gui vision python install)
  if(${part_${part}})
    add_subdirectory(${part})
  endif()
endforeach()
add_subdirectory(habits)
add_subdirectory(tools)
