# The Python module's tests (pytest, docs/python.md): one ctest per test function, Python.<name>.
file(STRINGS test_panservo.py defs REGEX "^def test_[a-z0-9_]+")
foreach(line ${defs})
  string(REGEX REPLACE "^def (test_[a-z0-9_]+).*" "\\1" fn "${line}")
  string(REGEX REPLACE "^test_" "" name "${fn}")
  add_test(NAME Python.${name}
           COMMAND ${PANSERVO_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_panservo.py::${fn}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(Python.${name} PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PANSERVO=$<TARGET_FILE:panservo>;PANSERVO_SOURCE=${PROJECT_SOURCE_DIR};PYTHON=${PANSERVO_PYTHON_EXECUTABLE};MPLBACKEND=Agg"
    TIMEOUT 900)
endforeach()
# The module installed and imported from the prefix alone: Install.FromThePrefix (tests/install).
