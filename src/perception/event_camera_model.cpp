// Event-camera model: log-intensity threshold crossings of a pinhole view of a sphere.
#include "imacatch/perception/event_camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace imacatch::perception {

namespace {
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // inclusive
  bool contains(int x, int y) const noexcept { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
};
}  // namespace

Eigen::Vector2d PinholeCamera::project(const Eigen::Vector3d& p_world) const noexcept {
  const Eigen::Vector3d c = world_to_camera * p_world;
  if (!(c.z() > 0.0)) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return {fx * c.x() / c.z() + cx, fy * c.y() / c.z() + cy};
}

PinholeCamera PinholeCamera::looking_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                                        const Eigen::Vector3d& up, double f_px, int width, int height) {
  const Eigen::Vector3d z = (target - position).normalized();
  const Eigen::Vector3d x = z.cross(up).normalized();  // image right
  const Eigen::Vector3d y = z.cross(x);                // image down
  Eigen::Matrix3d R;  // rows: camera axes in world
  R.row(0) = x.transpose();
  R.row(1) = y.transpose();
  R.row(2) = z.transpose();
  PinholeCamera cam;
  cam.fx = cam.fy = f_px;
  cam.cx = 0.5 * (width - 1);
  cam.cy = 0.5 * (height - 1);
  cam.width = width;
  cam.height = height;
  cam.world_to_camera.linear() = R;
  cam.world_to_camera.translation() = -R * position;
  return cam;
}

EventCameraModel::EventCameraModel(const PinholeCamera& camera, const BallScene& scene, const EventCameraSettings& s)
    : cam_(camera), scene_(scene), s_(s), rng_(s.seed) {
  if (cam_.width <= 0 || cam_.height <= 0) throw std::invalid_argument("EventCameraModel: camera size");
  if (!(s_.contrast_on > 0.0) || !(s_.contrast_off > 0.0) || s_.contrast_sigma < 0.0 || s_.refractory_us < 0.0 ||
      s_.noise_rate_hz < 0.0 || !(s_.log_eps > 0.0) || !(s_.max_subpixel_motion > 0.0) || s_.hot_pixels < 0 ||
      s_.hot_pixel_rate_hz < 0.0)
    throw std::invalid_argument("EventCameraModel: thresholds > 0, sigma, refractory, noise, hot pixels >= 0");
  const std::size_t n = static_cast<std::size_t>(cam_.width) * cam_.height;
  if (static_cast<std::size_t>(s_.hot_pixels) > n) throw std::invalid_argument("EventCameraModel: more hot pixels than pixels");
  c_on_.resize(n);
  c_off_.resize(n);
  std::normal_distribution<double> non(s_.contrast_on, s_.contrast_sigma), noff(s_.contrast_off, s_.contrast_sigma);
  for (std::size_t i = 0; i < n; ++i) {
    c_on_[i] = static_cast<float>(std::max(0.01, non(rng_)));
    c_off_[i] = static_cast<float>(std::max(0.01, noff(rng_)));
  }
  std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(n - 1));
  for (int i = 0; i < s_.hot_pixels; ++i) hot_.push_back(pick(rng_));
  log_bg_ = std::log(scene_.background_brightness + s_.log_eps);
  ref_.assign(n, 0.0f);
  last_l_.assign(n, 0.0f);
  last_event_.assign(n, -1e18);
  shapes_.reserve(8);
  lerp_.reserve(8);
}

Eigen::Vector3d EventCameraModel::ball_image(const Eigen::Vector3d& c_world) const noexcept {
  const Eigen::Vector3d c = cam_.world_to_camera * c_world;
  const Eigen::Vector2d uv = cam_.project(c_world);
  return {uv.x(), uv.y(), c.z() > 0.0 ? cam_.fx * scene_.radius_m / c.z() : 0.0};
}

ImageShape EventCameraModel::ball_shape(const Eigen::Vector3d& c_world) const noexcept {
  const Eigen::Vector3d d = ball_image(c_world);
  ImageShape b;
  b.u = d.x();
  b.v = d.y();
  b.half_w = b.half_h = d.z();
  b.brightness = scene_.ball_brightness;
  b.visible = std::isfinite(d.x()) && std::isfinite(d.y());
  return b;
}

