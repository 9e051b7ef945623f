# The Slurm job scripts of scripts/slurm/ on a real single-node cluster that
# each test starts and stops itself (scripts/slurm/local-cluster.sh; Debian's
# slurm-wlm and munge, scripts/install-deps.sh; docs/cluster.md):
#   slurm_harness  the cluster itself: a trivial array job and a dependent
#                  job, twice, a failing command, a run killed with SIGKILL
#                  whose daemons the next run stops (tests/slurm/harness.sh)
#   slurm_array    an array of 4 shards of `synthpipe run` and the merge job
#                  equal the one-process run byte for byte (tests/slurm/array.sh)
# Both are skipped (exit 77) only when slurm-wlm or munge is not installed, or
# when not run as root (the daemons run the jobs as root).  Not in sanitizer
# builds: the cluster is the same there, and the shard and merge code is
# tested by the tests of `synthpipe run` in every build.
if(SP_SANITIZE)
  return()
endif()
add_test(NAME slurm_harness
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/harness.sh
                 ${CMAKE_CURRENT_BINARY_DIR}/slurm/harness)
add_test(NAME slurm_array
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/array.sh $<TARGET_FILE:synthpipe_cli>
                 ${CMAKE_CURRENT_BINARY_DIR}/slurm/array)
set_tests_properties(slurm_harness slurm_array PROPERTIES
  LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 300 RESOURCE_LOCK slurm_cluster)
