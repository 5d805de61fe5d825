#include "imacatch/error.hpp"
#include "imacatch/experiment/object_sensor.hpp"

#include "imacatch/perception/puck_pipeline.hpp"
#include "imacatch/sim/testbed.hpp"

#include <mujoco/mujoco.h>

#include <cmath>
#include <stdexcept>

namespace imacatch::experiment {

using namespace imacatch::catcher;  // the real-time pipeline this harness drives

DirectObjectSensor::DirectObjectSensor(const DirectSensorConfig& c) : c_(c), next_t_(c.start_s), rng_(c.seed) {
  if (!(c.rate_hz > 0.0)) throw ConfigError("DirectSensorConfig.rate_hz", "must be > 0");
}

bool DirectObjectSensor::step(double t, const Eigen::Vector3d& ball_true, ObjectMeasurement& out) noexcept {
  if (t + 1e-9 < next_t_) return false;
  next_t_ += 1.0 / c_.rate_hz;
  if (next_t_ < t) next_t_ = t + 1.0 / c_.rate_hz;
  out.t_s = t;
  out.p_m = ball_true + c_.calibration_offset_m;
  for (int i = 0; i < 3; ++i) out.p_m(i) += c_.noise_m * n_(rng_);
  return true;
}

namespace {

// N (pixel, world) pairs on a grid in the ball's plane around `centre`, pixels with noise: the
// paper's least-squares calibration of the pixel-to-world map.
perception::PlaneCalibration fit_calibration(const EventSensorConfig& c, const perception::PinholeCamera& cam) {
  const Eigen::Vector3d n = c.plane_normal.normalized();
  Eigen::Vector3d e1 = n.cross(Eigen::Vector3d::UnitZ());
  if (e1.norm() < 1e-6) e1 = n.cross(Eigen::Vector3d::UnitX());
  e1.normalize();
  const Eigen::Vector3d e2 = n.cross(e1).normalized();
  const Eigen::Vector3d centre = c.calibration_centre - n * n.dot(c.calibration_centre - c.plane_point);
  std::mt19937_64 rng(c.seed ^ 0x9e3779b97f4a7c15ull);
  std::uniform_real_distribution<double> u(-c.calibration_half_extent_m, c.calibration_half_extent_m);
  std::normal_distribution<double> px(0.0, c.calibration_noise_px);
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> world;
  for (int i = 0; i < c.calibration_pairs; ++i) {
    const Eigen::Vector3d w = centre + u(rng) * e1 + u(rng) * e2;
    const Eigen::Vector2d p = cam.project(w);
    if (!p.allFinite()) continue;
    pixels.emplace_back(p.x() + px(rng), p.y() + px(rng));
    world.push_back(w + c.calibration_offset_m);  // a biased reference (e.g. a wrong TCP offset)
  }
  return perception::PlaneCalibration::fit(pixels, world);
}

Eigen::Isometry3d geom_pose(const mjData* d, int g) noexcept {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    T.translation()(r) = d->geom_xpos[3 * g + r];
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = d->geom_xmat[9 * g + 3 * r + c];
  }
  return T;
}

// The geom's colour (its material's if it has one) as seen by MuJoCo's renderer.
const float* geom_rgba(const mjModel* m, int g) noexcept {
  const int mat = m->geom_matid[g];
  return mat >= 0 ? m->mat_rgba + 4 * mat : m->geom_rgba + 4 * g;
}

}  // namespace

// The geoms MuJoCo's renderer shows by default (groups 0-2, not transparent): spheres, capsules,
// cylinders and boxes become image shapes, planes the background image; other types (meshes,
// ellipsoids, height fields: none in the testbed's model) are not drawn.
void EventObjectSensor::collect_geoms() {
  const mjModel* m = c_.testbed->model();
  const mjData* d = c_.testbed->data();
  const int ball = mj_name2id(m, mjOBJ_GEOM, "ball");
  std::vector<perception::SceneGeom> planes;
  SceneGeomRef ball_ref;
  for (int g = 0; g < m->ngeom; ++g) {
    const float* rgba = geom_rgba(m, g);
    if (m->geom_group[g] > 2 || !(rgba[3] > 0.0f)) continue;
    SceneGeomRef r;
    r.id = g;
    r.geom.pose = geom_pose(d, g);
    r.geom.size = Eigen::Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
    r.geom.brightness = std::max(0.01, perception::luminance(rgba[0], rgba[1], rgba[2]));
    using T = perception::SceneGeom::Type;
    switch (m->geom_type[g]) {
      case mjGEOM_PLANE: r.geom.type = T::plane; planes.push_back(r.geom); continue;
      case mjGEOM_SPHERE: r.geom.type = T::sphere; break;
      case mjGEOM_CAPSULE: r.geom.type = T::capsule; break;
      case mjGEOM_CYLINDER: r.geom.type = T::cylinder; break;
      case mjGEOM_BOX: r.geom.type = T::box; break;
      default: continue;
    }
    if (g == ball) ball_ref = r;
    else geoms_.push_back(r);
  }
  ball_last_ = ball_ref.id >= 0;
  if (ball_last_) geoms_.push_back(ball_ref);  // last: in front of a geom at the same depth
  shapes_.resize(geoms_.size());
  cam_.set_background(perception::background_image(c_.camera, planes, c_.scene.background_brightness));
}

