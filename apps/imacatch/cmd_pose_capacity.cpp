// imacatch pose-capacity [SCENARIO.yaml] [--q0 q1,...,q7] [--set key=value]... [--search]
// Cartesian speed and acceleration capacity of the start pose and of the catch pose below it
// (sim/pose_capacity.hpp), and with --search the documented choice of the start pose
// (docs/lab-identification.md, "Start pose and catch point"):
//   at the start pose, the catch pose (0.12 m lower) and the POC end (d_lim = 0.13 m lower):
//   speed capacity in the controller's 0.8 box >= 1 m/s along -z and along the throw direction,
//   acceleration capacity along -z >= 6 m/s^2 (the planner's a_max), joint-limit margin >= 0.3 rad;
//   among the poses that pass, the largest min(v / 1, a / 6, margin / 0.3).
// With --reach, the catching point's reach radius per azimuth (sim::reach_radius): the largest
// distance from the base's z axis at which every joint of the catch pose can still stop from the
// controller's velocity box before its position box, and the POC end d_lim below is inside that
// box (sim::reach_margins); the smallest over the azimuths is the scenario's catch.reach_radius_m.
#include "command_registry.hpp"

#include "imacatch/experiment/scenario.hpp"
#include "imacatch/experiment/trial.hpp"
#include "imacatch/model/mujoco_robot_model.hpp"
#include "imacatch/sim/pose_capacity.hpp"
#include "imacatch/sim/testbed.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>
#include <sstream>

namespace {

using imacatch::control::Vec7;

struct PoseOptions {
  std::string scenario;
  std::vector<double> q0;
  std::vector<std::string> set;
  bool search = false;
  double start_z = 0.47, drop_m = 0.12, d_lim_m = 0.13;
  double x_min = 0.40, x_max = 0.75, x_step = 0.05, y = 0.0;
  int seeds = 120;
  bool reach = false;
  double az_min_deg = -60.0, az_max_deg = 0.0, az_step_deg = 15.0;
};

// -z (the drop), the throw-2d nominal ball direction at the catch height, +y.
std::vector<Eigen::Vector3d> directions() {
  return {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0.442, -0.897), Eigen::Vector3d(0, 1, 0)};
}
const char* direction_name(std::size_t i) {
  static const char* n[] = {"-z (drop)", "throw (0,.44,-.90)", "+y"};
  return n[i];
}

struct Criterion {
  double min_speed = 1.0, min_accel = 6.0, min_margin = 0.3;
};

// min over the three poses of min(v_down/1, v_throw/1, a_down/6, margin/0.3).
double score(const std::vector<imacatch::sim::PoseCapacity>& poses, const Criterion& c) {
  double s = 1e9;
  for (const auto& p : poses) {
    s = std::min({s, p.speed_box[0].value / c.min_speed, p.speed_box[1].value / c.min_speed, p.accel[0].value / c.min_accel,
                  p.limit_margin_rad / c.min_margin});
  }
  return s;
}

void print_pose(const char* title, const Vec7& q, const imacatch::sim::PoseCapacity& p) {
  std::printf("%s: catching point (%.4f, %.4f, %.4f) m, normal (%.3f, %.3f, %.3f)\n", title, p.position.x(), p.position.y(),
              p.position.z(), p.normal.x(), p.normal.y(), p.normal.z());
  std::printf("  q = [");
  for (int i = 0; i < 7; ++i) std::printf("%.6f%s", q(i), i < 6 ? ", " : "]\n");
  std::printf("  joint-limit margin %.3f rad (joint %d), manipulability %.4f\n", p.limit_margin_rad, p.limit_margin_joint,
              p.manipulability);
  std::printf("  %-20s %12s %12s %14s\n", "direction", "v full [m/s]", "v 0.8 [m/s]", "a rest [m/s2]");
  for (std::size_t i = 0; i < p.directions.size(); ++i)
    std::printf("  %-20s %7.3f (j%d) %7.3f (j%d) %9.3f (j%d)%s\n", direction_name(i), p.speed_full[i].value,
                p.speed_full[i].binding_joint, p.speed_box[i].value, p.speed_box[i].binding_joint, p.accel[i].value,
                p.accel[i].binding_joint, p.speed_full[i].singular ? " singular" : "");
}

