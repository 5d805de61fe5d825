#pragma once
// The 1 kHz trial log: one row per control tick, the schema of log.csv (DESIGN.md contract).
// A real robot's log in the same schema is scored exactly like a simulated one.
#include "imacatch/error.hpp"
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace imacatch::metrics {

enum class Phase : std::uint8_t { PRC, POC };
const char* to_string(Phase p);

inline constexpr double kNotAvailable = std::numeric_limits<double>::quiet_NaN();

// A short status word of a log row (plan_status, controller_status), stored inline so that a
// row never allocates; empty = none on this row.
struct Label {
  std::array<char, 24> text{};
  void set(std::string_view s) noexcept;   // truncated to 23 characters
  std::string_view view() const noexcept;
  bool empty() const noexcept { return text[0] == '\0'; }
};

struct LogRow {
  double t_s = 0.0;
  Phase phase = Phase::PRC;
  Eigen::Vector3d x_m = Eigen::Vector3d::Zero();     // basket (catching point), actual
  Eigen::Vector3d v_mps = Eigen::Vector3d::Zero();   // basket, actual
  Eigen::Vector3d xd_m = Eigen::Vector3d::Zero();    // reference
  Eigen::Vector3d ball_x_m = Eigen::Vector3d::Zero();   // ball, true
  Eigen::Vector3d ball_v_mps = Eigen::Vector3d::Zero(); // ball, true
  // Interaction force in the world frame (what F_max, LOI and DRI use, as the paper's "interaction
  // force F_z"): the F/T reading tared at the start of the trial (the basket's own weight removed,
  // as a lab biases its sensor) minus the basket's own inertia m_tool a (control::ImpactDetector's
  // compensation): a ball resting in the basket reads F_z = +m g.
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
  // The tared F/T reading itself, without the inertia compensation (columns Fx_raw_N..).
  Eigen::Vector3d F_raw_N = Eigen::Vector3d::Constant(kNotAvailable);
  double m_u_kg = kNotAvailable;             // reflected mass eq:rmm_def along the impact direction
  Label plan_status;                         // the re-plan's status on the ticks the planner ran
  Label controller_status;                   // HqpController status of this tick
  bool box_limited = false;                  // the joint box kept the CLIK from its target
  bool torque_saturated = false;             // the commanded torque was clamped to tau_max
  Eigen::Vector3d normal = Eigen::Vector3d::Constant(kNotAvailable);  // basket normal (world), actual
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

// A free-text CSV field (lock reasons, errors): separators, quotes and line breaks replaced.
std::string csv_text_field(const std::string& s);

// Writes log.csv: header, then one row per tick. NaN values are written as empty fields; numbers
// as %.9g. After the per-row columns come three trial-level ones, so that a log alone can be
// scored exactly like the trial that wrote it: `ball_mass_kg` (every row), `released` (1 from
// the ball's release on) and `lock_reason` (the safety lock's reason on the locked rows; commas,
// quotes and line breaks in it are replaced by ';', '\'' and ' ').
void write_csv(const TrialLog& log, std::ostream& out);

// A log.csv that cannot be read throws FileError (imacatch/error.hpp): the message names the
// source, and for a bad field the line (1-based, the header is line 1) and the column.

// Reads the schema write_csv writes (or any CSV with the same column names, e.g. a real robot's
// log). Columns are found by header name, in any order; unknown columns are ignored.
//  - required (DESIGN.md contract): t_s, phase, x_m..z_m, vx_mps..vz_mps, xd_m..zd_m,
//    ball_x_m..ball_z_m, ball_vx_mps..ball_vz_mps, Fx_N..Fz_N, in_contact, Kp_z, tau1_Nm..tau7_Nm,
//    w_fd; a missing one is an error that names it;
//  - optional: every other column write_csv writes; a missing numeric column reads as NaN (the
//    metrics that need it are null), a missing flag (safety_locked, measurement) as 0;
//  - an empty field is NaN (a flag: 0); a malformed number, a phase other than PRC/POC, or a row
//    with the wrong number of fields throws FileError naming source, line and column.
// Trial-level fields: dt_s = median spacing of t_s (snapped to 1 µs); ball_mass_kg from its
// column (else 0.1 kg, the paper's ball); t_release_s = t of the first row with released = 1
// (else the first row's t); safety_lock = any row locked, t_lock_s = the first locked row's t,
// lock_reason = the first non-empty lock_reason field. t_c_est_s / x_c_est_m stay empty: the
// metrics take the estimate from the per-row tc_est_s / xc_est_* columns.
// Round trip: read_csv(write_csv(log)) holds the logged values rounded to 9 significant digits,
// and writing it again gives the same text byte for byte.
TrialLog read_csv(std::istream& in, const std::string& source);
TrialLog read_csv(const std::filesystem::path& path);

}  // namespace imacatch::metrics
