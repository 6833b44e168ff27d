# The scripts in tools/: a sharded sweep on a real one-node Slurm cluster (tools/slurm) and with
# GNU parallel (docs/sweeps.md). They need slurm-wlm, munge and parallel (dev.sh installs them).
add_test(NAME Tools.SlurmSweep
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm_sweep.sh $<TARGET_FILE:panservo>
                 ${PROJECT_SOURCE_DIR})
# It starts a cluster's daemons of its own: alone, with a timeout above the script's own waits.
set_tests_properties(Tools.SlurmSweep PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
add_test(NAME Tools.ParallelSweep
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_parallel_sweep.sh $<TARGET_FILE:panservo>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(Tools.ParallelSweep PROPERTIES TIMEOUT 120)
# The hostile-input probe (tests/tools/hostile_probe.py, docs/testing.md): every case at the exit
# status README.md's rule asks for, no crash, hang, false success or silent loss. It mounts
# small tmpfs file systems for the full-disk cases where it may.
if(TARGET panservo_python AND TARGET panservo_plugin_vision AND TARGET panservo_render)
  add_test(NAME Tools.HostileProbe
           COMMAND ${PANSERVO_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/hostile_probe.py
                   ${PROJECT_BINARY_DIR})
  set_tests_properties(Tools.HostileProbe PROPERTIES TIMEOUT 1200)
endif()
