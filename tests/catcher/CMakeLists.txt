# The real-time pipeline closed loop on the analytic Panda's rigid-arm plant: every build.
imacatch_add_test(test_pipeline_rigid_arm SOURCES test_pipeline_rigid_arm.cpp DEPS imacatch_catcher imacatch_model
  ALLOC_COUNTER TIMEOUT 120)
if(TARGET imacatch_experiment)
  # The pipeline driven by the testbed (scenarios and trials from the experiment block).
  imacatch_add_test(test_pipeline SOURCES test_pipeline.cpp DEPS imacatch_experiment ALLOC_COUNTER TIMEOUT 300)
  # Per-method behaviour between the end of the estimated trajectory and the detected impact.
  imacatch_add_test(test_pre_impact SOURCES test_pre_impact.cpp DEPS imacatch_experiment)
endif()
# The POC level-out duration of a tilted basket (closed forms, SVD pseudo-inverse on the Panda).
imacatch_add_test(test_level_out SOURCES test_level_out.cpp DEPS imacatch_catcher imacatch_model)