// The start pose and the two poses below it (catch, POC end), by continuation from q.
bool pose_chain(imacatch::model::MujocoRobotModel& rm, const imacatch::sim::CapacityLimits& lim, const Vec7& q, const PoseOptions& o,
                std::vector<Vec7>& qs, std::vector<imacatch::sim::PoseCapacity>& caps) {
  qs = {q};
  rm.update(q, Vec7::Zero());
  const Eigen::Vector3d p0 = rm.catch_position();
  for (double dz : {o.drop_m, o.drop_m + o.d_lim_m}) {
    Vec7 qn = qs.back();
    if (!imacatch::sim::solve_basket_pose(rm, lim, p0 - Eigen::Vector3d(0, 0, dz), qn)) return false;
    qs.push_back(qn);
  }
  caps.clear();
  for (const auto& qq : qs) caps.push_back(imacatch::sim::pose_capacity(rm, qq, directions(), lim));
  return true;
}

void search(imacatch::model::MujocoRobotModel& rm, const imacatch::sim::CapacityLimits& lim, const PoseOptions& o) {
  const Criterion crit;
  std::printf("search: start points (x, %.2f, %.2f), x = %.2f..%.2f step %.3f; %d random seeds each; criterion: v(0.8 box) >= %.1f m/s "
              "along -z and the throw direction, a(-z) >= %.1f m/s^2, margin >= %.2f rad, at start, catch (-%.2f m) and POC end "
              "(-%.2f m)\n",
              o.y, o.start_z, o.x_min, o.x_max, o.x_step, o.seeds, crit.min_speed, crit.min_accel, crit.min_margin, o.drop_m, o.drop_m + o.d_lim_m);
  std::printf("%6s %8s %10s %10s %10s %10s %6s\n", "x [m]", "score", "v-z min", "v-thr min", "a-z min", "margin", "pass");
  std::mt19937 rng(1);
  double best_score = -1.0;
  Vec7 best_q = Vec7::Zero();
  const int nx = static_cast<int>(std::floor((o.x_max - o.x_min) / o.x_step + 1e-9));
  for (int xi = 0; xi <= nx; ++xi) {
    const Eigen::Vector3d target(o.x_min + o.x_step * xi, o.y, o.start_z);
    double bs = -1.0;
    std::vector<imacatch::sim::PoseCapacity> bc;
    Vec7 bq = Vec7::Zero();
    for (int s = 0; s < o.seeds; ++s) {
      Vec7 q;
      for (int i = 0; i < 7; ++i) q(i) = std::uniform_real_distribution<double>(lim.q_min(i) + 0.3, lim.q_max(i) - 0.3)(rng);
      if (!imacatch::sim::solve_basket_pose(rm, lim, target, q)) continue;
      std::vector<Vec7> qs;
      std::vector<imacatch::sim::PoseCapacity> caps;
      if (!pose_chain(rm, lim, q, o, qs, caps)) continue;
      const double sc = score(caps, crit);
      if (sc > bs) {
        bs = sc;
        bc = caps;
        bq = q;
      }
    }
    if (bs < 0.0) {
      std::printf("%6.2f %8s (no pose found)\n", target.x(), "-");
      continue;
    }
    double vz = 1e9, vt = 1e9, az = 1e9, mg = 1e9;
    for (const auto& c : bc) {
      vz = std::min(vz, c.speed_box[0].value);
      vt = std::min(vt, c.speed_box[1].value);
      az = std::min(az, c.accel[0].value);
      mg = std::min(mg, c.limit_margin_rad);
    }
    std::printf("%6.2f %8.3f %10.3f %10.3f %10.3f %10.3f %6s\n", target.x(), bs, vz, vt, az, mg, bs >= 1.0 ? "yes" : "no");
    if (bs > best_score) {
      best_score = bs;
      best_q = bq;
    }
  }
  std::fflush(stdout);
  if (best_score < 0.0) throw imacatch::app::CommandError("pose-capacity --search: no pose found", imacatch::app::kExitNotSuccess);
  std::printf("chosen start pose (largest score%s):\n", best_score >= 1.0 ? ", passes the criterion" : ", FAILS the criterion");
  std::vector<Vec7> qs;
  std::vector<imacatch::sim::PoseCapacity> caps;
  pose_chain(rm, lim, best_q, o, qs, caps);
  print_pose("start", qs[0], caps[0]);
  print_pose("catch", qs[1], caps[1]);
  print_pose("POC end", qs[2], caps[2]);
  if (best_score < 1.0) throw imacatch::app::CommandError("no pose passes the criterion", imacatch::app::kExitNotSuccess);
}

