// Offline search for the testbed's initial configuration q0 (TestbedConfig::q0). Not a test:
//   build-*/tests/sim/sim_find_q0 [x y z]     (default 0.45 0.0 0.47)
// Finds q with the catching point at (x, y, z), the basket normal = world +z, from random seeds
// (damped least squares on the 5 constrained directions, the yaw about z left free, with a
// null-space pull towards the seed), keeps those from which the same orientation is reachable at
// z = 0.35 m and z = 0.22 m (catch height and d_lim = 0.13 m below it) by continuation, and
// prints the best by (min manipulability over the three heights) x (min joint-limit margin),
// and the same score for the configured default q0 (which came from an earlier run of this
// search with the null-space pull towards the range centres; the solutions form a family of
// near-equivalent arm postures differing mainly in the basket's yaw, q7).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include <Eigen/Dense>
#include <mujoco/mujoco.h>

#include "imacatch/model/mujoco_robot_model.hpp"
#include "imacatch/sim/testbed.hpp"
#include "test_paths.hpp"

using imacatch::model::MujocoRobotModel;
using imacatch::control::Vec7;

namespace {

Vec7 qmin, qmax;

bool solve(MujocoRobotModel& rm, Vec7& q, const Eigen::Vector3d& target, const Vec7& q_nominal) {
  for (int it = 0; it < 600; ++it) {
    rm.update(q, Vec7::Zero());
    const Eigen::Vector3d z = rm.catch_rotation().col(2);
    const Eigen::Vector3d eo = z.cross(Eigen::Vector3d::UnitZ());
    Eigen::Matrix<double, 5, 1> e;
    e << target - rm.catch_position(), eo.x(), eo.y();
    Eigen::Matrix<double, 5, 7> j;
    j.topRows<3>() = rm.jacobian().topRows<3>();
    j.bottomRows<2>() = rm.jacobian().block<2, 7>(3, 0);
    const bool refine = it >= 500;  // last iterations: pure Gauss-Newton, no null-space pull
    const double lambda = refine ? 1e-12 : 1e-6;
    const Eigen::Matrix<double, 7, 5> jp =
        j.transpose() * (j * j.transpose() + lambda * Eigen::Matrix<double, 5, 5>::Identity()).inverse();
    const Eigen::Matrix<double, 7, 7> n = Eigen::Matrix<double, 7, 7>::Identity() - jp * j;
    q += 0.5 * (jp * e + (refine ? 0.0 : 0.1) * (n * (q_nominal - q)));
    q = q.cwiseMax(qmin).cwiseMin(qmax);
  }
  rm.update(q, Vec7::Zero());
  return (target - rm.catch_position()).norm() < 1e-9 && (rm.catch_rotation().col(2) - Eigen::Vector3d::UnitZ()).norm() < 1e-9;
}

void quality(MujocoRobotModel& rm, const Vec7& q, double& manip, double& margin) {
  rm.update(q, Vec7::Zero());
  manip = std::sqrt((rm.jacobian() * rm.jacobian().transpose()).determinant());
  margin = std::min((q - qmin).minCoeff(), (qmax - q).minCoeff());
}

}  // namespace

int main(int argc, char** argv) {
  const Eigen::Vector3d p0(argc > 3 ? std::atof(argv[1]) : 0.45, argc > 3 ? std::atof(argv[2]) : 0.0,
                           argc > 3 ? std::atof(argv[3]) : 0.47);
  char err[1024] = {0};
  const std::string file = (imacatch::test::model_dir() / "panda_basket.xml").string();
  mjModel* m = mj_loadXML(file.c_str(), nullptr, err, sizeof(err));
  if (m == nullptr) {
    std::fprintf(stderr, "cannot load %s: %s\n", file.c_str(), err);
    return 1;
  }
  for (int i = 0; i < 7; ++i) {
    qmin(i) = m->jnt_range[2 * i];
    qmax(i) = m->jnt_range[2 * i + 1];
  }
  MujocoRobotModel rm(m);
  std::mt19937 rng(1);
  double best = -1.0;
  Vec7 q_best = Vec7::Zero();
  for (int s = 0; s < 400; ++s) {
    Vec7 seed;
    for (int i = 0; i < 7; ++i) seed(i) = std::uniform_real_distribution<double>(qmin(i) + 0.3, qmax(i) - 0.3)(rng);
    Vec7 q = seed;
    if (!solve(rm, q, p0, seed)) continue;
    Vec7 q2 = q, q3 = q;
    if (!solve(rm, q2, Eigen::Vector3d(p0.x(), p0.y(), 0.35), q)) continue;
    if (!solve(rm, q3, Eigen::Vector3d(p0.x(), p0.y(), 0.22), q2)) continue;
    double m1, g1, m2, g2, m3, g3;
    quality(rm, q, m1, g1);
    quality(rm, q2, m2, g2);
    quality(rm, q3, m3, g3);
    const double score = std::min({m1, m2, m3}) * std::min({g1, g2, g3, 0.5});
    if (score > best) {
      best = score;
      q_best = q;
      std::printf("seed %d: score %.4f, manipulability %.4f %.4f %.4f, limit margin %.3f %.3f %.3f rad\n", s, score, m1, m2, m3, g1,
                  g2, g3);
    }
  }
  if (best < 0.0) {
    std::printf("no configuration found\n");
    mj_deleteModel(m);
    return 1;
  }
  {
    const Vec7 q = imacatch::sim::TestbedConfig{}.q0;
    Vec7 q2 = q, q3 = q;
    rm.update(q, Vec7::Zero());
    const bool ok = (rm.catch_position() - p0).norm() < 1e-5 && solve(rm, q2, Eigen::Vector3d(p0.x(), p0.y(), 0.35), q) &&
                    solve(rm, q3, Eigen::Vector3d(p0.x(), p0.y(), 0.22), q2);
    double m1, g1, m2, g2, m3, g3;
    quality(rm, q, m1, g1);
    quality(rm, q2, m2, g2);
    quality(rm, q3, m3, g3);
    std::printf("configured q0: %s, score %.4f, manipulability %.4f %.4f %.4f, limit margin %.3f %.3f %.3f rad\n",
                ok ? "valid" : "NOT valid for this target", std::min({m1, m2, m3}) * std::min({g1, g2, g3, 0.5}), m1, m2, m3, g1, g2,
                g3);
  }
  std::printf("best q0 found = ");
  for (int i = 0; i < 7; ++i) std::printf("%.6f%s", q_best(i), i < 6 ? ", " : "\n");
  mj_deleteModel(m);
  return 0;
}
