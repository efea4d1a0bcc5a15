# A sharded `earol bench paper` sweep on a one-node Slurm cluster the test starts and stops
# itself (label cluster; skipped, saying so, when slurm-wlm or munge is not installed).
if(NOT TARGET earol_app)
  return()
endif()
add_test(NAME cluster_slurm_paper_sweep
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_paper_sweep.sh $<TARGET_FILE:earol_app>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/slurm_paper_sweep)
set_tests_properties(cluster_slurm_paper_sweep PROPERTIES LABELS cluster SKIP_RETURN_CODE 77 TIMEOUT 1800)