namespace {

// Fraction of pixel (x, y) covered by the shape (1 px anti-aliasing band).
double coverage(double x, double y, const ImageShape& s) noexcept {
  if (s.kind == ImageShape::Kind::disc) {
    const double dx = x - s.u, dy = y - s.v, d2 = dx * dx + dy * dy;
    const double ro = s.half_w + 0.5, ri = std::max(0.0, s.half_w - 0.5);
    if (d2 >= ro * ro) return 0.0;
    if (d2 <= ri * ri) return 1.0;
    return std::clamp(ro - std::sqrt(d2), 0.0, 1.0);
  }
  const double cx = std::clamp(s.half_w + 0.5 - std::abs(x - s.u), 0.0, 1.0);
  const double cy = std::clamp(s.half_h + 0.5 - std::abs(y - s.v), 0.0, 1.0);
  return cx * cy;
}

// Pixels a shape can touch while moving from a to b (clipped to the sensor).
PixelBox swept_box(const ImageShape& a, const ImageShape& b, int w, int h) noexcept {
  const bool disc = a.kind == ImageShape::Kind::disc;
  const double mx = std::max(a.half_w, b.half_w) + 2.0;
  const double my = disc ? mx : std::max(a.half_h, b.half_h) + 2.0;
  PixelBox r;
  r.x0 = std::max(0, static_cast<int>(std::floor(std::min(a.u, b.u) - mx)));
  r.x1 = std::min(w - 1, static_cast<int>(std::ceil(std::max(a.u, b.u) + mx)));
  r.y0 = std::max(0, static_cast<int>(std::floor(std::min(a.v, b.v) - my)));
  r.y1 = std::min(h - 1, static_cast<int>(std::ceil(std::max(a.v, b.v) + my)));
  return r;
}

double shape_motion(const ImageShape& a, const ImageShape& b) noexcept {
  return std::max({std::abs(b.u - a.u), std::abs(b.v - a.v), std::abs(b.half_w - a.half_w), std::abs(b.half_h - a.half_h)});
}

}  // namespace

double EventCameraModel::log_intensity(double x, double y, std::span<const ImageShape> shapes) const noexcept {
  double I = scene_.background_brightness;
  bool painted = false;
  for (const ImageShape& s : shapes) {
    if (!s.visible) continue;
    const double c = coverage(x, y, s);
    if (c <= 0.0) continue;
    I = c >= 1.0 ? s.brightness : I + (s.brightness - I) * c;
    painted = true;
  }
  return painted ? std::log(I + s_.log_eps) : log_bg_;
}

void EventCameraModel::reset(const Eigen::Vector3d& c_world, std::int64_t t_us) {
  const ImageShape b = ball_shape(c_world);
  reset_shapes(std::span<const ImageShape>(&b, 1), t_us);
}

void EventCameraModel::step(const Eigen::Vector3d& c_world, std::int64_t t_us, std::vector<Event>& out) {
  const ImageShape b = ball_shape(c_world);
  step_shapes(std::span<const ImageShape>(&b, 1), t_us, out);
}

void EventCameraModel::reset_shapes(std::span<const ImageShape> shapes, std::int64_t t_us) {
  shapes_.assign(shapes.begin(), shapes.end());
  t_ = t_us;
  for (int y = 0; y < cam_.height; ++y)
    for (int x = 0; x < cam_.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * cam_.width + x;
      last_l_[i] = ref_[i] = static_cast<float>(log_intensity(x, y, shapes_));
    }
  std::fill(last_event_.begin(), last_event_.end(), -1e18);
}

void EventCameraModel::emit(int x, int y, double t, std::uint8_t p, std::vector<Event>& out) noexcept {
  const std::size_t i = static_cast<std::size_t>(y) * cam_.width + x;
  if (t - last_event_[i] < s_.refractory_us) return;
  last_event_[i] = t;
  Event e;
  e.t = static_cast<std::int64_t>(std::floor(t));
  e.x = static_cast<std::uint16_t>(x);
  e.y = static_cast<std::uint16_t>(y);
  e.p = p;
  out.push_back(e);
}

// Threshold crossings of one pixel between the sub-step's start (last_l_) and its end (`shapes`).
void EventCameraModel::render_pixel(int x, int y, double ta, double tb, std::span<const ImageShape> shapes,
                                    std::vector<Event>& out) noexcept {
  const std::size_t i = static_cast<std::size_t>(y) * cam_.width + x;
  const double la = last_l_[i], lb = log_intensity(x, y, shapes);
  if (lb == la) return;
  double ref = ref_[i];
  const double con = c_on_[i], coff = c_off_[i];
  while (lb - ref >= con) {  // ON crossings
    ref += con;
    emit(x, y, ta + (ref - la) / (lb - la) * (tb - ta), 1, out);
  }
  while (ref - lb >= coff) {  // OFF crossings
    ref -= coff;
    emit(x, y, ta + (ref - la) / (lb - la) * (tb - ta), 0, out);
  }
  ref_[i] = static_cast<float>(ref);
  last_l_[i] = static_cast<float>(lb);
}

