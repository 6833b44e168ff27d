# Python.InstalledModuleImports: cmake --install into a fresh prefix, then import panservo from
# there alone (not the build tree) and run a scene.
set(prefix ${OUT}/prefix)
file(REMOVE_RECURSE ${prefix})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${prefix}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed: ${out}")
endif()
set(ENV{PYTHONPATH} ${prefix}/${DIR})
execute_process(
  COMMAND ${PY} -c "import panservo, sys; assert panservo.__file__.startswith(sys.argv[1]), panservo.__file__; t = panservo.simulate(panservo.default_scene(), duration=0.5); print(t.rows)" ${prefix}
  WORKING_DIRECTORY ${OUT} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "^[0-9]+")
  message(FATAL_ERROR "the installed module did not import and run: ${out}${err}")
endif()
message(STATUS "installed module ran a scene: ${out} rows")
