#pragma once
// A thrower aiming at the catching point (issue 18, configs/throw-3d.yaml): the release state of
// a ballistic throw drawn per seed from the scenario's `ball.throw` ranges.
//
// Geometry (world frame, z up). The thrower stands on the line through the aim point along the
// bearing (the direction aim -> thrower, degrees from +x), `distance` (horizontal) from the aim
// point (distance_from = aim) or from the robot's base, the world's z axis (distance_from = base:
// "a thrower 1.5-2.5 m away" from the robot, with the catching point in between), releases the ball at
// `release_height`, and the ball rises `apex` above the release. It aims at the aim point
// shifted by `lateral` across the throw (perpendicular, horizontal) and by `along` along it; the
// ball's centre crosses the catching plane z = aim.z + ball radius, descending, exactly there:
//   vz0 = sqrt(2 g apex),  tau = (vz0 + sqrt(vz0^2 + 2 g (z_r - z_p))) / g,
//   v_xy = (target_xy - release_xy) / tau.
// The release may be below the catching plane (the ball rises through it first); every apex is
// above it (scenario validation). Every seed draws distance, release height and apex uniformly
// in their ranges and lateral,
// along uniformly in [-max, +max]; the arrival speed follows from them.
#include <cstdint>

#include <Eigen/Core>

namespace imacatch::experiment {

struct ThrowerScenario {
  bool enabled = false;                      // the `ball.throw` section is present
  bool draw = true;                          // false: the nominal throw (mid-ranges, no offsets)
  Eigen::Vector3d aim_m{0.5, -0.3, 0.35};    // nominal catching point (basket surface at the catch)
  double bearing_deg = -31.0;                // aim -> thrower, from +x
  Eigen::Vector2d distance_m{1.5, 2.5};      // horizontal, to the release point from distance_from
  enum class From { aim, base };
  From distance_from = From::aim;            // ball.throw.distance_from: aim | base
  // The paper's throws (sec:exp3D; throw-2d.yaml): released near z = 0.3 m (its Kalman guess),
  // apex 0.84-0.98 m; here 0.27-0.33 m and 0.55-0.65 m above it (apex 0.82-0.98 m).
  Eigen::Vector2d release_height_m{0.27, 0.33};
  Eigen::Vector2d apex_above_release_m{0.55, 0.65};
  double lateral_m = 0.3;                    // aim offset across the throw, uniform +-
  double along_m = 0.05;                     // aim offset along the throw, uniform +-
};

// One throw's drawn parameters.
struct ThrowDraw {
  double distance_m = 0.0, release_height_m = 0.0, apex_m = 0.0, lateral_m = 0.0, along_m = 0.0;
};

struct ThrowRelease {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero(), velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_m = Eigen::Vector3d::Zero();  // where the centre crosses the catching plane
  double flight_time_s = 0.0;                          // release to that crossing
};

// The draw of a seed (the same seed, the same throw), or the nominal one when !t.draw.
ThrowDraw draw_throw(const ThrowerScenario& t, std::uint64_t seed);

// How far along the bearing from the aim point the thrower stands for a drawn distance: the
// distance itself (From::aim), or s >= 0 with |aim_xy + s out| = distance (From::base); NaN if no
// such point exists (the distance is shorter than the base's distance to the bearing line's
// nearest forward point).
double offset_along_bearing(const ThrowerScenario& t, double distance_m);

// The release state that puts the ball's centre on the catching plane at the drawn target.
ThrowRelease aimed_throw(const ThrowerScenario& t, const ThrowDraw& d, double ball_radius_m, double g_mps2);

}  // namespace imacatch::experiment
