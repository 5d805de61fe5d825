#include "imacatch/sim/pose_capacity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace imacatch::sim {

using control::Jacobian;
using control::Mat7;
using control::Vec7;

Lp2Result maximize_s(const std::vector<Lp2Row>& rows) {
  Lp2Result best;
  const double tol = 1e-10;
  const auto feasible = [&](double s, double a) {
    for (const auto& r : rows) {
      const double scale = std::max({1.0, std::abs(r.h), std::abs(r.c_s * s), std::abs(r.c_a * a)});
      if (r.c_s * s + r.c_a * a > r.h + tol * scale) return false;
    }
    return true;
  };
  best.s = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t j = i + 1; j < rows.size(); ++j) {
      const double det = rows[i].c_s * rows[j].c_a - rows[i].c_a * rows[j].c_s;
      if (std::abs(det) < 1e-14) continue;
      const double s = (rows[i].h * rows[j].c_a - rows[i].c_a * rows[j].h) / det;
      const double a = (rows[i].c_s * rows[j].h - rows[i].h * rows[j].c_s) / det;
      if (s > best.s && feasible(s, a)) {
        best.s = s;
        best.alpha = a;
        best.feasible = true;
      }
    }
  }
  if (!best.feasible) best.s = 0.0;
  // Unbounded if a feasible ray in +s exists: no row limits increasing s along the best alpha
  // direction. The callers' boxes always bound s; report rather than assume.
  if (best.feasible) {
    bool limited = false;
    for (const auto& r : rows) limited = limited || r.c_s > 0.0;
    best.bounded = limited;
  }
  return best;
}

namespace {

// qdot = s p + alpha n: a particular solution of J x = [d; 0] and the null direction.
bool split(const Jacobian& J, const Eigen::Vector3d& d, Vec7& p, Vec7& n) {
  Eigen::JacobiSVD<Jacobian> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  if (sv(5) < 1e-6 * sv(0)) return false;
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  rhs.head<3>() = d.normalized();
  p = svd.solve(rhs);
  n = svd.matrixV().col(6);
  return true;
}

int binding(const Vec7& x, const Vec7& bound) {
  int j = 0;
  for (int i = 1; i < 7; ++i)
    if (std::abs(x(i)) / bound(i) > std::abs(x(j)) / bound(j)) j = i;
  return j + 1;
}

// rows for lo <= (A p) s + (A n) alpha + off <= hi, for each component.
void add_box(std::vector<Lp2Row>& rows, const Vec7& ap, const Vec7& an, const Vec7& off, const Vec7& bound) {
  for (int i = 0; i < 7; ++i) {
    rows.push_back({ap(i), an(i), bound(i) - off(i)});
    rows.push_back({-ap(i), -an(i), bound(i) + off(i)});
  }
}

// The LP both capacities share: max s such that J x = s [d; 0] (x = s p + alpha n on J's null
// space) within the rows `add_rows(rows, p, n)` builds.
template <class AddRows>
DirectionalCapacity maximize_along(const Jacobian& J, const Eigen::Vector3d& d, AddRows add_rows) {
  DirectionalCapacity c;
  Vec7 p, n;
  if (!split(J, d, p, n)) {
    c.singular = true;
    return c;
  }
  std::vector<Lp2Row> rows;
  add_rows(rows, p, n);
  const Lp2Result r = maximize_s(rows);
  c.value = r.s;
  c.joint = r.s * p + r.alpha * n;
  return c;
}

}  // namespace

DirectionalCapacity speed_capacity(const Jacobian& J, const Eigen::Vector3d& d, const Vec7& bound) {
  DirectionalCapacity c = maximize_along(J, d, [&](std::vector<Lp2Row>& rows, const Vec7& p, const Vec7& n) {
    add_box(rows, p, n, Vec7::Zero(), bound);
  });
  if (!c.singular) c.binding_joint = binding(c.joint, bound);
  return c;
}

