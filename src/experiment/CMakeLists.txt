# The experiment harness (scenarios, simulated sensors, trials, the metrics.json document): drives
# the real-time pipeline (catcher/) against the MuJoCo testbed (sim/). With MuJoCo only.
if(NOT TARGET imacatch_sim)
  return()
endif()
set(EXPERIMENT_SOURCES scenario.cpp yaml_reader.cpp object_sensor.cpp stereo_object_sensor.cpp thrower.cpp trial_setup.cpp trial.cpp trial_document.cpp sweep.cpp)
set(EXPERIMENT_DEPS Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json imacatch_catcher imacatch_metrics imacatch_sim
    imacatch_model_mujoco imacatch_perception Threads::Threads)
if(TARGET imacatch_learning)
  list(APPEND EXPERIMENT_SOURCES vic_profile.cpp)
  list(APPEND EXPERIMENT_DEPS imacatch_learning)
else()
  list(APPEND EXPERIMENT_SOURCES vic_profile_missing.cpp)
endif()
imacatch_add_library(experiment SOURCES ${EXPERIMENT_SOURCES} DEPS ${EXPERIMENT_DEPS})