void EventCameraModel::step_shapes(std::span<const ImageShape> shapes, std::int64_t t_us, std::vector<Event>& out) {
  out.clear();
  if (shapes.size() != shapes_.size()) throw std::invalid_argument("EventCameraModel::step_shapes: the number of shapes changed");
  const double t0 = static_cast<double>(t_), t1 = static_cast<double>(t_us);
  if (!(t1 > t0)) return;
  // A shape hidden or off the image at either end does not move (it appears or vanishes at once).
  auto finite = [](const ImageShape& s) { return std::isfinite(s.u) && std::isfinite(s.v); };
  double motion = 0.0;
  for (std::size_t k = 0; k < shapes.size(); ++k)
    if (finite(shapes_[k]) && finite(shapes[k])) motion = std::max(motion, shape_motion(shapes_[k], shapes[k]));
  const int n = std::clamp(static_cast<int>(std::ceil(motion / s_.max_subpixel_motion)), 1, 10000);
  lerp_.assign(shapes.begin(), shapes.end());
  for (int j = 1; j <= n; ++j) {
    const double a = static_cast<double>(j) / n;
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      const ImageShape &s0 = shapes_[k], &s1 = shapes[k];
      if (!finite(s0) || !finite(s1)) continue;
      lerp_[k].u = s0.u + a * (s1.u - s0.u);
      lerp_[k].v = s0.v + a * (s1.v - s0.v);
      lerp_[k].half_w = s0.half_w + a * (s1.half_w - s0.half_w);
      lerp_[k].half_h = s0.half_h + a * (s1.half_h - s0.half_h);
    }
    const double ta = t0 + (t1 - t0) * (j - 1) / n, tb = t0 + (t1 - t0) * a;
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      const ImageShape &s0 = shapes_[k], &s1 = shapes[k];
      if (!(s0.visible && finite(s0)) && !(s1.visible && finite(s1))) continue;  // nothing of it to see
      const PixelBox box = swept_box(finite(s0) ? s0 : s1, finite(s1) ? s1 : s0, cam_.width, cam_.height);
      for (int y = box.y0; y <= box.y1; ++y)
        for (int x = box.x0; x <= box.x1; ++x) {
          bool done = false;  // evaluated already in an earlier shape's box this sub-step
          for (std::size_t q = 0; q < k && !done; ++q) {
            const ImageShape &p0 = shapes_[q], &p1 = shapes[q];
            if (!(p0.visible && finite(p0)) && !(p1.visible && finite(p1))) continue;
            done = swept_box(finite(p0) ? p0 : p1, finite(p1) ? p1 : p0, cam_.width, cam_.height).contains(x, y);
          }
          if (!done) render_pixel(x, y, ta, tb, lerp_, out);
        }
    }
  }
  shapes_.assign(shapes.begin(), shapes.end());
  add_noise(t0, t1, out);
  std::sort(out.begin(), out.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
  t_ = t_us;
}

// Background activity (drawn sparsely: a count per step, then random pixels and times) and hot pixels.
void EventCameraModel::add_noise(double t0, double t1, std::vector<Event>& out) {
  const double expected = s_.noise_rate_hz * cam_.width * cam_.height * (t1 - t0) * 1e-6;
  if (expected > 0.0) {
    std::poisson_distribution<int> count(expected);
    const int k = count(rng_);
    std::uniform_int_distribution<int> ux(0, cam_.width - 1), uy(0, cam_.height - 1);
    std::uniform_real_distribution<double> ut(t0, t1);
    for (int i = 0; i < k; ++i) {
      const int x = ux(rng_), y = uy(rng_);
      emit(x, y, ut(rng_), static_cast<std::uint8_t>(rng_() & 1u), out);
    }
  }
  const double hot = s_.hot_pixel_rate_hz * (t1 - t0) * 1e-6;
  if (hot_.empty() || !(hot > 0.0)) return;
  std::poisson_distribution<int> count(hot);
  std::uniform_real_distribution<double> ut(t0, t1);
  for (const std::uint32_t i : hot_) {
    const int x = static_cast<int>(i % static_cast<std::uint32_t>(cam_.width)), y = static_cast<int>(i / static_cast<std::uint32_t>(cam_.width));
    for (int c = count(rng_); c > 0; --c) emit(x, y, ut(rng_), static_cast<std::uint8_t>(rng_() & 1u), out);
  }
}

}  // namespace imacatch::perception
