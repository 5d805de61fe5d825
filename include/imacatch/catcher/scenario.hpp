#pragma once
// A scenario: everything that defines one catching experiment (configs/*.yaml). Loaded and
// validated at the boundary; the blocks receive plain values.
#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace imacatch::catcher {

// Thrown for any invalid scenario: the message names the file and the field.
struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct BallScenario {
  double mass_kg = 0.1;        // paper: 3D-printed hard-plastic ball, 0.1 kg
  double radius_m = 0.031;     // Ø 62 mm
  double restitution = 0.6;    // testbed default: sim::kDefaultRestitution (testbed.hpp)
  bool release_over_basket = true;  // x, y of the release taken from the basket's start position
  Eigen::Vector3d release_position_m{0.0, 0.0, 0.67};  // x, y ignored when release_over_basket
  Eigen::Vector3d release_velocity_mps = Eigen::Vector3d::Zero();
  double release_time_s = 0.1;  // the ball is held still until then
};

struct ForceSensorScenario {
  double noise_force_N = 0.0;
  double noise_torque_Nm = 0.0;
  double bandwidth_hz = 0.0;  // 0: no low-pass
};

struct PostCatchScenario {
  double t_poc_s = 0.2;   // Δt_poc
  double d_lim_m = 0.13;  // d_lim
  double force_threshold_N = 3.0;  // F_th
};

struct Scenario {
  std::string name;
  std::string source_file;
  std::string method = "HOLD";
  double duration_s = 1.5;
  std::uint64_t seed = 1;
  double catch_height_m = 0.35;
  std::optional<Eigen::Matrix<double, 7, 1>> q0_rad;  // default: the testbed's catching pose
  BallScenario ball;
  ForceSensorScenario ft_sensor;
  PostCatchScenario poc;
  bool safety_enabled = true;
};

// The method names of the paper (PRC-POC[-DIM]) plus HOLD (robot holds its start pose).
const std::vector<std::string>& known_methods();
bool is_known_method(const std::string& method);

// key=value overrides (dotted keys, YAML values), applied before validation.
using Overrides = std::vector<std::pair<std::string, std::string>>;
Overrides parse_overrides(const std::vector<std::string>& assignments);

// Reads and validates a scenario file; throws ScenarioError naming the file and field.
Scenario load_scenario(const std::string& path, const Overrides& overrides = {});
// Same from YAML text (source names the origin in messages).
Scenario parse_scenario(const std::string& yaml_text, const std::string& source,
                        const Overrides& overrides = {});

}  // namespace imacatch::catcher