DirectionalCapacity acceleration_capacity(const Jacobian& J, const Mat7& M, const Vec7& g, const Eigen::Vector3d& d,
                                          const Vec7& ddq_bound, const Vec7& tau_max) {
  DirectionalCapacity c = maximize_along(J, d, [&](std::vector<Lp2Row>& rows, const Vec7& p, const Vec7& n) {
    add_box(rows, p, n, Vec7::Zero(), ddq_bound);
    add_box(rows, M * p, M * n, g, tau_max);
  });
  if (c.singular) return c;
  // Binding: the joint whose acceleration or torque bound is closest to active.
  const Vec7 tau = M * c.joint + g;
  int j = 0;
  double worst = -1.0;
  for (int i = 0; i < 7; ++i) {
    const double u = std::max(std::abs(c.joint(i)) / ddq_bound(i), std::abs(tau(i)) / tau_max(i));
    if (u > worst) {
      worst = u;
      j = i;
    }
  }
  c.binding_joint = j + 1;
  return c;
}

CapacityLimits panda_limits() {
  CapacityLimits l;
  l.q_min << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973;
  l.q_max << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973;
  l.dq_max << 2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61;
  l.ddq_max << 15, 7.5, 10, 12.5, 15, 20, 20;
  l.tau_max << 87, 87, 87, 87, 12, 12, 12;
  return l;
}

PoseCapacity pose_capacity(control::RobotModel& model, const Vec7& q, const std::vector<Eigen::Vector3d>& directions,
                           const CapacityLimits& limits) {
  PoseCapacity pc;
  model.update(q, Vec7::Zero());
  pc.position = model.catch_position();
  pc.normal = model.catch_rotation().col(2);
  const Jacobian& J = model.jacobian();
  pc.manipulability = std::sqrt(std::max(0.0, (J * J.transpose()).determinant()));
  const Vec7 lo = q - limits.q_min, hi = limits.q_max - q;
  pc.limit_margin_rad = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 7; ++i) {
    const double m = std::min(lo(i), hi(i));
    if (m < pc.limit_margin_rad) {
      pc.limit_margin_rad = m;
      pc.limit_margin_joint = i + 1;
    }
  }
  // Link-side inertia and gravity for the torque rows: the motors must supply M qddot + g.
  const Mat7 M = model.mass();
  const Vec7 g = model.gravity();
  for (const auto& d : directions) {
    pc.directions.push_back(d.normalized());
    pc.speed_full.push_back(speed_capacity(J, d, limits.dq_max));
    pc.speed_box.push_back(speed_capacity(J, d, limits.velocity_scale * limits.dq_max));
    pc.accel.push_back(acceleration_capacity(J, M, g, d, limits.ddq_max, limits.tau_max));
  }
  return pc;
}

bool solve_basket_pose(control::RobotModel& model, const CapacityLimits& limits, const Eigen::Vector3d& target, Vec7& q) {
  const Vec7 seed = q;
  for (int it = 0; it < 600; ++it) {
    model.update(q, Vec7::Zero());
    const Eigen::Vector3d z = model.catch_rotation().col(2);
    const Eigen::Vector3d eo = z.cross(Eigen::Vector3d::UnitZ());
    Eigen::Matrix<double, 5, 1> e;
    e << target - model.catch_position(), eo.x(), eo.y();
    Eigen::Matrix<double, 5, 7> j;
    j.topRows<3>() = model.jacobian().topRows<3>();
    j.bottomRows<2>() = model.jacobian().block<2, 7>(3, 0);
    const bool refine = it >= 500;  // last iterations: pure Gauss-Newton, no null-space pull
    const double lambda = refine ? 1e-12 : 1e-6;
    const Eigen::Matrix<double, 7, 5> jp =
        j.transpose() * (j * j.transpose() + lambda * Eigen::Matrix<double, 5, 5>::Identity()).inverse();
    const Mat7 nproj = Mat7::Identity() - jp * j;
    q += 0.5 * (jp * e + (refine ? 0.0 : 0.1) * (nproj * (seed - q)));
    q = q.cwiseMax(limits.q_min).cwiseMin(limits.q_max);
  }
  model.update(q, Vec7::Zero());
  return (target - model.catch_position()).norm() < 1e-9 && (model.catch_rotation().col(2) - Eigen::Vector3d::UnitZ()).norm() < 1e-9 &&
         ((q - limits.q_min).array() > 0.0).all() && ((limits.q_max - q).array() > 0.0).all();
}

