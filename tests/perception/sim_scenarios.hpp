#pragma once
// Simulated recordings for the tracker tests: a ball seen by the event-camera model, with the
// ground truth, and the accuracy metrics of a tracker run against it.
#include "imacatch/perception/calibration.hpp"
#include "imacatch/perception/event_camera_model.hpp"
#include "imacatch/perception/puck_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

namespace imacatch::perception::sim {

constexpr double kG = 9.81;

struct Scenario {
  const char* name = "";
  PinholeCamera camera;
  BallScene scene;
  EventCameraSettings events;
  std::function<Eigen::Vector3d(double)> ball;  // world centre at t seconds
  double duration_s = 0.3;
  double motion_start_s = 0.0;
  Eigen::Vector3d plane_normal = Eigen::Vector3d::UnitX();  // the ball's plane (x = 0)
};

// 1-D drop as in the paper: released at rest from z = 0.67 m, seen from 1.5 m (640 x 480).
inline Scenario drop() {
  Scenario s;
  s.name = "drop";
  s.camera = PinholeCamera::looking_at({1.5, 0, 0.5}, {0, 0, 0.5}, {0, 0, 1}, 600.0, 640, 480);
  s.events.noise_rate_hz = 0.1;
  s.events.seed = 3;
  s.motion_start_s = 0.02;
  s.ball = [](double t) {
    const double tt = std::max(0.0, t - 0.02);
    return Eigen::Vector3d(0.0, 0.0, 0.67 - 0.5 * kG * tt * tt);
  };
  s.duration_s = 0.32;
  return s;
}

// Multi-axis throw in the y-z plane, seen from 2 m by a camera normal to the plane.
inline Scenario throw_yz() {
  Scenario s;
  s.name = "throw";
  s.camera = PinholeCamera::looking_at({2.0, 0, 0.5}, {0, 0, 0.5}, {0, 0, 1}, 600.0, 640, 480);
  s.events.noise_rate_hz = 0.1;
  s.events.seed = 5;
  s.ball = [](double t) { return Eigen::Vector3d(0.0, -0.55 + 2.5 * t, 0.3 + 2.6 * t - 0.5 * kG * t * t); };
  s.duration_s = 0.45;
  return s;
}

// Sparse bouncing ball: 304 x 240 (ATIS), ball ~12 px across, a few thousand events per second.
inline Scenario sparse_bounce() {
  Scenario s;
  s.name = "sparse_bounce";
  s.camera = PinholeCamera::looking_at({1.0, 0, 0.3}, {0, 0, 0.3}, {0, 0, 1}, 193.5, 304, 240);
  s.scene.ball_brightness = 0.30;
  s.scene.background_brightness = 0.20;
  s.events.contrast_on = s.events.contrast_off = 0.42;
  s.events.contrast_sigma = 0.05;
  s.events.noise_rate_hz = 0.005;
  s.events.seed = 9;
  s.ball = [](double t) {
    // Ballistic with bounces on z = R (restitution 0.8), starting at z = 0.55, vy = 0.8 m/s.
    const double R = 0.031, e = 0.8;
    double z = 0.55, vz = 0.0, t0 = 0.0;
    for (int k = 0; k < 50; ++k) {
      // time to reach z = R from (z, vz)
      const double disc = vz * vz + 2.0 * kG * (z - R);
      const double tb = (vz + std::sqrt(disc)) / kG;
      if (t0 + tb > t) {
        const double d = t - t0;
        return Eigen::Vector3d(0.0, -0.6 + 0.8 * t, z + vz * d - 0.5 * kG * d * d);
      }
      t0 += tb;
      vz = e * (kG * tb - vz);
      z = R;
    }
    return Eigen::Vector3d(0.0, -0.6 + 0.8 * t, R);
  };
  s.duration_s = 1.4;
  return s;
}

// The same bounce on a dense stream (bright ball, low thresholds), and a faster sparse one.
inline Scenario dense_bounce() {
  Scenario s = sparse_bounce();
  s.name = "dense_bounce";
  s.scene.ball_brightness = 0.9;
  s.events.contrast_on = s.events.contrast_off = 0.2;
  s.events.contrast_sigma = 0.03;
  s.events.noise_rate_hz = 0.5;
  return s;
}

inline Scenario fast_sparse_bounce() {
  Scenario s = sparse_bounce();
  s.name = "fast_sparse_bounce";
  s.ball = [](double t) {
    const double R = 0.031, e = 0.9, vy = 1.4;
    double z = 0.6, vz = 1.5, t0 = 0.0;
    for (int k = 0; k < 50; ++k) {
      const double disc = vz * vz + 2.0 * kG * (z - R);
      const double tb = (vz + std::sqrt(disc)) / kG;
      if (t0 + tb > t) {
        const double d = t - t0;
        return Eigen::Vector3d(0.0, -0.7 + vy * t, z + vz * d - 0.5 * kG * d * d);
      }
      t0 += tb;
      vz = e * (kG * tb - vz);
      z = R;
    }
    return Eigen::Vector3d(0.0, -0.7 + vy * t, R);
  };
  s.duration_s = 0.95;
  return s;
}

struct RunResult {
  std::vector<TrackOutput> outputs;
  std::uint64_t events = 0;
  double events_per_s = 0.0;
  double rms_px = 0.0, within10 = 0.0, rms_m = 0.0, lag_ms = 0.0;
  double median_latency_us = 0.0;
  double first_fix_ms = -1.0;  // after motion start
  double calib_rms_m = 0.0;
};

inline Eigen::Vector2d truth_px(const Scenario& s, double t) { return s.camera.project(s.ball(t)); }

// Runs the camera model at 1 kHz through the pipeline; metrics over ticks from motion start +
// 20 ms to the end.
inline RunResult run(const Scenario& s, PuckSettings puck = {}, bool threaded = false) {
  EventCameraModel cam(s.camera, s.scene, s.events);
  RunResult res;
  PipelineSettings ps;
  ps.threaded = threaded;
  PuckPipeline pipe(s.camera.width, s.camera.height, {}, puck, ps, [&](const TrackOutput& o) { res.outputs.push_back(o); });
  std::vector<Event> ev;
  ev.reserve(1 << 16);
  cam.reset(s.ball(0.0), 0);
  const int steps = static_cast<int>(std::lround(s.duration_s * 1000));
  for (int k = 1; k <= steps; ++k) {
    cam.step(s.ball(k * 1e-3), static_cast<std::int64_t>(k) * 1000, ev);
    res.events += ev.size();
    pipe.push(ev);
  }
  pipe.finish();
  res.events_per_s = static_cast<double>(res.events) / s.duration_s;
  // Accuracy.
  const double t_eval = s.motion_start_s + 0.02;
  double ss = 0.0;
  std::size_t n = 0, valid = 0, within = 0;
  std::vector<double> lat;
  for (const auto& o : res.outputs) {
    const double t = o.estimate.t_us * 1e-6;
    if (o.estimate.valid() && res.first_fix_ms < 0 && t >= s.motion_start_s) res.first_fix_ms = (t - s.motion_start_s) * 1e3;
    if (t < t_eval) continue;
    ++n;
    lat.push_back(o.latency_ns * 1e-3);
    if (!o.estimate.valid()) continue;
    const double e = (Eigen::Vector2d(o.estimate.u, o.estimate.v) - truth_px(s, t)).norm();
    ss += e * e;
    ++valid;
    within += e < 10.0;
  }
  res.rms_px = valid ? std::sqrt(ss / static_cast<double>(valid)) : 1e9;
  res.within10 = n ? static_cast<double>(within) / static_cast<double>(n) : 0.0;
  if (!lat.empty()) {
    std::nth_element(lat.begin(), lat.begin() + static_cast<std::ptrdiff_t>(lat.size() / 2), lat.end());
    res.median_latency_us = lat[lat.size() / 2];
  }
  // Effective lag: the delay that best aligns the track with the truth.
  double best = 1e18;
  for (double d = 0.0; d <= 0.02; d += 0.0002) {
    double q = 0.0;
    std::size_t m = 0;
    for (const auto& o : res.outputs) {
      const double t = o.estimate.t_us * 1e-6;
      if (t < t_eval + 0.02 || !o.estimate.valid()) continue;
      q += (Eigen::Vector2d(o.estimate.u, o.estimate.v) - truth_px(s, t - d)).squaredNorm();
      ++m;
    }
    if (m && q / static_cast<double>(m) < best) best = q / static_cast<double>(m), res.lag_ms = d * 1e3;
  }
  // Metres after a plane calibration from 30 noisy (pixel, robot position) pairs in the ball plane.
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> uy(-0.5, 0.5), uz(0.05, 0.6);
  std::normal_distribution<double> npx(0.0, 0.3), nm(0.0, 0.0005);
  std::vector<Eigen::Vector2d> px;
  std::vector<Eigen::Vector3d> w;
  const Eigen::Vector3d c0 = s.ball(0.0);
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector3d p(0.0, c0.y() + uy(rng), uz(rng));
    const Eigen::Vector2d q = s.camera.project(p);
    px.emplace_back(q.x() + npx(rng), q.y() + npx(rng));
    w.emplace_back(p + Eigen::Vector3d(nm(rng), nm(rng), nm(rng)));
  }
  const auto cal = PlaneCalibration::fit(px, w);
  res.calib_rms_m = cal.report().rms;
  ss = 0.0;
  valid = 0;
  for (const auto& o : res.outputs) {
    const double t = o.estimate.t_us * 1e-6;
    if (t < t_eval || !o.estimate.valid()) continue;
    ss += (cal.to_world(o.estimate.u, o.estimate.v) - s.ball(t)).squaredNorm();
    ++valid;
  }
  res.rms_m = valid ? std::sqrt(ss / static_cast<double>(valid)) : 1e9;
  return res;
}

}  // namespace imacatch::perception::sim
