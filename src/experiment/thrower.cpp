// The aimed throw of thrower.hpp.
#include "imacatch/experiment/thrower.hpp"

#include <cmath>
#include <random>

namespace imacatch::experiment {

ThrowDraw draw_throw(const ThrowerScenario& t, std::uint64_t seed) {
  auto mid = [](const Eigen::Vector2d& r) { return 0.5 * (r(0) + r(1)); };
  ThrowDraw d{mid(t.distance_m), mid(t.release_height_m), mid(t.apex_above_release_m), 0.0, 0.0};
  if (!t.draw) return d;
  std::mt19937_64 rng(seed * 0x9e3779b97f4a7c15ull + 29);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto in = [&](const Eigen::Vector2d& r) { return r(0) + (r(1) - r(0)) * u(rng); };
  d.distance_m = in(t.distance_m);
  d.release_height_m = in(t.release_height_m);
  d.apex_m = in(t.apex_above_release_m);
  d.lateral_m = t.lateral_m * (2.0 * u(rng) - 1.0);
  d.along_m = t.along_m * (2.0 * u(rng) - 1.0);
  return d;
}

namespace {
Eigen::Vector2d bearing_direction(const ThrowerScenario& t) {
  const double b = t.bearing_deg * M_PI / 180.0;
  return {std::cos(b), std::sin(b)};
}
}  // namespace

double offset_along_bearing(const ThrowerScenario& t, double distance_m) {
  if (t.distance_from == ThrowerScenario::From::aim) return distance_m;
  // |a + s o|^2 = D^2  ->  s^2 + 2 (a.o) s + |a|^2 - D^2 = 0, the larger root.
  const Eigen::Vector2d a = t.aim_m.head<2>(), o = bearing_direction(t);
  const double p = a.dot(o), disc = p * p - a.squaredNorm() + distance_m * distance_m;
  if (disc < 0.0) return std::nan("");
  const double s = -p + std::sqrt(disc);
  return s >= 0.0 ? s : std::nan("");
}

ThrowRelease aimed_throw(const ThrowerScenario& t, const ThrowDraw& d, double ball_radius_m, double g_mps2) {
  const Eigen::Vector2d out = bearing_direction(t), across(-out.y(), out.x());
  ThrowRelease r;
  r.target_m.head<2>() = t.aim_m.head<2>() + d.lateral_m * across - d.along_m * out;
  r.target_m.z() = t.aim_m.z() + ball_radius_m;
  r.position_m.head<2>() = t.aim_m.head<2>() + offset_along_bearing(t, d.distance_m) * out;
  r.position_m.z() = d.release_height_m;
  const double vz0 = std::sqrt(2.0 * g_mps2 * d.apex_m);
  const double drop = r.position_m.z() - r.target_m.z();
  r.flight_time_s = (vz0 + std::sqrt(vz0 * vz0 + 2.0 * g_mps2 * drop)) / g_mps2;
  r.velocity_mps.head<2>() = (r.target_m.head<2>() - r.position_m.head<2>()) / r.flight_time_s;
  r.velocity_mps.z() = vz0;
  return r;
}

}  // namespace imacatch::experiment