// --reach: the reach radius (sim::reach_radius) over the azimuths, at the catching height and
// d_lim below it (the POC end), with the criterion's margins (sim::reach_margins); the smallest
// is the scenario's catch.reach_radius_m.
void reach(imacatch::model::MujocoRobotModel& rm, const imacatch::sim::CapacityLimits& lim, const Vec7& q0,
           const imacatch::experiment::Scenario& sc, const PoseOptions& o) {
  imacatch::sim::ReachQuery rq;
  rq.heights = {sc.catch_height_m, sc.catch_height_m - sc.poc.d_lim_m};
  Vec7 at_catch, at_rest;
  imacatch::sim::reach_margins(imacatch::control::JointLimitsConfig{}, at_catch, at_rest);
  rq.required = {at_catch, at_rest};
  std::printf("reach: catching point walked radially out from %.2f m, basket horizontal, by continuation from the start pose;\n"
              "criterion: at the catch (z = %.3f m) every joint stops from the controller's velocity box before its position box\n"
              "(margin [rad] %.3f %.3f %.3f %.3f %.3f %.3f %.3f); at the POC end (z = %.3f m, d_lim below) the position box (%.3f rad)\n",
              rq.r_start_m, rq.heights[0], at_catch(0), at_catch(1), at_catch(2), at_catch(3), at_catch(4), at_catch(5),
              at_catch(6), rq.heights[1], at_rest(0));
  std::printf("%14s %12s %10s %22s\n", "azimuth [deg]", "radius [m]", "slack", "binding just beyond");
  double smallest = INFINITY;
  const int n = static_cast<int>(std::floor((o.az_max_deg - o.az_min_deg) / o.az_step_deg + 1e-9));
  for (int k = 0; k <= n; ++k) {
    const double az = o.az_min_deg + o.az_step_deg * k;
    rq.azimuth_rad = az * M_PI / 180.0;
    const imacatch::sim::ReachResult r = imacatch::sim::reach_radius(rm, lim, q0, rq);
    if (!r.found) {
      std::printf("%14.1f %12s (the poses at %.2f m already fail)\n", az, "-", rq.r_start_m);
      continue;
    }
    const char* where = r.binding_height == 0 ? "catch" : "POC end";
    if (r.binding_joint > 0)
      std::printf("%14.1f %12.4f %10.4f %14s joint %d\n", az, r.radius_m, r.slack_rad, where, r.binding_joint);
    else
      std::printf("%14.1f %12.4f %10.4f %14s no pose\n", az, r.radius_m, r.slack_rad, where);
    smallest = std::min(smallest, r.radius_m);
  }
  std::fflush(stdout);
  if (!std::isfinite(smallest)) throw imacatch::app::CommandError("pose-capacity --reach: no reachable azimuth", imacatch::app::kExitNotSuccess);
  std::printf("reach radius (smallest over the azimuths): %.3f m  -> catch.reach_radius_m\n", smallest);
}