// The scene's image shapes now: each geom at its current pose, the ball at its true centre.
const std::vector<perception::ImageShape>& EventObjectSensor::scene_shapes(const Eigen::Vector3d& ball_true) noexcept {
  const mjData* d = c_.testbed->data();
  for (std::size_t k = 0; k < geoms_.size(); ++k) {
    SceneGeomRef& r = geoms_[k];
    r.geom.pose = geom_pose(d, r.id);
    if (ball_last_ && k + 1 == geoms_.size()) r.geom.pose.translation() = ball_true;
    shapes_[k] = perception::project_geom(c_.camera, r.geom);
  }
  return shapes_;
}

EventObjectSensor::EventObjectSensor(const EventSensorConfig& c)
    : c_(c), cam_(c.camera, c.scene, c.events) {
  if (!c.pixel_output) calib_ = fit_calibration(c, c.camera);
  perception::PipelineSettings ps;
  ps.threaded = false;  // deterministic: the tracker runs inline at each 250 us event-time tick
  // The paper's PUCK: the ball's known radius (its image radius in its plane), not the detection
  // bank, so that the arcs of the robot's links (capsule ends of 3.5-7 cm radius) are no ball.
  perception::PuckSettings puck;
  puck.radius_px = cam_.ball_image(c.plane_point).z();
  puck_ = std::make_unique<perception::PuckPipeline>(
      c.camera.width, c.camera.height, perception::ErosSettings{}, puck, ps,
      [this](const perception::TrackOutput& o) {
        if (!o.estimate.valid()) return;
        if (pixel_sink_ != nullptr) {
          ++tracks_;
          pixel_sink_->push_back({o.estimate.t_us, o.estimate.u, o.estimate.v});
          return;
        }
        if (sink_ == nullptr) return;
        ObjectMeasurement m;
        m.t_s = 1e-6 * static_cast<double>(o.estimate.t_us);
        m.p_m = calib_.to_world(o.estimate.u, o.estimate.v);
        if (!m.p_m.allFinite()) return;
        ++tracks_;
        sink_->push_back(m);
      });
  buf_.reserve(1 << 16);
  if (c.full_scene) {
    if (c.testbed == nullptr) throw ConfigError("EventSensorConfig.testbed", "is needed for the full scene");
    collect_geoms();
  }
}

EventObjectSensor::~EventObjectSensor() = default;

bool EventObjectSensor::simulate(double t, const Eigen::Vector3d& ball_true) noexcept {
  const auto t_us = static_cast<std::int64_t>(std::llround(t * 1e6));
  if (!started_) {
    if (c_.full_scene) cam_.reset_shapes(scene_shapes(ball_true), t_us);
    else cam_.reset(ball_true, t_us);
    started_ = true;
    return false;
  }
  if (c_.full_scene) cam_.step_shapes(scene_shapes(ball_true), t_us, buf_);
  else cam_.step(ball_true, t_us, buf_);
  events_ += buf_.size();
  return t + 1e-9 >= c_.start_s;  // the tracker starts at the release
}

void EventObjectSensor::step(double t, const Eigen::Vector3d& ball_true, std::vector<ObjectMeasurement>& out) noexcept {
  if (!simulate(t, ball_true)) return;
  sink_ = &out;
  puck_->push(buf_);
  sink_ = nullptr;
}

void EventObjectSensor::step_pixels(double t, const Eigen::Vector3d& ball_true,
                                    std::vector<perception::PixelSample>& out) noexcept {
  if (!simulate(t, ball_true)) return;
  pixel_sink_ = &out;
  puck_->push(buf_);
  pixel_sink_ = nullptr;
}

MeasurementChannel::MeasurementChannel(double latency_s, double dropout, std::uint64_t seed, int capacity)
    : latency_(latency_s), dropout_(dropout), rng_(seed ^ 0x51ed2701ull), ring_(static_cast<std::size_t>(capacity)) {
  if (!(latency_s >= 0.0) || !(dropout >= 0.0 && dropout <= 1.0) || capacity < 1) {
    throw ConfigError("MeasurementChannel", "latency_s >= 0, dropout in [0, 1], capacity >= 1");
  }
}

void MeasurementChannel::push(const ObjectMeasurement& m) noexcept {
  if (dropout_ > 0.0 && u_(rng_) < dropout_) {
    ++lost_;
    return;
  }
  if (size_ == ring_.size()) {  // full: the oldest is lost
    head_ = (head_ + 1) % ring_.size();
    --size_;
    ++lost_;
  }
  ring_[(head_ + size_) % ring_.size()] = m;
  ++size_;
}

void MeasurementChannel::deliver(double t, CatchingPipeline& p) noexcept {
  while (size_ > 0 && ring_[head_].t_s + latency_ <= t + 1e-12) {
    p.add_measurement(ring_[head_]);
    head_ = (head_ + 1) % ring_.size();
    --size_;
  }
}

}  // namespace imacatch::experiment
