# Install.FromThePrefix (test_install.sh): cmake --install, then every command from the
# installed prefix alone, moved elsewhere, outside the tree (docs/install.md).
set(py -)
if(TARGET panservo_python)
  set(py ${PANSERVO_PYTHON_EXECUTABLE})
endif()
add_test(NAME Install.FromThePrefix
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION} ${PANSERVO_PYTHON_DIR} ${py})
set_tests_properties(Install.FromThePrefix PROPERTIES TIMEOUT 600)
