// PUCK tracker with recency weighting, motion prediction, confidence / loss detection and
// multi-radius re-detection (see puck.hpp for the method).
#include "imacatch/error.hpp"
#include "imacatch/perception/puck.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <type_traits>

namespace imacatch::perception {

namespace {

PixelRect intersect(const PixelRect& a, const PixelRect& b) noexcept {
  const int x0 = std::max(a.x0, b.x0), y0 = std::max(a.y0, b.y0);
  const int x1 = std::min(a.x0 + a.w, b.x0 + b.w), y1 = std::min(a.y0 + a.h, b.y0 + b.h);
  return {x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
}

PixelRect around(int cx, int cy, int half) noexcept { return {cx - half, cy - half, 2 * half + 1, 2 * half + 1}; }

int extent_bound(double r) { return static_cast<int>(std::ceil(r + 1.5 * std::max(2.0, r / 4.0))) + 2; }

// Vertex offset of a parabola through (-1, l), (0, c), (1, r), clamped to +-0.5.
double parabola(double l, double c, double r) noexcept {
  const double den = l - 2.0 * c + r;
  if (!(den < 0.0)) return 0.0;
  return std::clamp(0.5 * (l - r) / den, -0.5, 0.5);
}

}  // namespace

PuckTracker::PuckTracker(int sensor_width, int sensor_height, PuckSettings settings)
    : s_(settings), W_(sensor_width), H_(sensor_height),
      tmpl_(std::max(settings.radius_max_px, settings.radius_px) + 2.0) {
  if (W_ <= 0 || H_ <= 0) throw ConfigError("PuckTracker", "sensor size must be positive");
  if (!(s_.radius_min_px > 0.5) || !(s_.radius_max_px >= s_.radius_min_px) || s_.radius_px < 0.0)
    throw ConfigError("PuckTracker", "radius_min_px > 0.5, radius_max_px >= radius_min_px, radius_px >= 0");
  if (s_.roi_px < 1 || s_.roi_px > 200) throw ConfigError("PuckTracker.roi_px", "must be 1..200");
  if (!(s_.sigma_px > 0.0) || !(s_.recency_span > 0.0) || s_.tau_min_us <= 0 || s_.tau_max_us < s_.tau_min_us || s_.velocity_tau_us <= 0)
    throw ConfigError("PuckTracker", "sigma_px, recency_span, tau_min_us must be positive, tau_max >= tau_min");
  // The ages PUCK compares stay below half the time surface's horizon (surface_view.hpp): then
  // the 32-bit stamps give the same answers as the event times.
  constexpr std::int64_t kAgeMax = kTimeHorizonUs / 2;
  if (s_.tau_max_us > kAgeMax || s_.detect_fresh_us > kAgeMax || s_.lost_after_us / 2 > kAgeMax)
    throw ConfigError("PuckTracker", "tau_max_us, detect_fresh_us and lost_after_us / 2 must be <= 536870912 us");
  const double longest_tau = static_cast<double>(std::max({s_.tau_max_us, s_.detect_tau_min_us, s_.detect_fast_tau_us}));
  if (s_.recency_span * longest_tau > static_cast<double>(kAgeMax))
    throw ConfigError("PuckTracker.recency_span",
                      "recency_span x max(tau_max_us, detect_tau_min_us, detect_fast_tau_us) must be <= 536870912 us");
  const double rmax = std::max(s_.radius_max_px, s_.radius_px) + 2.0;
  if (s_.ring_width_px > 0.0 && s_.ring_width_px > std::max(2.0, rmax / 4.0))
    throw ConfigError("PuckTracker.ring_width_px", "must be <= max(2, radius_max_px / 4)");
  const int E = extent_bound(rmax);
  max_search_ = 3 * s_.roi_px;
  work_margin_ = E;
  const int side = 2 * (max_search_ + E + 2) + 1;
  work_stride_ = side;
  const std::size_t slack = RingTemplate::kSpanSlack;  // span scores read past a window's last pixel
  work_.assign(static_cast<std::size_t>(side) * side + slack, 0.0f);
  planes_.assign(static_cast<std::size_t>(2 * side) * RingTemplate::plane_stride(side + 1) + slack, 0.0f);
  ages_.resize(static_cast<std::size_t>(std::max(side * side, 16)));
  row_scores_.assign(static_cast<std::size_t>(side), 0.0f);
  {  // the annulus box of any radius up to rmax: half-width ceil(r + 1.5 w + 1) <= E
    annulus_capacity_ = E;
    annulus_.on.assign(static_cast<std::size_t>(2 * E + 1) * (2 * E + 1), 0);
  }
  full_margin_ = E;
  full_stride_ = W_ + 2 * E;
  full_.assign(static_cast<std::size_t>(full_stride_) * (H_ + 2 * E) + slack, 0.0f);
  pool_margin_ = E / 2 + 2;
  for (int l = 0; l < 3; ++l) {
    Level& L = levels_[l];
    L.f = 2 << l;
    L.w = W_ / L.f;
    L.h = H_ / L.f;
    L.stride = L.w + 2 * pool_margin_;
    L.img.assign(static_cast<std::size_t>(L.stride) * (L.h + 2 * pool_margin_) + slack, 0.0f);
    L.integral.assign(static_cast<std::size_t>(L.w + 1) * (L.h + 1), 0.0);
  }
  r_ = s_.radius_px > 0 ? s_.radius_px : s_.radius_min_px;
  tmpl_.build(r_, ring_width(r_), work_stride_, work_stride_ + 1);
}

double PuckTracker::ring_width(double r) const noexcept {
  return s_.ring_width_px > 0.0 ? s_.ring_width_px : std::max(2.0, r / 4.0);
}

void PuckTracker::reset() noexcept {
  status_ = PuckStatus::searching;
  vu_ = vv_ = 0.0;
  confidence_ = 0.0;
}

void PuckTracker::start(double u, double v, double radius_px, std::int64_t t_us) noexcept {
  u_ = u;
  v_ = v;
  vu_ = vv_ = 0.0;
  r_ = radius_px > 0.0 ? radius_px : r_;
  tmpl_.build(r_, ring_width(r_), work_stride_, work_stride_ + 1);
  t_prev_ = t_good_ = t_radius_ = t_us;
  status_ = PuckStatus::tracking;
}

PixelRect PuckTracker::requested_rect() const noexcept {
  const PixelRect sensor{0, 0, W_, H_};
  if (status_ == PuckStatus::searching) return sensor;
  const int half = max_search_ + tmpl_.extent() + 2;
  return intersect(around(static_cast<int>(std::lround(u_)), static_cast<int>(std::lround(v_)), half), sensor);
}

double PuckTracker::tau_for_window(const SurfaceView& view, const PixelRect& r, double n, std::int64_t now) noexcept {
  const PixelRect q = intersect(r, view.rect);
  const std::size_t want = static_cast<std::size_t>(std::max(1.0, n));
  // Dense windows: when n pixels fired within tau_min, the clamped n-th age is tau_min (one
  // counting pass instead of the selection; it stops at the n-th).
  const std::int32_t young_after = view.stamp_after(now - s_.tau_min_us);  // age < tau_min
  std::size_t young = 0, count = 0;
  for (int y = q.y0; y < q.y0 + q.h && young < want; ++y) {
    const std::int32_t* t = view.stamp_row(q.x0, y);
    for (int x = 0; x < q.w; ++x) young += t[x] > young_after;
  }
  if (young >= want) return static_cast<double>(s_.tau_min_us);
  // The k-th smallest age of the fired pixels, clamped to [tau_min, tau_max]: only ages below
  // tau_max can be it unclamped, so only they are selected among.
  const std::int32_t below_after = view.stamp_after(now - s_.tau_max_us);  // age < tau_max
  const std::int64_t now_rel = now - view.epoch;                          // age = now_rel - stamp
  std::size_t below = 0;  // fired pixels younger than tau_max, their ages in ages_
  for (int y = q.y0; y < q.y0 + q.h; ++y) {
    const std::int32_t* t = view.stamp_row(q.x0, y);
    for (int x = 0; x < q.w; ++x) {
      if (t[x] == kStampNever) continue;
      ++count;
      if (t[x] > below_after && below < ages_.size()) ages_[below++] = now_rel - t[x];
    }
  }
  if (count == 0) return static_cast<double>(s_.tau_max_us);
  const std::size_t k = std::min<std::size_t>(count, want) - 1;
  if (below <= k) return static_cast<double>(s_.tau_max_us);  // the k-th is >= tau_max
  std::nth_element(ages_.begin(), ages_.begin() + static_cast<std::ptrdiff_t>(k), ages_.begin() + static_cast<std::ptrdiff_t>(below));
  return std::clamp(static_cast<double>(ages_[k]), static_cast<double>(s_.tau_min_us), static_cast<double>(s_.tau_max_us));
}

// Contrast adaptation (fix 5): on a dense, fast edge every event decays its k x k patch, so all
// but the newest pixels of the ring are near 0 in EROS (0.84^20 after 20 neighbouring events)
// and the template scores fall below the confidence thresholds; on sparse streams the same decay
// is what erases the old trail. The EROS values are raised to gamma, from 0 (a binary "fired
// within the window" surface) when the recency window tau is at most contrast_tau_binary_us
// (dense) to 1 (EROS as is) from contrast_tau_eros_us (sparse), linear in between.
float PuckTracker::contrast_gamma(double tau) const noexcept {
  if (!s_.contrast_adaptation) return 1.0f;
  const double lo = static_cast<double>(s_.contrast_tau_binary_us), hi = static_cast<double>(s_.contrast_tau_eros_us);
  return static_cast<float>(std::clamp((tau - lo) / std::max(1.0, hi - lo), 0.0, 1.0));
}

namespace {
// The smallest age (µs, >= 0) whose recency factor 1 - age * inv is <= 0 in float arithmetic: a
// pixel at least that old has weight 0 whatever its EROS value. The factor does not increase
// with the age, so bisection finds it.
std::int64_t zero_weight_age(float inv) noexcept {
  auto zero = [inv](std::int64_t a) noexcept { return 1.0f - static_cast<float>(a) * inv <= 0.0f; };
  std::int64_t lo = 0, hi = std::int64_t{1} << 62;
  if (!zero(hi)) return std::numeric_limits<std::int64_t>::max();  // (inv < 2^-62) never zero
  while (hi - lo > 1) {
    const std::int64_t mid = lo + (hi - lo) / 2;
    (zero(mid) ? hi : lo) = mid;
  }
  return zero(lo) ? lo : hi;
}

using Lanes = float __attribute__((vector_size(16)));
using Ints = std::int32_t __attribute__((vector_size(16)));
using Uints = std::uint32_t __attribute__((vector_size(16)));

// EROS^gamma (fix 5) in its three forms, per value and per 4 lanes (the same operations): as
// is, binary, a power.
struct AsIs {
  float operator()(float v) const noexcept { return v; }
  Lanes operator()(Lanes v) const noexcept { return v; }
};
struct Binary {
  float operator()(float v) const noexcept { return v <= 0.0f ? v : 1.0f; }
  Lanes operator()(Lanes v) const noexcept { return v <= 0.0f ? v : Lanes{1.0f, 1.0f, 1.0f, 1.0f}; }
};
struct Power {
  float gamma;
  float operator()(float v) const noexcept { return v <= 0.0f ? v : std::pow(v, gamma); }
  Lanes operator()(Lanes v) const noexcept {
    for (int i = 0; i < 4; ++i) v[i] = (*this)(v[i]);
    return v;
  }
};

// The weight of pixel i of a run, w = ev(e) * max(0, 1 - age * inv) if young (stamp >
// young_after), else 0, with its age: scalar, and 4 lanes at a time (the same operations lane
// by lane). Ages are 32-bit differences (exact for the young: below kTimeHorizonUs).
template <class Contrast>
[[gnu::always_inline]] inline void weight1(const float* e, const std::int32_t* t, float* o, float* age,
                                           std::uint32_t now32, float inv, std::int32_t young_after, Contrast ev) noexcept {
  *age = static_cast<float>(static_cast<std::int32_t>(now32 - static_cast<std::uint32_t>(*t)));
  *o = *t > young_after ? ev(*e) * std::max(0.0f, 1.0f - *age * inv) : 0.0f;
}
template <class Contrast>
[[gnu::always_inline]] inline void weight4(const float* e, const std::int32_t* t, float* o, float* age,
                                           std::uint32_t now32, float inv, std::int32_t young_after, Contrast ev) noexcept {
  Ints ti;
  Lanes ei;
  std::memcpy(&ti, t, sizeof ti);
  std::memcpy(&ei, e, sizeof ei);
  const Lanes a = __builtin_convertvector(reinterpret_cast<Ints>(now32 - reinterpret_cast<Uints>(ti)), Lanes);
  const Lanes lin = 1.0f - a * inv, zero = {};
  const Lanes w = ev(ei) * (zero < lin ? lin : zero);  // std::max(0, lin)
  const Lanes out = ti > young_after ? w : zero;
  std::memcpy(o, &out, sizeof out);
  std::memcpy(age, &a, sizeof a);
}

// m <= 8 pixels of a row of fill_weighted, some of them young: their weights into o and the
// sums (w, w * age, w^2) in pixel order. A zero adds nothing to a sum (each is +0 or a nonzero;
// w, age finite), so adding every pixel's term gives the sums of the young pixels alone bit for
// bit, without a branch per pixel.
template <class Contrast>
[[gnu::always_inline]] inline void fill_run(const float* e, const std::int32_t* t, float* o, int m, std::uint32_t now32,
                                            float inv, std::int32_t young_after, Contrast ev, float& rw, float& rwa,
                                            float& rww) noexcept {
  float age[8];
  if (m == 8) {
    weight4(e, t, o, age, now32, inv, young_after, ev);
    weight4(e + 4, t + 4, o + 4, age + 4, now32, inv, young_after, ev);
  } else {
    for (int i = 0; i < m; ++i) weight1(e + i, t + i, o + i, age + i, now32, inv, young_after, ev);
  }
  for (int i = 0; i < m; ++i) {
    rw += o[i];
    rwa += o[i] * age[i];
    rww += o[i] * o[i];
  }
}

// One row of fill_weighted (n pixels, age = now_rel - stamp): runs of 8 pixels without a young
// one (found with one branch) are zeroed, the others go through fill_run.
template <class Contrast>
void fill_row(const float* e, const std::int32_t* t, float* o, int n, std::int64_t now_rel, float inv,
              std::int32_t young_after, Contrast ev, float& rw, float& rwa, float& rww) noexcept {
  constexpr int kRun = 8;
  const auto now32 = static_cast<std::uint32_t>(now_rel);  // (modulo 2^32)
  auto run = [&](int x0, int m) [[gnu::always_inline]] {  // (m = kRun: unrolled, one vector compare)
    int young = 0;
    for (int x = x0; x < x0 + m; ++x) young |= t[x] > young_after;
    if (!young)
      std::fill(o + x0, o + x0 + m, 0.0f);
    else
      fill_run(e + x0, t + x0, o + x0, m, now32, inv, young_after, ev, rw, rwa, rww);
  };
  int x0 = 0;
  for (; x0 + kRun <= n; x0 += kRun) run(x0, kRun);
  if (x0 < n) run(x0, n - x0);
}
}  // namespace

PuckTracker::FillStats PuckTracker::fill_weighted(const SurfaceView& view, const PixelRect& r, double tau, float* out,
                                                  std::ptrdiff_t stride, int ox, int oy) const noexcept {
  const PixelRect q = intersect(r, view.rect);
  const double span = s_.recency_span * tau;
  const float inv = static_cast<float>(1.0 / span);
  const std::int64_t now = view.t_now;
  const float gamma = contrast_gamma(tau);
  // Pixels at least zero_age old have weight 0 (the constructor bounds zero_age below
  // kTimeHorizonUs, so the stamps tell their ages exactly).
  const std::int32_t young_after = view.stamp_after(now - std::min(zero_weight_age(inv), kTimeHorizonUs));
  const std::int64_t now_rel = now - view.epoch;
  double sw = 0.0, swa = 0.0, sww = 0.0;
  for (int y = q.y0; y < q.y0 + q.h; ++y) {
    const float* e = view.eros + (y - view.rect.y0) * view.stride + (q.x0 - view.rect.x0);
    const std::int32_t* t = view.stamp_row(q.x0, y);
    float* o = out + (y - oy) * stride + (q.x0 - ox);
    float rw = 0.0f, rwa = 0.0f, rww = 0.0f;
    if (y + 4 < q.y0 + q.h)  // rows 4 ahead: the surfaces are larger than the cache
      for (int x = 0; x < q.w; x += 16) __builtin_prefetch(t + 4 * view.tstride + x);
    if (!s_.recency) {
      for (int x = 0; x < q.w; ++x) {
        o[x] = e[x];
        rw += e[x];
        rww += e[x] * e[x];
      }
    } else if (gamma >= 1.0f) {
      fill_row(e, t, o, q.w, now_rel, inv, young_after, AsIs{}, rw, rwa, rww);
    } else if (gamma <= 0.0f) {
      fill_row(e, t, o, q.w, now_rel, inv, young_after, Binary{}, rw, rwa, rww);
    } else {
      fill_row(e, t, o, q.w, now_rel, inv, young_after, Power{gamma}, rw, rwa, rww);
    }
    sw += rw;
    swa += rwa;
    sww += rww;
  }
  FillStats f;
  const double n = static_cast<double>(std::max(1, r.w * r.h));  // pixels outside the view count as 0
  f.mean_age = sw > 0.0 ? swa / sw : 0.0;
  const double mean = sw / n;
  f.variance = std::max(1e-6, sww / n - mean * mean);
  return f;
}

PuckEstimate PuckTracker::step(const SurfaceView& view) noexcept {
  if (status_ == PuckStatus::searching) {
    PuckEstimate e;
    e.t_us = view.t_now;
    if (!detect(view)) {
      e.confidence = confidence_;  // best (rejected) detection score
      return e;
    }
    e.u = u_;
    e.v = v_;
    e.radius_px = r_;
    e.confidence = confidence_;
    e.status = status_;
    return e;
  }
  return track(view);
}

// The tracker's state after a tick: the measurement update at a confident, fresh peak; the
// prediction while the ring is stale or weak; the loss after lost_after_us.
void PuckTracker::update_state(const SurfaceView& view, const TrackPeak& pk, double pu, double pv) noexcept {
  const std::int64_t now = view.t_now;
  if (confidence_ >= s_.lost_confidence && pk.sig >= s_.lost_sigma && pk.weighted > 0.0f) {
    if (pk.fresh || !s_.motion_prediction) {
      const double zu = pk.x + pk.du, zv = pk.y + pk.dv;
      const double a = s_.motion_prediction ? s_.alpha : 1.0;
      const double ru = zu - pu, rv = zv - pv;
      u_ = pu + a * ru;
      v_ = pv + a * rv;
      if (s_.motion_prediction) {
        // vel += residual / tau_v: the velocity averages over ~tau_v whatever the tick rate.
        vu_ += ru / static_cast<double>(s_.velocity_tau_us);
        vv_ += rv / static_cast<double>(s_.velocity_tau_us);
        const double sp = std::hypot(vu_, vv_), vmax = s_.max_speed_px_s * 1e-6;  // px/µs
        if (sp > vmax) vu_ *= vmax / sp, vv_ *= vmax / sp;
      }
      if (ring_alive(view, pk.x, pk.y, r_, ring_width(r_), now - s_.lost_after_us / 2)) t_good_ = now;
      if (pk.radius_changed) u_ = pk.ru, v_ = pk.rv;  // the new template's centre, not the old one's arc
      status_ = PuckStatus::tracking;
    } else {
      // A confident but stale ring: no new event in the ROI. After lost_after_us the ball has
      // stopped making events (occluded, caught, at rest): report the loss rather than the
      // footprint it left in the surface.
      u_ = pu;
      v_ = pv;
      status_ = now - t_good_ > s_.lost_after_us ? PuckStatus::searching : PuckStatus::tracking;
    }
  } else {
    u_ = pu;
    v_ = pv;
    vu_ *= s_.coast_velocity_decay;
    vv_ *= s_.coast_velocity_decay;
    status_ = PuckStatus::coasting;
    if (now - t_good_ > s_.lost_after_us) status_ = PuckStatus::searching;
  }
}

// The estimate reported for the tick (lag-compensated output while tracking).
PuckEstimate PuckTracker::estimate(std::int64_t now, double mean_age) const noexcept {
  PuckEstimate e;
  e.t_us = now;
  e.u = u_;
  e.v = v_;
  if (s_.motion_prediction && s_.lag_compensation && status_ == PuckStatus::tracking) {
    // Output only (feeding it back would make the filter unstable): advance by the mean age.
    const double a = std::min(mean_age, static_cast<double>(s_.lag_compensation_max_us));
    e.u = std::clamp(u_ + vu_ * a, 0.0, W_ - 1.0);
    e.v = std::clamp(v_ + vv_ * a, 0.0, H_ - 1.0);
  }
  e.confidence = confidence_;
  e.radius_px = r_;
  e.status = status_;
  return e;
}

PuckEstimate PuckTracker::track(const SurfaceView& view) noexcept {
  const std::int64_t now = view.t_now;
  const double dt = static_cast<double>(std::max<std::int64_t>(0, now - t_prev_));
  double pu = u_, pv = v_;
  if (s_.motion_prediction) {
    pu += vu_ * dt;
    pv += vv_ * dt;
  }
  pu = std::clamp(pu, 0.0, W_ - 1.0);
  pv = std::clamp(pv, 0.0, H_ - 1.0);
  const double speed = std::hypot(vu_, vv_);
  const int s = std::min(max_search_, s_.roi_px + static_cast<int>(std::ceil(0.5 * speed * dt)));
  const int ext = tmpl_.extent();
  // Radius adaptation (a ball approaching the camera, or a detection at the wrong size).
  const bool radius_check = s_.radius_update_us > 0 && s_.radius_px <= 0.0 && now - t_radius_ >= s_.radius_update_us;
  const int cx = static_cast<int>(std::lround(pu)), cy = static_cast<int>(std::lround(pv));
  const int half = s + std::min(ext, work_margin_) + 1;
  const int ox = cx - half, oy = cy - half;
  const int side = 2 * half + 1;
  clear_window(view, around(cx, cy, half));
  const PixelRect roi = around(cx, cy, s + static_cast<int>(std::ceil(r_)) + 1);
  const double n = s_.recency_events > 0.0 ? s_.recency_events : 2.0 * std::numbers::pi * r_;
  const double tau = s_.recency ? tau_for_window(view, roi, n, now) : 1.0;
  const FillStats fill = fill_weighted(view, around(cx, cy, half), tau, work_.data(), work_stride_, ox, oy);
  const double mean_age = fill.mean_age;
  // Row prefix sums of the window when the run form of the template is cheaper.
  if (tmpl_.use_runs()) build_prefix(side);
  auto raw_at = [&](int x, int y) noexcept { return window_score(x - ox, y - oy); };
  // Likelihood over the candidates, Gaussian-weighted around the prediction (separable).
  const double inv2s2 = 1.0 / (2.0 * s_.sigma_px * s_.sigma_px);
  float gx[2 * 200 * 3 + 1], gy[2 * 200 * 3 + 1];
  for (int d = -s; d <= s; ++d) {
    const double ddx = cx + d - pu, ddy = cy + d - pv;
    gx[d + s] = static_cast<float>(std::exp(-ddx * ddx * inv2s2));
    gy[d + s] = static_cast<float>(std::exp(-ddy * ddy * inv2s2));
  }
  float best = -1.0f, best_raw = 0.0f;
  int bx = cx, by = cy;
  auto weighted_at = [&](int x, int y) -> float {
    if (x < 0 || y < 0 || x >= W_ || y >= H_ || std::abs(x - cx) > s || std::abs(y - cy) > s) return 0.0f;
    const float raw = raw_at(x, y);
    return std::max(raw, 0.0f) * gx[x - cx + s] * gy[y - cy + s];
  };
  auto consider_raw = [&](int x, int y, float raw) {
    const float w = std::max(raw, 0.0f) * gx[x - cx + s] * gy[y - cy + s];
    if (w > best) {
      best = w;
      best_raw = raw;
      bx = x;
      by = y;
    }
  };
  const int ylo = std::max(0, cy - s), yhi = std::min(H_ - 1, cy + s);
  const int xlo = std::max(0, cx - s), xhi = std::min(W_ - 1, cx + s);
  for (int y = ylo; y <= yhi; y += 2) {  // the stride-2 grid, a row of scores at a time
    const float* row = window_scores(xlo - ox, y - oy, (xhi - xlo) / 2 + 1);
    for (int x = xlo; x <= xhi; x += 2) consider_raw(x, y, row[(x - xlo) / 2]);
  }
  // Stride 1 around the grid's best (its 8 neighbours are off the grid), kept for the parabola.
  const Neighbours nb = neighbour_scores(bx, by, {xlo, ylo, xhi - xlo + 1, yhi - ylo + 1}, ox, oy);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i)
      if (nb.have[j][i]) consider_raw(nb.qx + i - 1, nb.qy + j - 1, nb.raw[j][i]);
  auto weighted_near = [&](int x, int y) -> float {  // weighted_at, from nb where it has the pixel
    const int i = x - nb.qx + 1, j = y - nb.qy + 1;
    if (i < 0 || j < 0 || i > 2 || j > 2 || !nb.have[j][i]) return weighted_at(x, y);
    return std::max(nb.raw[j][i], 0.0f) * gx[x - cx + s] * gy[y - cy + s];
  };
  const double du = parabola(weighted_near(bx - 1, by), best, weighted_near(bx + 1, by));
  const double dv = parabola(weighted_near(bx, by - 1), best, weighted_near(bx, by + 1));
  const double sig = best_raw / std::sqrt(fill.variance * tmpl_.norm2());
  // New events on the ring at the estimate since the previous tick? (Anywhere in the ROI is not
  // enough: background activity would keep the footprint of a vanished ball alive.)
  const bool fresh = newest_on_ring(view, bx, by, r_, ring_width(r_)) > t_prev_;
  bool radius_changed = false;
  double ru_c = 0.0, rv_c = 0.0;
  if (radius_check && fresh && best_raw > 0.0f) {
    t_radius_ = now;
    radius_changed = choose_radius(view, cx, cy, s, tau, ru_c, rv_c);
  }
  confidence_ = best_raw;
  TrackPeak pk;
  pk.x = bx;
  pk.y = by;
  pk.du = du;
  pk.dv = dv;
  pk.weighted = best;
  pk.sig = sig;
  pk.fresh = fresh;
  pk.radius_changed = radius_changed;
  pk.ru = ru_c;
  pk.rv = rv_c;
  update_state(view, pk, pu, pv);
  t_prev_ = now;
  return estimate(now, mean_age);
}

// Zeroes the window `w` of work_ where fill_weighted will not write it: only needed where w
// reaches past the view (fill_weighted writes every pixel of w inside it).
void PuckTracker::clear_window(const SurfaceView& view, const PixelRect& w) noexcept {
  const PixelRect inside = intersect(w, view.rect);
  if (inside.w == w.w && inside.h == w.h) return;
  for (int y = 0; y < w.h; ++y) std::fill_n(work_.data() + y * work_stride_, w.w, 0.0f);
}

// Row prefix sums P[y][x] (x = 0..side: the sum of the row's first x pixels) of the first `side`
// rows and columns of work_, stored split by column parity (RingTemplate::score_runs_planes).
void PuckTracker::build_prefix(int side) noexcept {
  const std::ptrdiff_t ps2 = RingTemplate::plane_stride(work_stride_ + 1);
  float* const planes = planes_.data();
  const float* const work = work_.data();
  // `rows` rows from y0 at a time: independent running sums (in registers for a compile-time
  // count), each in column order.
  auto rows_from = [&](int y0, auto rows) [[gnu::always_inline]] {
    float acc[rows] = {};
    for (int r = 0; r < rows; ++r) planes[2 * (y0 + r) * ps2] = 0.0f;  // P[y][0]
    for (int x = 1; x <= side; ++x)
      for (int r = 0; r < rows; ++r)
        planes[(2 * (y0 + r) + (x & 1)) * ps2 + (x >> 1)] = acc[r] += work[(y0 + r) * work_stride_ + x - 1];
  };
  constexpr int kRows = 8;
  int y0 = 0;
  for (; y0 + kRows <= side; y0 += kRows) rows_from(y0, std::integral_constant<int, kRows>{});
  for (; y0 < side; ++y0) rows_from(y0, std::integral_constant<int, 1>{});
}

// Template score centred at window pixel (wx, wy) of work_, in the form the template prefers.
float PuckTracker::window_score(int wx, int wy) const noexcept {
  float v;  // the span form with one centre: the same sum, its terms in SIMD lanes, not serial
  if (tmpl_.use_runs()) tmpl_.score_runs_planes(planes_.data(), wx, wy, 1, &v);
  else tmpl_.score_span(work_.data() + wy * work_stride_ + wx, 1, &v);
  return v;
}

// The scores of the 8 neighbours of (qx, qy) inside `range` (pixels; window origin ox, oy):
// each row's pair (qx - 1, qx + 1) in one span of the stride-2 form (the same sums as alone).
PuckTracker::Neighbours PuckTracker::neighbour_scores(int qx, int qy, const PixelRect& range, int ox, int oy) noexcept {
  Neighbours nb;
  nb.qx = qx;
  nb.qy = qy;
  const bool left = qx - 1 >= range.x0, right = qx + 1 < range.x0 + range.w;
  for (int j = 0; j < 3; ++j) {
    const int y = qy + j - 1;
    if (y < range.y0 || y >= range.y0 + range.h) continue;
    if (left && right) {
      const float* pair = window_scores(qx - 1 - ox, y - oy, 2);
      nb.raw[j][0] = pair[0];
      nb.raw[j][2] = pair[1];
    } else if (left) {
      nb.raw[j][0] = window_score(qx - 1 - ox, y - oy);
    } else if (right) {
      nb.raw[j][2] = window_score(qx + 1 - ox, y - oy);
    }
    nb.have[j][0] = left;
    nb.have[j][2] = right;
    if (j != 1) {
      nb.raw[j][1] = window_score(qx - ox, y - oy);
      nb.have[j][1] = true;
    }
  }
  return nb;
}

const float* PuckTracker::window_scores(int wx, int wy, int n) noexcept {
  float* out = row_scores_.data();
  n = std::min(n, static_cast<int>(row_scores_.size()));
  if (tmpl_.use_runs()) tmpl_.score_runs_planes(planes_.data(), wx, wy, n, out);
  else tmpl_.score_span<2>(work_.data() + wy * work_stride_ + wx, n, out);
  return out;
}

// Radius re-choice around the prediction (cx, cy): candidates r / step and r * step^k
// (k = 1..4 on dense windows, where a template far too small sits on an arc after a detection of
// a ball entering the view; k = 1 on sparse ones, whose partial arcs would mislead it), each at its best position (unweighted score / sqrt(sum w^2)) within the search
// half-width s widened by the radius change: a template of the wrong size sits on an arc of the
// ring, off the ball's centre by up to the radius difference. The window is weighted with the
// recency tau of the largest candidate's perimeter, so that a larger ring is lit all round.
// Growing needs 10 % more, shrinking 30 % (partial arcs of a sparse ring favour small templates).
// Returns true and the new template's centre when the radius changed (r_ and tmpl_ updated).
bool PuckTracker::choose_radius(const SurfaceView& view, int cx, int cy, int s, double track_tau, double& u,
                                double& v) noexcept {
  const int growth = contrast_gamma(track_tau) < 1.0f ? 4 : 1;  // sparse windows: one step (partial arcs mislead)
  const double r_top = std::min(r_ * std::pow(s_.radius_step, growth), s_.radius_max_px);
  const int ext_top = std::min(static_cast<int>(std::ceil(r_top + 1.5 * ring_width(r_top))) + 1, work_margin_);
  const int reach = std::min(max_search_, s + static_cast<int>(std::ceil(r_top - r_)) + 2);
  const int half = reach + ext_top + 1, side = 2 * half + 1;
  const int ox = cx - half, oy = cy - half;
  const std::int64_t now = view.t_now;
  const double tau = s_.recency ? tau_for_window(view, around(cx, cy, reach + static_cast<int>(std::ceil(r_top)) + 1),
                                                 2.0 * std::numbers::pi * r_top, now)
                                : 1.0;
  clear_window(view, around(cx, cy, half));
  fill_weighted(view, around(cx, cy, half), tau, work_.data(), work_stride_, ox, oy);
  build_prefix(side);  // every candidate radius, whichever form it uses
  struct Best {
    double n = -1.0;
    int x = 0, y = 0;
  };
  auto best_at = [&](double rc) -> Best {
    tmpl_.build(rc, ring_width(rc), work_stride_, work_stride_ + 1);
    const int lim = std::min(half - tmpl_.extent() - 1, s + static_cast<int>(std::ceil(std::abs(rc - r_))) + 2);
    Best b{-1.0, cx, cy};
    if (lim < 0) return b;
    const int x0 = std::max(0, cx - lim), x1 = std::min(W_ - 1, cx + lim);
    const int y0 = std::max(0, cy - lim), y1 = std::min(H_ - 1, cy + lim);
    float m = -1.0f;
    for (int y = y0; y <= y1; y += 2) {
      const float* row = window_scores(x0 - ox, y - oy, (x1 - x0) / 2 + 1);
      for (int x = x0; x <= x1; x += 2)
        if (const float q = row[(x - x0) / 2]; q > m) m = q, b.x = x, b.y = y;
    }
    const Neighbours nb = neighbour_scores(b.x, b.y, {x0, y0, x1 - x0 + 1, y1 - y0 + 1}, ox, oy);
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        if (const float q = nb.raw[j][i]; nb.have[j][i] && q > m) m = q, b.x = nb.qx + i - 1, b.y = nb.qy + j - 1;
    b.n = m / std::sqrt(tmpl_.norm2());
    return b;
  };
  double best_r = r_;
  Best best = best_at(r_);
  double rc = r_ / s_.radius_step;
  for (int k = 0; k <= growth; ++k, rc = k == 1 ? r_ * s_.radius_step : rc * s_.radius_step) {
    if (rc < 0.8 * s_.radius_min_px || rc > s_.radius_max_px + 1e-9) continue;
    const Best b = best_at(rc);
    if (b.n > (rc < r_ ? 1.3 : 1.1) * best.n) best = b, best_r = rc;
  }
  const bool changed = best_r != r_;
  r_ = best_r;
  u = best.x;
  v = best.y;
  tmpl_.build(r_, ring_width(r_), work_stride_, work_stride_ + 1);
  return changed;
}

bool PuckTracker::detect(const SurfaceView& view) noexcept {
  const std::int64_t now = view.t_now;
  // The recency window: adaptive on sparse streams (the n-th most recent event, at least
  // detect_tau_min_us, so that background activity cannot shorten it), short on dense ones
  // (detect_fast_tau_us: a fast ball's ring is smeared over speed x tau).
  const double tau_adaptive = view.t_recent_global > kNever
                                  ? std::clamp(static_cast<double>(now - view.t_recent_global),
                                               static_cast<double>(std::max(s_.tau_min_us, s_.detect_tau_min_us)),
                                               static_cast<double>(std::max(s_.tau_max_us, s_.detect_tau_min_us)))
                                  : static_cast<double>(s_.tau_max_us);
  // Dense streams (detect_events events within detect_tau_min_us) use the short window alone,
  // sparse ones the adaptive window alone: one full-frame pass per detection.
  const bool dense = view.t_recent_global > kNever && now - view.t_recent_global < s_.detect_tau_min_us;
  const Detection best = detect_at(view, s_.detect_fast_tau_us > 0 && dense ? static_cast<double>(s_.detect_fast_tau_us)
                                                                             : tau_adaptive);
  last_detect_sigma_ = best.sigma;
  if (best.score >= s_.detect_confidence && best.sigma >= s_.detect_sigma) {
    start(best.u, best.v, best.r, now);
    confidence_ = best.score;
    return true;
  }
  tmpl_.build(r_, ring_width(r_), work_stride_, work_stride_ + 1);
  status_ = PuckStatus::searching;
  confidence_ = std::max(0.0, best.score);
  return false;
}

// The annulus |d - r| <= w / 2 + 1 as a mask over the box of half-width ceil(hi + w) (the box of
// ring_alive), d the distance of a pixel from the box's centre; rebuilt when r or w changes.
const PuckTracker::AnnulusMask& PuckTracker::annulus(double r, double w) noexcept {
  AnnulusMask& m = annulus_;
  if (r == m.r && w == m.w) return m;
  m.r = r;
  m.w = w;
  const double lo = std::max(0.0, r - 0.5 * w - 1.0), hi = r + 0.5 * w + 1.0;
  // (Boxes are clipped to the room reserved for radius_max: only a start() at a larger radius
  // would need more, and its template is clipped the same way.)
  m.half = std::min(static_cast<int>(std::ceil(hi + w)), annulus_capacity_);
  m.ring_half = std::min(static_cast<int>(std::ceil(hi)), m.half);
  const int side = 2 * m.half + 1;
  for (int dy = -m.half; dy <= m.half; ++dy)
    for (int dx = -m.half; dx <= m.half; ++dx) {
      const double d2 = static_cast<double>(dx) * dx + static_cast<double>(dy) * dy;
      m.on[static_cast<std::size_t>((dy + m.half) * side + dx + m.half)] = d2 >= lo * lo && d2 <= hi * hi;
    }
  return m;
}

// Time of the newest event on the annulus |d - r| <= w / 2 + 1 around (x, y) (kNever if none).
std::int64_t PuckTracker::newest_on_ring(const SurfaceView& view, int x, int y, double r, double w) noexcept {
  const AnnulusMask& m = annulus(r, w);
  const int side = 2 * m.half + 1;
  const PixelRect q = intersect(around(x, y, m.ring_half), view.rect);
  std::int32_t newest = kStampNever;
  for (int yy = q.y0; yy < q.y0 + q.h; ++yy) {
    const std::int32_t* t = view.stamp_row(q.x0, yy);
    const std::int32_t* on = m.on.data() + (yy - y + m.half) * side + (q.x0 - x + m.half);
    static_assert(kStampNever == 0);  // and stamps are >= 0: t & -on is the stamp on the annulus, else kStampNever
    for (int xx = 0; xx < q.w; ++xx) newest = std::max(newest, t[xx] & -on[xx]);
  }
  return view.time_of(newest);
}

// Is the ring at (x, y) still making events, rather than background activity falling on an old
// footprint? Counts the events since `since` on the annulus |d - r| <= w / 2 + 1 and in the rest
// of the box (the ring's inside and a band of width w outside it): alive when the ring has at
// least 3 and more than 3 times the density of the rest (a local signal-to-background test; the
// box's background activity is the same per pixel).
bool PuckTracker::ring_alive(const SurfaceView& view, int x, int y, double r, double w, std::int64_t since) noexcept {
  const AnnulusMask& m = annulus(r, w);
  const int side = 2 * m.half + 1;
  const PixelRect q = intersect(around(x, y, m.half), view.rect);
  const std::int32_t after = view.stamp_after(since);
  int ring = 0, ring_px = 0, fired = 0;  // (at most the box's (2 half + 1)^2 pixels)
  for (int yy = q.y0; yy < q.y0 + q.h; ++yy) {
    const std::int32_t* t = view.stamp_row(q.x0, yy);
    const std::int32_t* on = m.on.data() + (yy - y + m.half) * side + (q.x0 - x + m.half);
    for (int xx = 0; xx < q.w; ++xx) {
      const std::int32_t f = t[xx] > after;
      ring_px += on[xx];
      ring += on[xx] & f;
      fired += f;
    }
  }
  const double rg = static_cast<double>(ring), rg_px = static_cast<double>(ring_px);
  const double rest = static_cast<double>(fired - ring), rest_px = static_cast<double>(q.w * q.h - ring_px);
  return rg >= 3.0 && rg * rest_px > 3.0 * (rest + 1.0) * rg_px;
}

PuckTracker::Detection PuckTracker::detect_at(const SurfaceView& view, double tau) noexcept {
  // full_'s margins are zero from construction on and fill_weighted writes every pixel of the
  // region: only a region short of the sensor leaves old values to clear.
  const PixelRect region = intersect(view.rect, {0, 0, W_, H_});
  if (region.w != W_ || region.h != H_) std::fill(full_.begin(), full_.end(), 0.0f);
  // tmpl_'s score at one centre, in the span form (the same sum; images have the span's slack).
  auto score_at = [this](const float* center) noexcept {
    float v;
    tmpl_.score_span(center, 1, &v);
    return v;
  };
  const FillStats fill =
      fill_weighted(view, region, tau, full_.data() + full_margin_ * full_stride_ + full_margin_, full_stride_, 0, 0);
  // Mean pooling 2x, 4x, 8x and integral images.
  const float* f0 = full_.data() + full_margin_ * full_stride_ + full_margin_;
  for (int l = 0; l < 3; ++l) {
    Level& L = levels_[l];
    const float* src = l == 0 ? f0 : levels_[l - 1].img.data() + pool_margin_ * levels_[l - 1].stride + pool_margin_;
    const std::ptrdiff_t ss = l == 0 ? full_stride_ : levels_[l - 1].stride;
    float* dst = L.img.data() + pool_margin_ * L.stride + pool_margin_;
    const std::size_t iw = static_cast<std::size_t>(L.w) + 1;
    for (int y = 0; y < L.h; ++y) {
      double row = 0.0;
      for (int x = 0; x < L.w; ++x) {
        const float* a = src + (2 * y) * ss + 2 * x;
        const float v = 0.25f * (a[0] + a[1] + a[ss] + a[ss + 1]);
        dst[y * L.stride + x] = v;
        row += v;
        L.integral[(y + 1) * iw + x + 1] = L.integral[y * iw + x + 1] + row;
      }
    }
  }
  const double rmax = std::min(s_.radius_max_px, std::min(W_, H_) / 3.0);
  const double rfixed = s_.radius_px;
  struct Candidate {
    double score = -1.0;  // score / sqrt(sum w^2): comparable across radii on the same image
    double r = 0.0;
    int x = 0, y = 0;
  } level_best[3];
  for (double r = rfixed > 0 ? rfixed : s_.radius_min_px; r <= (rfixed > 0 ? rfixed : rmax) + 1e-9; r *= 1.25) {
    const int l = r < 6.0 ? 0 : (r < 16.0 ? 1 : 2);
    const Level& L = levels_[l];
    const float* P = L.img.data() + pool_margin_ * L.stride + pool_margin_;
    tmpl_.build(r / L.f, 1.0, L.stride);
    const double inv_norm = 1.0 / std::sqrt(tmpl_.norm2());
    const int e = tmpl_.extent();
    if (e > pool_margin_) continue;
    const std::size_t iw = static_cast<std::size_t>(L.w) + 1;
    const int x0 = std::max(0, region.x0 / L.f), x1 = std::min(L.w, (region.x0 + region.w + L.f - 1) / L.f);
    const int y0 = std::max(0, region.y0 / L.f), y1 = std::min(L.h, (region.y0 + region.h + L.f - 1) / L.f);
    const float min_mass = 0.5f;  // at least half a lit coarse pixel around the candidate
    auto box_mass = [&](int xa, int ya, int xb, int yb) noexcept {  // pixels [xa, xb) x [ya, yb)
      return L.integral[yb * iw + xb] - L.integral[ya * iw + xb] - L.integral[yb * iw + xa] + L.integral[ya * iw + xa];
    };
    // Tiles of 16 candidates whose boxes together hold less than min_mass / 2 are skipped: each
    // box is inside that union, and the integral's round-off (< 1e-4 even for 8192^2 pixels of
    // value 1) cannot lift a box from below min_mass / 2 to min_mass.
    constexpr int kTile = 16;
    for (int y = y0; y < y1; ++y) {
      const int ya = std::max(0, y - e), yb = std::min(L.h, y + e + 1);
      if (box_mass(0, ya, L.w, yb) < 0.5 * min_mass) continue;
      for (int tx = x0; tx < x1; tx += kTile) {
        const int tx1 = std::min(x1, tx + kTile);
        if (box_mass(std::max(0, tx - e), ya, std::min(L.w, tx1 + e), yb) < 0.5 * min_mass) continue;
        bool lit[kTile];
        int n_lit = 0;
        for (int x = tx; x < tx1; ++x) {
          const int xa = std::max(0, x - e), xb = std::min(L.w, x + e + 1);
          n_lit += lit[x - tx] = box_mass(xa, ya, xb, yb) >= min_mass;
        }
        // Many candidates: the tile's scores at once (span form: each the same sum as alone).
        float tile[kTile];
        const bool span = n_lit >= 4;
        if (span) tmpl_.score_span(P + y * L.stride + tx, tx1 - tx, tile);
        for (int x = tx; x < tx1; ++x) {
          if (!lit[x - tx]) continue;
          const double sc = (span ? tile[x - tx] : score_at(P + y * L.stride + x)) * inv_norm;
          if (sc > level_best[l].score) level_best[l] = {sc, r, x, y};
        }
      }
    }
  }
  Detection best;
  for (int l = 0; l < 3; ++l) {
    const Candidate& c = level_best[l];
    if (c.score <= 0.0) continue;
    const int f = levels_[l].f;
    tmpl_.build(c.r, ring_width(c.r), full_stride_);
    if (tmpl_.extent() > full_margin_) continue;
    const int ux = c.x * f + f / 2, uy = c.y * f + f / 2, h = f / 2 + 1;
    float fbest = -1.0f;
    int fx = ux, fy = uy;
    const int rx0 = std::max(0, ux - h), rx1 = std::min(W_ - 1, ux + h);
    float row[16];  // 2 h + 1 <= 11 scores (f <= 8)
    for (int y = std::max(0, uy - h); y <= std::min(H_ - 1, uy + h); ++y) {
      tmpl_.score_span(f0 + y * full_stride_ + rx0, rx1 - rx0 + 1, row);
      for (int x = rx0; x <= rx1; ++x)
        if (const float sc = row[x - rx0]; sc > fbest) fbest = sc, fx = x, fy = y;
    }
    auto at = [&](int x, int y) {
      return (x < 0 || y < 0 || x >= W_ || y >= H_) ? 0.0f : score_at(f0 + y * full_stride_ + x);
    };
    const double sig = fbest / std::sqrt(fill.variance * tmpl_.norm2());
    if (sig > best.sigma && newest_on_ring(view, fx, fy, c.r, ring_width(c.r)) >= view.t_now - s_.detect_fresh_us) {
      best.sigma = sig;
      best.score = fbest;
      best.r = c.r;
      best.u = fx + parabola(at(fx - 1, fy), fbest, at(fx + 1, fy));
      best.v = fy + parabola(at(fx, fy - 1), fbest, at(fx, fy + 1));
    }
  }
  return best;
}

}  // namespace imacatch::perception
