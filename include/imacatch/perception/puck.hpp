#pragma once
// PUCK ball tracker (paper section "Event-based perception"): the likelihood L(u, v) is the
// dot product of the EROS region centred on (u, v) with a ring template of the ball's projected
// radius, evaluated only in a region of interest around the last position, Gaussian-weighted
// around it; the estimate is argmax L (sub-pixel by a parabola through the neighbours).
//
// Fix of the known failure (EROS keeps a bright trail of old positions, which a small window
// sticks to on sparse streams and bounces):
//  1. Recency weighting: the surface is multiplied by max(0, 1 - age / (span * tau)), age = time
//     since the pixel's last event, tau = age of the n-th most recent pixel in the ROI with n =
//     the ring's perimeter (2 pi r). tau adapts to the event rate: 0.1 ms on dense streams,
//     tens of ms on a sparse one, so the trail fades while a ball at rest keeps its ring.
//  2. Motion prediction: an alpha-beta filter on (u, v) centres the ROI on the predicted
//     position; it is updated only on ticks when new events arrived in the ROI (position gain
//     alpha, velocity += residual / velocity_tau, so the velocity averages over velocity_tau
//     whatever the tick rate). The recency-weighted ring shows the ball as it was on average `a`
//     ago (a = weighted mean age of the ROI's pixels), so the output (not the filter's state:
//     that feedback is unstable) is advanced by velocity x a, a <= lag_compensation_max_us.
//     While coasting (low confidence) the velocity decays by coast_velocity_decay per tick.
//  3. Confidence = the unweighted template score at the argmax (1 = fully lit ring, empty
//     surround); significance = confidence / (std of the score if the window's pixels were iid
//     clutter: sqrt(var(pixels) * sum w^2)). Below lost_confidence or lost_sigma the tracker
//     coasts; after lost_after_us it is lost and detects again. So background noise, however
//     dense, cannot hold the track.
//  4. Detection (at start, and after a loss) over the whole view: template correlation on 2x / 4x /
//     8x mean-pooled recency-weighted surfaces (f = 2 for r < 6, 4 for r < 16, else 8) for a bank
//     of radii (radius_min..radius_max, x1.25), skipping candidates whose neighbourhood is empty
//     (integral image); candidates are compared by score / sqrt(sum w^2) (so small templates do
//     not win on noise), the best of each pooling level is refined at full resolution, and the
//     most significant refined one wins if it passes detect_confidence and detect_sigma and has an
//     event on its ring within detect_fresh_us. This also picks the template size, so an unknown
//     ball needs no parameter (PuckSettings::radius_px overrides it). Recency window: on sparse
//     streams the age of the detect_events-th most recent event (>= detect_tau_min_us, so that
//     background activity cannot shorten it); on dense streams (that many events within
//     detect_tau_min_us) detect_fast_tau_us, because a fast ball's ring smears over speed x tau.
//  5. Contrast adaptation: on a dense, fast edge every event decays its k x k EROS patch, so all
//     but the newest ring pixels are near 0 and the scores fall under the thresholds; the EROS
//     values are raised to gamma = 0 (binary) for recency windows <= contrast_tau_binary_us, 1
//     (EROS as is, which erases the old trail of sparse streams) from contrast_tau_eros_us.
//  6. Loss at occlusion: a tick is a fresh measurement only with new events on the ring at the
//     estimate, and the loss timer restarts only while the ring out-fires its surround (3x the
//     density over the last lost_after_us / 2): background activity on the footprint of a
//     vanished (occluded, caught) ball or on a distractor's edge cannot hold the track.
// While tracking, every radius_update_us the radius is re-chosen among r / 1.2, r and r * 1.2^k
// (k <= 4 on dense windows, 1 on sparse ones) by score / sqrt(sum w^2) at each candidate's best
// position in the search window (unless radius_px fixes it; radius_update_us = 0 keeps it);
// shrinking needs 30 % more, growing 10 % (partial arcs favour small templates).
// Candidates are scored on a stride-2 grid, then at stride 1 around the best; large templates
// are summed over row runs of a prefix-sum image (RingTemplate::score_runs).
// Setting recency = false, motion_prediction = false, lost_confidence = 0 gives the original PUCK.
// step() and detection allocate nothing, throw nothing and log nothing (buffers are sized at
// construction for the sensor and radius_max).
#include "imacatch/perception/ring_template.hpp"
#include "imacatch/perception/surface_view.hpp"

#include <cstdint>
#include <vector>

