if(NOT TARGET imacatch)
  return()
endif()
# issue 15: the CLI's failure cases end to end (exit codes, messages, no partial outputs).
imacatch_add_test(test_cli_robustness SOURCES test_cli_robustness.cpp DEPS nlohmann_json::nlohmann_json TIMEOUT 120)
target_compile_definitions(test_cli_robustness PRIVATE IMACATCH_CLI="$<TARGET_FILE:imacatch>")
add_dependencies(test_cli_robustness imacatch)

# issue 20: `sweep --slurm` on a real single-node Slurm started and stopped by the test itself
# (tests/slurm/slurm_cluster.sh); skipped (77) unless root. One Slurm at a time (RESOURCE_LOCK).
add_test(NAME slurm_sweep
  COMMAND bash ${IMACATCH_SOURCE_DIR}/tests/slurm/test_slurm_sweep.sh $<TARGET_FILE:imacatch>
          ${IMACATCH_SOURCE_DIR}/configs/drop-1d.yaml)
set_tests_properties(slurm_sweep PROPERTIES TIMEOUT 90 SKIP_RETURN_CODE 77 RESOURCE_LOCK slurm)
imacatch_add_test(test_slurm_cli SOURCES test_slurm_cli.cpp DEPS nlohmann_json::nlohmann_json TIMEOUT 60)
target_compile_definitions(test_slurm_cli PRIVATE IMACATCH_CLI="$<TARGET_FILE:imacatch>")
add_dependencies(test_slurm_cli imacatch)
