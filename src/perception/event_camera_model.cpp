// Event-camera model: log-intensity threshold crossings of a pinhole view of a sphere.
#include "imacatch/perception/event_camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace imacatch::perception {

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
      s_.noise_rate_hz < 0.0 || !(s_.log_eps > 0.0) || !(s_.max_subpixel_motion > 0.0))
    throw std::invalid_argument("EventCameraModel: thresholds > 0, sigma, refractory, noise >= 0");
  const std::size_t n = static_cast<std::size_t>(cam_.width) * cam_.height;
  c_on_.resize(n);
  c_off_.resize(n);
  std::normal_distribution<double> non(s_.contrast_on, s_.contrast_sigma), noff(s_.contrast_off, s_.contrast_sigma);
  for (std::size_t i = 0; i < n; ++i) {
    c_on_[i] = static_cast<float>(std::max(0.01, non(rng_)));
    c_off_[i] = static_cast<float>(std::max(0.01, noff(rng_)));
  }
  log_bg_ = std::log(scene_.background_brightness + s_.log_eps);
  log_ball_ = std::log(scene_.ball_brightness + s_.log_eps);
  ref_.assign(n, 0.0f);
  last_l_.assign(n, 0.0f);
  last_event_.assign(n, -1e18);
}

Eigen::Vector3d EventCameraModel::ball_image(const Eigen::Vector3d& c_world) const noexcept {
  const Eigen::Vector3d c = cam_.world_to_camera * c_world;
  const Eigen::Vector2d uv = cam_.project(c_world);
  return {uv.x(), uv.y(), c.z() > 0.0 ? cam_.fx * scene_.radius_m / c.z() : 0.0};
}

double EventCameraModel::log_intensity(double x, double y, const Eigen::Vector3d& disc) const noexcept {
  const double dx = x - disc.x(), dy = y - disc.y(), d2 = dx * dx + dy * dy;
  const double ro = disc.z() + 0.5, ri = std::max(0.0, disc.z() - 0.5);
  if (d2 >= ro * ro) return log_bg_;
  if (d2 <= ri * ri) return log_ball_;
  const double cover = std::clamp(ro - std::sqrt(d2), 0.0, 1.0);
  const double I = scene_.background_brightness + (scene_.ball_brightness - scene_.background_brightness) * cover;
  return std::log(I + s_.log_eps);
}

void EventCameraModel::reset(const Eigen::Vector3d& c_world, std::int64_t t_us) {
  disc_ = ball_image(c_world);
  t_ = t_us;
  for (int y = 0; y < cam_.height; ++y)
    for (int x = 0; x < cam_.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * cam_.width + x;
      last_l_[i] = ref_[i] = static_cast<float>(log_intensity(x, y, disc_));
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

void EventCameraModel::step(const Eigen::Vector3d& c_world, std::int64_t t_us, std::vector<Event>& out) {
  out.clear();
  const Eigen::Vector3d d0 = disc_, d1 = ball_image(c_world);
  const double t0 = static_cast<double>(t_), t1 = static_cast<double>(t_us);
  if (!(t1 > t0)) return;
  const bool visible0 = std::isfinite(d0.x()) && std::isfinite(d0.y());
  const bool visible1 = std::isfinite(d1.x()) && std::isfinite(d1.y());
  if (visible0 && visible1) {
    const double motion = std::max({std::abs(d1.x() - d0.x()), std::abs(d1.y() - d0.y()), std::abs(d1.z() - d0.z())});
    const int n = std::clamp(static_cast<int>(std::ceil(motion / s_.max_subpixel_motion)), 1, 10000);
    const double m = std::max(d0.z(), d1.z()) + 2.0;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min(d0.x(), d1.x()) - m)));
    const int x1 = std::min(cam_.width - 1, static_cast<int>(std::ceil(std::max(d0.x(), d1.x()) + m)));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min(d0.y(), d1.y()) - m)));
    const int y1 = std::min(cam_.height - 1, static_cast<int>(std::ceil(std::max(d0.y(), d1.y()) + m)));
    for (int j = 1; j <= n; ++j) {
      const double a = static_cast<double>(j) / n;
      const Eigen::Vector3d dj = d0 + a * (d1 - d0);
      const double ta = t0 + (t1 - t0) * (j - 1) / n, tb = t0 + (t1 - t0) * a;
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * cam_.width + x;
          const double la = last_l_[i], lb = log_intensity(x, y, dj);
          if (lb == la) continue;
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
    }
  }
  disc_ = d1;
  // Background activity, drawn sparsely.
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
  std::sort(out.begin(), out.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
  t_ = t_us;
}

}  // namespace imacatch::perception
