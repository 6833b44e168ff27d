# The panservo executable. Each subcommand is one cmd_*.cpp that registers itself.
add_executable(panservo
  main.cpp
  cmd_sim.cpp)
target_link_libraries(panservo PRIVATE panservo_app panservo_plugins CLI11::CLI11)
set_target_properties(panservo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
