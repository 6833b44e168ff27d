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
