#pragma once
// From a scenario to the configurations of the testbed, the pipeline and the sensors.
#include "imacatch/experiment/object_sensor.hpp"
#include "imacatch/experiment/stereo_object_sensor.hpp"
#include "imacatch/catcher/pipeline.hpp"
#include "imacatch/experiment/scenario.hpp"
#include "imacatch/sim/testbed.hpp"

#include <memory>

namespace imacatch::experiment {

using catcher::PipelineConfig;

struct TrialSetup {
  sim::TestbedConfig testbed;
  PipelineConfig pipeline;
  DirectSensorConfig direct;
  std::unique_ptr<control::StiffnessProfile> vic_profile;  // referenced by pipeline.vic_profile
};

// Throws ConfigError naming the field (e.g. a stiffness model file that cannot be read).
TrialSetup make_trial_setup(const Scenario& sc);
EventSensorConfig make_event_sensor_config(const Scenario& sc, const sim::Testbed& bed);
// perception.cameras: 2 (the two pinhole cameras of the scenario's stereo_* keys).
StereoSensorConfig make_stereo_sensor_config(const Scenario& sc, const sim::Testbed& bed);

// The learned VIC profile of a model file (vic_profile.cpp); throws FileError (the file cannot be read) or ConfigError.
std::unique_ptr<control::StiffnessProfile> load_vic_profile(const std::string& path, const std::string& field);

}  // namespace imacatch::experiment