void setup_pose_capacity(CLI::App& sub) {
  auto o = std::make_shared<PoseOptions>();
  sub.add_option("scenario", o->scenario, "scenario file for robot.q0_rad (default: the testbed's q0)");
  sub.add_option("--q0", o->q0, "start pose, 7 joint angles [rad] (comma separated)")->delimiter(',')->expected(7);
  sub.add_option("--set", o->set, "override a scenario field")->take_all();
  sub.add_flag("--search", o->search, "choose the start pose by the documented criterion (maximin score over --x-min..--x-max)");
  sub.add_option("--x-min", o->x_min, "--search: first start x [m]");
  sub.add_option("--x-max", o->x_max, "--search: last start x [m]");
  sub.add_option("--x-step", o->x_step, "--search: start x step [m]")->check(CLI::PositiveNumber);
  sub.add_option("--y", o->y, "--search: start y [m]");
  sub.add_option("--seeds", o->seeds, "--search: random IK seeds per start point")->check(CLI::Range(1, 10000));
  sub.add_flag("--reach", o->reach, "the catching point's reach radius per azimuth (catch.reach_radius_m; documented criterion)");
  sub.add_option("--azimuth-min", o->az_min_deg, "--reach: first azimuth [deg] (default -60)")->check(CLI::Range(-180.0, 180.0));
  sub.add_option("--azimuth-max", o->az_max_deg, "--reach: last azimuth [deg] (default 0)")->check(CLI::Range(-180.0, 180.0));
  sub.add_option("--azimuth-step", o->az_step_deg, "--reach: azimuth step [deg] (default 15)")->check(CLI::PositiveNumber);
  sub.callback([o] {
    using namespace imacatch;
    sim::TestbedConfig cfg;
    experiment::Scenario scenario;
    if (!o->scenario.empty()) {
      scenario = experiment::load_scenario(o->scenario, experiment::parse_overrides(o->set));
      cfg = experiment::testbed_config(scenario);
    }
    const sim::Testbed bed(cfg);
    model::MujocoRobotModel rm(bed.model());
    const sim::CapacityLimits lim = sim::panda_limits();
    if (o->search) return search(rm, lim, *o);
    if (o->reach) return reach(rm, lim, cfg.q0, scenario, *o);
    Vec7 q = cfg.q0;
    if (!o->q0.empty()) {
      for (int i = 0; i < 7; ++i) q(i) = o->q0[static_cast<std::size_t>(i)];
      for (int i = 0; i < 7; ++i)
        if (!(q(i) > lim.q_min(i) && q(i) < lim.q_max(i)))
          throw app::CommandError("--q0: joint " + std::to_string(i + 1) + " value " + std::to_string(q(i)) + " outside its range",
                                  app::kExitBadInput);
    }
    std::vector<Vec7> qs;
    std::vector<sim::PoseCapacity> caps;
    if (!pose_chain(rm, lim, q, *o, qs, caps)) {
      print_pose("start", q, sim::pose_capacity(rm, q, directions(), lim));
      throw app::CommandError("the basket cannot be kept horizontal down to the catch/POC-end heights from this pose",
                              app::kExitNotSuccess);
    }
    print_pose("start", qs[0], caps[0]);
    print_pose("catch", qs[1], caps[1]);
    print_pose("POC end", qs[2], caps[2]);
    const double sc = score(caps, Criterion{});
    std::printf("criterion score %.3f (>= 1 passes)\n", sc);
    std::fflush(stdout);
    if (sc < 1.0)
      throw app::CommandError("the pose fails the start-pose criterion (score " + std::to_string(sc) + " < 1)",
                              app::kExitNotSuccess);
  });
}

const imacatch::app::CommandRegistrar reg{"pose-capacity", "Cartesian speed/acceleration capacity of a start pose (exact LP)",
                                          &setup_pose_capacity};

}  // namespace
