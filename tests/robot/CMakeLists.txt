# The robot library (docs/robot.md): its own tests, on the host and under qemu on every robot
# target (PANSERVO_ROBOT_ONLY builds); the reference program whose output every target must
# reproduce; on the host, the cross-built robots against the host's programs.
enable_language(C)
panservo_test(test_robot robot_test.cpp c_api_test.c LIBS panservo_robot)
set_source_files_properties(c_api_test.c PROPERTIES COMPILE_OPTIONS "-std=c11")

# The controller and a closed loop at fixed states, printed exactly (bit patterns): robot_reference on
# each target and the firmware print the same lines (tests/robot/targets_test.cpp compares).
add_executable(robot_reference reference_main.cpp reference_states.cpp)
target_link_libraries(robot_reference PRIVATE panservo_robot)
# Controller evaluations per second (docs/robot.md, "Cycle budget"); not a test.
add_executable(robot_bench bench_main.cpp reference_states.cpp)
target_link_libraries(robot_bench PRIVATE panservo_robot)

if(PANSERVO_ROBOT_ONLY)
  return()
endif()
# On the host: every robot target's panservo-robotd against panservo link and gui --headless
# over a pseudo-terminal cable, and its reference lines against x86's. The Linux cross targets
# (PANSERVO_CROSS_TARGETS, cmake/CrossTargets.cmake) are built first.
set(cross_linux ${PANSERVO_CROSS_TARGETS})
list(FILTER cross_linux INCLUDE REGEX "linux")
# The default scene names a plugin's plant: the plugins are linked in to read it.
panservo_test(test_robot_targets targets_test.cpp LIBS panservo_robot panservo_app panservo_plugins util)
string(REPLACE ";" "," cross_linux_def "${cross_linux}")
target_compile_definitions(test_robot_targets PRIVATE PANSERVO_CROSS_LINUX="${cross_linux_def}")
if("cortex-m7" IN_LIST PANSERVO_CROSS_TARGETS)
  target_compile_definitions(test_robot_targets PRIVATE PANSERVO_CROSS_FIRMWARE)
endif()
if(TARGET panservo_render AND PANSERVO_WITH_GUI)
  target_compile_definitions(test_robot_targets PRIVATE PANSERVO_TEST_GUI)
endif()
add_dependencies(test_robot_targets panservo panservo-robotd robot_reference)
foreach(target IN LISTS PANSERVO_CROSS_TARGETS)
  add_dependencies(test_robot_targets panservo_cross_${target})
  if(target MATCHES "linux")
    # The target's own tests (the core's and this library's) under qemu-user, through its ctest
    # (CMAKE_CROSSCOMPILING_EMULATOR).
    add_test(NAME RobotCross.${target}.tests
             COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${PROJECT_BINARY_DIR}/cross/${target}
                     --output-on-failure --timeout 900)
    set_tests_properties(RobotCross.${target}.tests PROPERTIES TIMEOUT 1800)
  endif()
endforeach()
