#pragma once
// Where the pipeline's object measurements come from in simulation (on hardware: the event
// camera's tracker output through the same calibration). Both sensors see the testbed's true
// ball and produce ObjectMeasurement values; a MeasurementChannel then adds transport latency
// and dropout (fault options).
//
//   DirectObjectSensor  noisy ball-centre positions at a set rate from the release on (a
//                       motion-capture-like sensor; fast, for sweeps)
//   EventObjectSensor   the full perception chain of the paper: the event-camera model renders
//                       the scene (perception/event_camera_model.hpp), EROS + PUCK track the
//                       ball (puck_pipeline.hpp, deterministic single-thread mode; the template
//                       of the ball's known image radius, as in the paper, and events from the
//                       release on) and a plane
//                       calibration fitted on N noisy (pixel, world) pairs in the ball's plane
//                       (calibration.hpp, paper: N = 30 least squares) maps pixels to the world.
//                       Scene (EventSensorConfig::full_scene): the whole MuJoCo scene the camera
//                       sees, every geom of visible groups 0-2 projected analytically
//                       (perception/scene_projection.hpp: robot links, F/T sensor, basket, ball)
//                       in its colour's luminance, the floor as a still background image; or the
//                       ball alone on a uniform background (cheaper). Link poses are MuJoCo's
//                       geom frames after the last step (one 0.25 ms physics substep old); the
//                       ball is drawn at its true centre.
// step() allocates nothing after construction (the event buffers have their capacity).
#include "imacatch/catcher/pipeline.hpp"
#include "imacatch/perception/calibration.hpp"
#include "imacatch/perception/event.hpp"
#include "imacatch/perception/event_camera_model.hpp"
#include "imacatch/perception/scene_projection.hpp"
#include "imacatch/perception/stereo_fusion.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

namespace imacatch::perception {
class PuckPipeline;
}
namespace imacatch::sim {
class Testbed;
}

namespace imacatch::experiment {

using catcher::ObjectMeasurement;
using catcher::CatchingPipeline;

struct DirectSensorConfig {
  double rate_hz = 500.0;
  double noise_m = 0.002;
  Eigen::Vector3d calibration_offset_m = Eigen::Vector3d::Zero();
  double start_s = 0.0;  // first measurement (the release: a still ball is not detected)
  std::uint64_t seed = 1;
};

class DirectObjectSensor {
public:
  explicit DirectObjectSensor(const DirectSensorConfig& c);
  // At 1 kHz: true when a measurement was taken at t.
  bool step(double t, const Eigen::Vector3d& ball_true, ObjectMeasurement& out) noexcept;

private:
  DirectSensorConfig c_;
  double next_t_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_{0.0, 1.0};
};

struct EventSensorConfig {
  perception::PinholeCamera camera;
  perception::BallScene scene;
  perception::EventCameraSettings events;
  Eigen::Vector3d plane_point{0.45, 0.0, 0.0};   // the ball's plane (throws: x = const)
  Eigen::Vector3d plane_normal = Eigen::Vector3d::UnitX();
  Eigen::Vector3d calibration_centre{0.45, 0.0, 0.6};  // calibration pairs spread around it
  double calibration_half_extent_m = 0.4;
  int calibration_pairs = 30;
  double calibration_noise_px = 0.5;
  Eigen::Vector3d calibration_offset_m = Eigen::Vector3d::Zero();
  std::uint64_t seed = 1;
  bool full_scene = true;                  // the whole scene; false: the ball only
  // The tracker gets events from this time on (the release: before it the arm settling under
  // its controller is all that moves, and PUCK would lock onto a link's outline).
  double start_s = 0.0;
  const sim::Testbed* testbed = nullptr;   // the scene's source (full_scene; outlives the sensor)
  // Stereo (StereoEventObjectSensor): the tracker's detections in pixels (step_pixels), no plane
  // calibration; PUCK's ball radius is its image at plane_point (the stereo target).
  bool pixel_output = false;
};

class EventObjectSensor {
public:
  explicit EventObjectSensor(const EventSensorConfig& c);  // throws on a degenerate calibration
  ~EventObjectSensor();
  // Simulates the camera over (t_prev, t], tracks, and appends the tracker's positions (world) to
  // `out` (not cleared). The first call sets the scene (no events).
  void step(double t, const Eigen::Vector3d& ball_true, std::vector<ObjectMeasurement>& out) noexcept;
  // pixel_output: the same, appending the tracker's detections in pixels.
  void step_pixels(double t, const Eigen::Vector3d& ball_true, std::vector<perception::PixelSample>& out) noexcept;

  std::uint64_t events() const noexcept { return events_; }
  std::uint64_t tracks() const noexcept { return tracks_; }
  const perception::FitReport& calibration_report() const noexcept { return calib_.report(); }
  const perception::PinholeCamera& camera() const noexcept { return cam_.camera(); }

private:
  EventSensorConfig c_;
  perception::EventCameraModel cam_;
  perception::PlaneCalibration calib_;
  std::unique_ptr<perception::PuckPipeline> puck_;
  // Full scene: the rendered geoms (MuJoCo ids) and their image shapes, the ball's last.
  struct SceneGeomRef {
    int id = -1;
    perception::SceneGeom geom;
  };
  void collect_geoms();
  const std::vector<perception::ImageShape>& scene_shapes(const Eigen::Vector3d& ball_true) noexcept;
  std::vector<SceneGeomRef> geoms_;
  std::vector<perception::ImageShape> shapes_;
  bool ball_last_ = false;  // geoms_.back() is the ball
  std::vector<perception::Event> buf_;
  // The camera model over (t_prev, t] into buf_; true when the tracker is to get them.
  bool simulate(double t, const Eigen::Vector3d& ball_true) noexcept;
  std::vector<ObjectMeasurement>* sink_ = nullptr;
  std::vector<perception::PixelSample>* pixel_sink_ = nullptr;
  bool started_ = false;
  std::uint64_t events_ = 0, tracks_ = 0;
};

// Transport latency and dropout: measurements become visible latency_s after capture, a
// fraction `dropout` never arrives. Fixed capacity ring; real-time safe.
class MeasurementChannel {
public:
  MeasurementChannel(double latency_s, double dropout, std::uint64_t seed, int capacity = 4096);
  void push(const ObjectMeasurement& m) noexcept;
  // Hands every measurement with t_s + latency <= t to the pipeline.
  void deliver(double t, CatchingPipeline& p) noexcept;
  int lost() const noexcept { return lost_; }

private:
  double latency_, dropout_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
  std::vector<ObjectMeasurement> ring_;
  std::size_t head_ = 0, size_ = 0;
  int lost_ = 0;
};

}  // namespace imacatch::experiment
