# Habits of the tree, checked like any test: the layering (check_layering.cmake) and the
# formatting (clang-format with the repository's .clang-format, failing on any difference).
add_test(NAME Habits.Layering
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)

find_program(PANSERVO_CLANG_FORMAT NAMES clang-format clang-format-14 REQUIRED
             DOC "clang-format for the format check (Debian: clang-format)")
file(GLOB_RECURSE cxx_files CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/core/*.cpp ${PROJECT_SOURCE_DIR}/core/*.hpp
     ${PROJECT_SOURCE_DIR}/app/*.cpp ${PROJECT_SOURCE_DIR}/app/*.hpp
     ${PROJECT_SOURCE_DIR}/plugins/*.cpp ${PROJECT_SOURCE_DIR}/plugins/*.hpp
     ${PROJECT_SOURCE_DIR}/render/*.cpp ${PROJECT_SOURCE_DIR}/render/*.hpp
     ${PROJECT_SOURCE_DIR}/robot/*.cpp ${PROJECT_SOURCE_DIR}/robot/*.hpp
     ${PROJECT_SOURCE_DIR}/robot/*.h ${PROJECT_SOURCE_DIR}/tests/*.c
     ${PROJECT_SOURCE_DIR}/tests/*.cpp ${PROJECT_SOURCE_DIR}/tests/*.hpp)
add_test(NAME Habits.Format
         COMMAND ${PANSERVO_CLANG_FORMAT} --style=file --dry-run -Werror ${cxx_files}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# Start-up: no codec or video library is mapped before a subcommand asks for one.
if(TARGET panservo)
  add_test(NAME Habits.StartupLibraries
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:panservo> -P
                   ${CMAKE_CURRENT_SOURCE_DIR}/check_startup_libs.cmake)
endif()

# No function over 120 lines (docs/contributing.md): every C and C++ source of the tree read as
# text, each longer function named with its file, line and length.
panservo_test(test_habits function_size.cpp test_function_size.cpp)
