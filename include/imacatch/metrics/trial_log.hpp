#pragma once
// The 1 kHz trial log: one row per control tick, the schema of log.csv (DESIGN.md contract).
// A real robot's log in the same schema is scored exactly like a simulated one.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace imacatch::metrics {

enum class Phase : std::uint8_t { PRC, POC };
const char* to_string(Phase p);

inline constexpr double kNotAvailable = std::numeric_limits<double>::quiet_NaN();

struct LogRow {
  double t_s = 0.0;
  Phase phase = Phase::PRC;
  Eigen::Vector3d x_m = Eigen::Vector3d::Zero();     // basket (catching point), actual
  Eigen::Vector3d v_mps = Eigen::Vector3d::Zero();   // basket, actual
  Eigen::Vector3d xd_m = Eigen::Vector3d::Zero();    // reference
  Eigen::Vector3d ball_x_m = Eigen::Vector3d::Zero();   // ball, true
  Eigen::Vector3d ball_v_mps = Eigen::Vector3d::Zero(); // ball, true
  // F/T reading in the world frame, tared at the start of the trial (the basket's own weight
  // removed, as a lab biases its sensor): a ball resting in the basket reads F_z = +m g.
  Eigen::Vector3d F_N = Eigen::Vector3d::Zero();
  bool in_contact = false;
  double Kp_z = kNotAvailable;               // Cartesian z stiffness gain of the CLIK task
  std::array<double, 7> tau_Nm{};            // link-side joint torques (measured)
  std::array<double, 7> tau_cmd_Nm{};        // commanded joint torques
  double w_fd = kNotAvailable;               // dynamic impact measure eq:dm_index
  bool safety_locked = false;
  // Appended columns (after the contract's): the robot's joint positions (so a run can be
  // replayed and rendered), and what the pipeline believed at this tick.
  std::array<double, 7> q_rad{};             // measured joint positions
  Eigen::Vector3d ball_est_m = Eigen::Vector3d::Constant(kNotAvailable);  // Kalman estimate
  Eigen::Vector3d xc_est_m = Eigen::Vector3d::Constant(kNotAvailable);    // predicted catch point
  double tc_est_s = kNotAvailable;           // predicted catch time (absolute, s)
  double Kd_z = kNotAvailable;               // learned/used Cartesian z stiffness K_d (N/m), VIC
  bool measurement = false;                  // a perception measurement arrived at this tick
};

struct TrialLog {
  double dt_s = 0.001;
  double ball_mass_kg = 0.1;
  double t_release_s = 0.0;
  std::optional<double> t_c_est_s;             // estimated catching instant t_c
  std::optional<Eigen::Vector3d> x_c_est_m;    // estimated catching point x_o(t_c)
  bool safety_lock = false;
  std::string lock_reason;
  double t_lock_s = -1.0;
  std::vector<LogRow> rows;
};

// Writes log.csv: header, then one row per tick. NaN values are written as empty fields.
void write_csv(const TrialLog& log, std::ostream& out);

}  // namespace imacatch::metrics
