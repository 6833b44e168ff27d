# Firmware images for the MPS2 AN500 (Cortex-M7, double-precision FPU) under qemu-system-arm
# (cmake/toolchains/cortex-m7.cmake; docs/robot.md, "On a microcontroller"):
#   robot_example.elf   the smallest firmware around panservo_robot: the size report
#   firmware_test.elf   the reference lines, both link modes with allocations counted, and an
#                       instruction count of the controller (run by tests/robot on the host)
set(link_options -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld -nostartfiles --specs=nano.specs
                 --specs=rdimon.specs -Wl,--gc-sections)
add_executable(robot_example.elf example.cpp startup.cpp)
target_link_libraries(robot_example.elf PRIVATE panservo_robot)
target_link_options(robot_example.elf PRIVATE ${link_options}
                    -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/robot_example.map)

set(tests_dir ${PROJECT_SOURCE_DIR}/tests/robot)
add_executable(firmware_test.elf firmware_test.cpp startup.cpp ${tests_dir}/reference_states.cpp)
target_include_directories(firmware_test.elf PRIVATE ${tests_dir})
target_link_libraries(firmware_test.elf PRIVATE panservo_robot)
# -u _printf_float: newlib-nano prints %g only when asked to.
target_link_options(firmware_test.elf PRIVATE ${link_options} -u _printf_float
                    -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc
                    -Wl,--wrap=_malloc_r,--wrap=_calloc_r,--wrap=_realloc_r)
foreach(elf robot_example.elf firmware_test.elf)
  set_target_properties(${elf} PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld)
endforeach()