namespace imacatch::perception {

struct PuckSettings {
  double radius_px = 0.0;        // ball's projected radius; 0 = choose at detection from the bank
  double radius_min_px = 3.0;    // detection bank
  double radius_max_px = 50.0;
  double ring_width_px = 0.0;    // 0 = max(2, r / 4)
  int roi_px = 10;               // search half-width around the prediction (paper: ~10 px)
  double sigma_px = 10.0;        // Gaussian weighting of the likelihood around the prediction
  bool recency = true;           // fix 1 (false = the original PUCK on raw EROS)
  bool contrast_adaptation = true;  // fix 5: EROS^gamma, gamma 0 (binary) on dense windows .. 1 on sparse
  std::int64_t contrast_tau_binary_us = 1000;
  std::int64_t contrast_tau_eros_us = 5000;
  double recency_span = 2.0;     // weight reaches 0 at span * tau
  double recency_events = 0.0;   // n for tau; 0 = 2 pi r
  std::int64_t tau_min_us = 100;
  std::int64_t tau_max_us = 200000;
  bool motion_prediction = true; // fix 2
  double alpha = 0.8;                    // position gain per fresh measurement
  std::int64_t velocity_tau_us = 20000;  // velocity gain: vel += residual / velocity_tau
  double max_speed_px_s = 5000.0;
  bool lag_compensation = true;  // output += velocity x mean age of the weighted ROI
  std::int64_t lag_compensation_max_us = 10000;
  double coast_velocity_decay = 0.7;  // per coasting tick
  std::int64_t radius_update_us = 10000;  // period of the radius re-choice (0 = off)
  double radius_step = 1.2;               // candidates r / step, r * step
  double lost_confidence = 0.06;   // fix 3
  double lost_sigma = 4.0;         // and significance: score / its std on the ROI's clutter
  std::int64_t lost_after_us = 30000;
  double detect_confidence = 0.10;
  double detect_sigma = 7.0;       // significance over the frame's clutter (many candidates)
  int detect_events = 1024;      // tau for detection = age of the n-th most recent event overall,
  std::int64_t detect_tau_min_us = 10000;  // but at least this (background noise must not shorten it)
  std::int64_t detect_fast_tau_us = 1500;  // a second, short window for fast balls (0 = off)
  std::int64_t detect_fresh_us = 5000;     // a detection needs an event on its ring this recent
  std::int64_t detect_period_us = 2000;  // pipelines detect at most this often while searching
};

enum class PuckStatus : std::uint8_t { searching, tracking, coasting };

struct PuckEstimate {
  std::int64_t t_us = 0;
  double u = 0.0, v = 0.0;     // pixel coordinates of the ball's centre
  double confidence = 0.0;     // template score at the estimate, 0..1
  double radius_px = 0.0;
  PuckStatus status = PuckStatus::searching;
  bool valid() const noexcept { return status != PuckStatus::searching; }
};

class PuckTracker {
public:
  // Throws ConfigError for bad settings, also when an age PUCK compares could exceed half the
  // time surface's horizon (surface_view.hpp): tau_max_us, detect_fresh_us, lost_after_us / 2
  // and recency_span x max(tau_max_us, detect_tau_min_us, detect_fast_tau_us) are at most
  // kTimeHorizonUs / 2 (8.9 min), so the 32-bit stamps answer as exact times would. (Only a tick
  // more than kTimeHorizonUs after the previous one, e.g. after an event gap that long, may see
  // a ring's events from before the horizon as new.)
  PuckTracker(int sensor_width, int sensor_height, PuckSettings settings = {});

