# The Python module (docs/python.md): `import panservo` with PYTHONPATH=build/python, installed
# by cmake --install into PANSERVO_PYTHON_DIR. Debian's interpreter is the one its python3-numpy
# and pybind11-dev are for: preferred over another python3 on PATH.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(PANSERVO_PYTHON_OUT ${PROJECT_BINARY_DIR}/python/panservo)
pybind11_add_module(panservo_python MODULE NO_EXTRAS module.cpp)
set_target_properties(panservo_python PROPERTIES OUTPUT_NAME _panservo
                                                 LIBRARY_OUTPUT_DIRECTORY ${PANSERVO_PYTHON_OUT})
target_link_libraries(panservo_python PRIVATE panservo_app panservo_plugins)
target_compile_definitions(panservo_python PRIVATE PANSERVO_VERSION="${PROJECT_VERSION}")

# The pure-Python half beside the extension, copied whenever it changes.
set(py_sources panservo/__init__.py)
set(py_outputs)
foreach(f ${py_sources})
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/python/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f}
                             ${PROJECT_BINARY_DIR}/python/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  list(APPEND py_outputs ${PROJECT_BINARY_DIR}/python/${f})
endforeach()
add_custom_target(panservo_python_files ALL DEPENDS ${py_outputs})
add_dependencies(panservo_python panservo_python_files)

# PANSERVO_PYTHON_DIR: cmake/Install.cmake, also the Debian package python3-panservo.
install(TARGETS panservo_python LIBRARY DESTINATION ${PANSERVO_PYTHON_DIR}/panservo
        COMPONENT python)
install(FILES ${py_sources} DESTINATION ${PANSERVO_PYTHON_DIR}/panservo COMPONENT python)
set(PANSERVO_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "")
