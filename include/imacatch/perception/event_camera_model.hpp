#pragma once
// Event-camera model for the testbed (independent of MuJoCo): a pinhole camera looking at a
// uniformly bright sphere (the ball) in front of a uniform background. Per pixel, the log
// intensity L = ln(I + eps) is compared with a reference; each crossing of the pixel's contrast
// threshold (C_on / C_off, drawn per pixel from N(C, sigma): threshold mismatch) emits an event
// and moves the reference by one threshold. Crossing times are interpolated linearly in L
// between sub-steps (the ball moves at most max_subpixel_motion px per sub-step), so events
// carry µs timestamps finer than the 1 ms physics step. Refractory period: a crossing within
// refractory_us of the pixel's previous event is dropped (the reference still moves, as a reset
// pixel would). Background activity: Poisson noise events at noise_rate_hz per pixel, random
// polarity, drawn sparsely (a count per step, then random pixels and times). Only pixels near
// the ball's projection (the union of its discs at the start and end of the step) are evaluated.
// The sphere's image is approximated by a disc of radius f R / Z around the projected centre
// (exact on the optical axis; the ellipse's eccentricity is ignored), anti-aliased over 1 px.
// Randomness only through the seed. step() allocates nothing once `out` has capacity.
//
// Image-space scenes (step_shapes): any number of discs and axis-aligned rectangles painted in
// order over the background (later shapes in front), each moving linearly over the step; the
// ball-only step() is the one-disc case. Pixels are evaluated in each shape's swept box once.
// Hot pixels: hot_pixels pixels (drawn from the seed) fire Poisson events at hot_pixel_rate_hz.
// Default background activity 0.1 Hz per pixel: the leak-event rate of a DVS pixel at room
// temperature used by v2e (Hu, Liu, Delbruck, "v2e: From Video Frames to Realistic DVS Events",
// CVPR Workshops 2021), inside the 0.01-1 Hz range of current sensors' datasheets.
#include "imacatch/perception/event.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <random>
#include <span>
#include <vector>

namespace imacatch::perception {

struct PinholeCamera {
  double fx = 600.0, fy = 600.0, cx = 320.0, cy = 240.0;
  int width = 640, height = 480;
  Eigen::Isometry3d world_to_camera = Eigen::Isometry3d::Identity();  // camera z forward, x right, y down
  // Pixel of a world point (u right, v down); z <= 0 in the camera frame gives NaN.
  Eigen::Vector2d project(const Eigen::Vector3d& p_world) const noexcept;
  // A camera at `position` looking at `target`, image "up" along world `up`.
  static PinholeCamera looking_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                                  const Eigen::Vector3d& up, double f_px, int width, int height);
};

struct BallScene {
  double radius_m = 0.031;           // the paper's ball: 62 mm diameter
  double ball_brightness = 0.9;      // linear intensity, background and ball
  double background_brightness = 0.2;
};

// A uniformly bright shape of the image (pixel units): a disc of radius half_w, or a rectangle
// of half sizes half_w x half_h, centred on (u, v); anti-aliased over 1 px. Hidden shapes
// (visible = false) are not painted (an occluded ball).
struct ImageShape {
  enum class Kind : std::uint8_t { disc, rect };
  Kind kind = Kind::disc;
  double u = 0.0, v = 0.0, half_w = 0.0, half_h = 0.0;
  double brightness = 0.9;  // linear intensity
  bool visible = true;
};

struct EventCameraSettings {
  double contrast_on = 0.25, contrast_off = 0.25;  // ESIM / v2e range 0.2-0.5
  double contrast_sigma = 0.03;                    // per-pixel mismatch, 0.02-0.05
  double refractory_us = 500.0;
  double noise_rate_hz = 0.1;                      // per pixel, 0.001-5
  double log_eps = 1e-3;
  double max_subpixel_motion = 0.5;
  int hot_pixels = 0;                              // pixels that fire regardless of the scene
  double hot_pixel_rate_hz = 50.0;                 // their Poisson rate each
  std::uint64_t seed = 1;
};

class EventCameraModel {
public:
  EventCameraModel(const PinholeCamera& camera, const BallScene& scene, const EventCameraSettings& settings);

  // Sets the ball and the time without emitting events (references = current image).
  void reset(const Eigen::Vector3d& ball_centre_world, std::int64_t t_us);
  // Moves the ball linearly from its last centre to `ball_centre_world` over (t_last, t_us] and
  // writes the events of that interval to `out` (cleared first), sorted by time.
  void step(const Eigen::Vector3d& ball_centre_world, std::int64_t t_us, std::vector<Event>& out);

  // Image-space scene: resets to / steps to `shapes` (the same number of shapes at every call;
  // the ball-only calls above use one disc). Throws std::invalid_argument on a count change.
  void reset_shapes(std::span<const ImageShape> shapes, std::int64_t t_us);
  void step_shapes(std::span<const ImageShape> shapes, std::int64_t t_us, std::vector<Event>& out);
  double background_brightness() const noexcept { return scene_.background_brightness; }

  // Ball's image disc (u, v, radius px) for a world centre: the ground truth of the tracker.
  Eigen::Vector3d ball_image(const Eigen::Vector3d& ball_centre_world) const noexcept;
  const PinholeCamera& camera() const noexcept { return cam_; }

private:
  ImageShape ball_shape(const Eigen::Vector3d& ball_centre_world) const noexcept;
  double log_intensity(double x, double y, std::span<const ImageShape> shapes) const noexcept;
  void emit(int x, int y, double t, std::uint8_t p, std::vector<Event>& out) noexcept;
  void render_pixel(int x, int y, double ta, double tb, std::span<const ImageShape> shapes, std::vector<Event>& out) noexcept;
  void add_noise(double t0, double t1, std::vector<Event>& out);

  PinholeCamera cam_;
  BallScene scene_;
  EventCameraSettings s_;
  std::mt19937_64 rng_;
  std::vector<float> c_on_, c_off_, ref_, last_l_;
  std::vector<double> last_event_;
  std::vector<ImageShape> shapes_, lerp_;  // the scene at t_, and one sub-step's
  std::vector<std::uint32_t> hot_;          // pixel indices
  double log_bg_ = 0.0;
  std::int64_t t_ = 0;
};

}  // namespace imacatch::perception
