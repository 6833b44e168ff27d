# A robot's own build using an installed panservo (tests/install/test_install.sh): the core
# through find_package(panservo), and the robot's link library when the package has it.
cmake_minimum_required(VERSION 3.24)
project(panservo_consumer LANGUAGES C CXX)
find_package(panservo 0.1 REQUIRED)

add_executable(consumer main.cpp)
target_compile_features(consumer PRIVATE cxx_std_20)
target_link_libraries(consumer PRIVATE panservo::core)

if(TARGET panservo::robot)
  add_executable(robot_consumer robot.c)
  target_link_libraries(robot_consumer PRIVATE panservo::robot)
  set_target_properties(robot_consumer PROPERTIES LINKER_LANGUAGE CXX)
endif()