namespace {
// min over joints of (distance to the nearer range end - required), and its 1-based joint.
double margin_slack(const Vec7& q, const CapacityLimits& limits, const Vec7& required, int& joint) {
  double m = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 7; ++i) {
    const double d = std::min(q(i) - limits.q_min(i), limits.q_max(i) - q(i)) - required(i);
    if (d < m) {
      m = d;
      joint = i + 1;
    }
  }
  return m;
}

// The poses at radius r (every height), continued from qs: their smallest slack, or -inf if a
// pose does not exist (joint -1).
double slack_at(control::RobotModel& model, const CapacityLimits& limits, const ReachQuery& rq, double r,
                std::vector<Vec7>& qs, int& joint, int& height) {
  double m = std::numeric_limits<double>::infinity();
  joint = -1;
  height = -1;
  for (std::size_t k = 0; k < rq.heights.size(); ++k) {
    const Eigen::Vector3d target(r * std::cos(rq.azimuth_rad), r * std::sin(rq.azimuth_rad), rq.heights[k]);
    if (!solve_basket_pose(model, limits, target, qs[k])) {
      joint = -1;
      height = static_cast<int>(k);
      return -std::numeric_limits<double>::infinity();
    }
    int j = -1;
    const double mk = margin_slack(qs[k], limits, rq.required[k], j);
    if (mk < m) {
      m = mk;
      joint = j;
      height = static_cast<int>(k);
    }
  }
  return m;
}
}  // namespace

void reach_margins(const control::JointLimitsConfig& box, Vec7& at_catch, Vec7& at_rest) {
  at_rest = Vec7::Constant(box.position_margin_rad);
  for (int i = 0; i < 7; ++i) {
    const double v = box.velocity_scale * box.dq_max(i), a = box.acceleration_scale * box.ddq_max(i);
    at_catch(i) = box.position_margin_rad + v * v / (2.0 * a);
  }
}

ReachResult reach_radius(control::RobotModel& model, const CapacityLimits& limits, const Vec7& seed, const ReachQuery& rq) {
  ReachResult res;
  if (rq.required.size() != rq.heights.size() || rq.heights.empty()) return res;
  // The last radius that met the criterion: its poses (every height continued from the one above
  // it at the start radius) and slack.
  std::vector<Vec7> good(rq.heights.size(), seed);
  double m_lo = 0.0;
  int joint = -1, height = -1;
  // Tries radius r continued from the good poses; on success they move to r.
  auto meets = [&](double r) {
    std::vector<Vec7> next = good;
    const double m = slack_at(model, limits, rq, r, next, joint, height);
    if (m < 0.0) return false;
    good = next;
    m_lo = m;
    return true;
  };
  if (!meets(rq.r_start_m)) return res;
  double lo = rq.r_start_m, hi = lo;
  for (;;) {  // step out until the criterion fails
    hi = std::min(lo + rq.step_m, rq.r_end_m);
    if (hi <= lo || !meets(hi)) break;
    lo = hi;
  }
  res.binding_joint = joint;
  res.binding_height = height;
  while (hi - lo > rq.tol_m) {  // bisect [lo, hi]
    const double mid = 0.5 * (lo + hi);
    if (meets(mid)) {
      lo = mid;
    } else {
      hi = mid;
      res.binding_joint = joint;
      res.binding_height = height;
    }
  }
  res.found = true;
  res.radius_m = lo;
  res.q = good;
  res.slack_rad = m_lo;
  return res;
}

}  // namespace imacatch::sim