  // One tracker tick on a view that covers requested_rect(): detects while searching, tracks
  // otherwise. Never allocates or throws.
  PuckEstimate step(const SurfaceView& view) noexcept;
  // Detects over the view's rect (a given region) now; true when a ball was found.
  bool detect(const SurfaceView& view) noexcept;
  // Pixels the next step() reads: the whole sensor while searching, else the ROI + template.
  PixelRect requested_rect() const noexcept;
  PuckStatus status() const noexcept { return status_; }
  double last_detect_sigma() const noexcept { return last_detect_sigma_; }  // of the last detect()
  const PuckSettings& settings() const noexcept { return s_; }
  void reset() noexcept;
  // Starts tracking at a known position (e.g. from an external detector).
  void start(double u, double v, double radius_px, std::int64_t t_us) noexcept;

private:
  double ring_width(double r) const noexcept;
  double tau_for_window(const SurfaceView& view, const PixelRect& r, double n, std::int64_t now) noexcept;
  // Fills work_ (stride work_stride_) with the recency-weighted view over `r`, zero elsewhere.
  struct FillStats {
    double mean_age = 0.0;  // µs, weighted by value
    double variance = 0.0;  // of the filled values over the rect (>= 1e-6)
  };
  float contrast_gamma(double tau) const noexcept;
  FillStats fill_weighted(const SurfaceView& view, const PixelRect& r, double tau, float* out, std::ptrdiff_t stride,
                          int ox, int oy) const noexcept;
  PuckEstimate track(const SurfaceView& view) noexcept;
  // The best candidate of a tick: pixel, sub-pixel offsets, weighted score, significance, whether
  // its ring has new events, and the centre of a re-chosen radius's template.
  struct TrackPeak {
    int x = 0, y = 0;
    double du = 0.0, dv = 0.0;
    float weighted = 0.0f;
    double sig = 0.0;
    bool fresh = false, radius_changed = false;
    double ru = 0.0, rv = 0.0;
  };
  void update_state(const SurfaceView& view, const TrackPeak& pk, double pu, double pv) noexcept;
  PuckEstimate estimate(std::int64_t now, double mean_age) const noexcept;
  void clear_window(const SurfaceView& view, const PixelRect& w) noexcept;
  void build_prefix(int side) noexcept;
  // The annulus of ring_alive / newest_on_ring for (r, w), cached.
  struct AnnulusMask {
    double r = -1.0, w = -1.0;
    int half = 0, ring_half = 0;    // box half-widths: ceil(hi + w) (the mask), ceil(hi)
    std::vector<std::int32_t> on;   // (2 half + 1)^2, 1 on the annulus (32 bits: the stamps' width)
  };
  const AnnulusMask& annulus(double r, double w) noexcept;
  bool ring_alive(const SurfaceView& view, int x, int y, double r, double w, std::int64_t since) noexcept;
  std::int64_t newest_on_ring(const SurfaceView& view, int x, int y, double r, double w) noexcept;
  float window_score(int wx, int wy) const noexcept;
  // window_score at (wx + 2 i, wy) for i in [0, n) into row_scores_ (n <= its size): a row of
  // the stride-2 grid of candidates.
  const float* window_scores(int wx, int wy, int n) noexcept;
  struct Neighbours {  // raw scores at (qx + i - 1, qy + j - 1) where have[j][i] (never the centre)
    int qx = 0, qy = 0;
    float raw[3][3] = {};
    bool have[3][3] = {};
  };
  Neighbours neighbour_scores(int qx, int qy, const PixelRect& range, int ox, int oy) noexcept;
  bool choose_radius(const SurfaceView& view, int cx, int cy, int s, double track_tau, double& u, double& v) noexcept;
  struct Detection {
    double score = -1.0, sigma = -1.0, r = 0.0, u = 0.0, v = 0.0;
  };
  // The most significant ring over the view's rect with recency window tau (µs).
  Detection detect_at(const SurfaceView& view, double tau) noexcept;

  PuckSettings s_;
  int W_, H_;
  // state
  PuckStatus status_ = PuckStatus::searching;
  double u_ = 0, v_ = 0, vu_ = 0, vv_ = 0, r_ = 0, confidence_ = 0, last_detect_sigma_ = 0;
  std::int64_t t_prev_ = 0, t_good_ = 0, t_radius_ = 0;
  // workspace
  RingTemplate tmpl_;
  std::vector<float> work_;
  std::vector<float> planes_;  // row prefix sums of work_, split by column parity (build_prefix)
  std::vector<float> row_scores_;  // one row of candidates' scores (window_scores)
  std::ptrdiff_t work_stride_ = 0;
  int work_margin_ = 0, max_search_ = 0;
  std::vector<std::int64_t> ages_;
  AnnulusMask annulus_;
  int annulus_capacity_ = 0;  // largest half-width annulus_.on has room for

  std::vector<float> full_;                    // recency-weighted full frame, padded
  struct Level {  // mean-pooled copy (factor f), padded by pool_margin_, with its integral image
    int f = 1, w = 0, h = 0;
    std::ptrdiff_t stride = 0;
    std::vector<float> img;
    std::vector<double> integral;  // (w + 1) x (h + 1)
  };
  Level levels_[3];  // f = 2, 4, 8
  std::ptrdiff_t full_stride_ = 0;
  int full_margin_ = 0, pool_margin_ = 0;
};

}  // namespace imacatch::perception
