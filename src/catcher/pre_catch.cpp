#include "imacatch/catcher/pre_catch.hpp"

#include "imacatch/planning/catch_target.hpp"

#include <tuple>

namespace imacatch::catcher {

namespace {

template <int N>
estimation::BallisticKalmanFilter<N> make_filter(const estimation::KalmanConfig& kc, const std::array<int, N>& axes,
                                                 const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  typename estimation::BallisticKalmanFilter<N>::State x0;
  for (int j = 0; j < N; ++j) {
    x0(2 * j) = p(axes[j]);
    x0(2 * j + 1) = v(axes[j]);
  }
  return estimation::BallisticKalmanFilter<N>(kc, axes, x0);
}

std::variant<estimation::KalmanFilter1D, estimation::KalmanFilter2D, estimation::KalmanFilter3D> make_kf(
    const PipelineConfig& c) {
  switch (c.filter) {
    case FilterKind::z: return make_filter<1>(c.kalman, {2}, c.x0_position, c.x0_velocity);
    case FilterKind::zy: return make_filter<2>(c.kalman, {2, 1}, c.x0_position, c.x0_velocity);
    case FilterKind::xyz: break;
  }
  return make_filter<3>(c.kalman, {0, 1, 2}, c.x0_position, c.x0_velocity);
}

}  // namespace

PreCatch::PreCatch(const PipelineConfig& cfg)
    : cfg_(cfg),
      kf_(make_kf(cfg)),
      predictor_(cfg.catching),
      height_selector_(cfg.catch_height, cfg.planner),
      vm_(cfg.planner),
      fp_(cfg.planner),
      interp_(cfg.planner.T_max, cfg.planner.limits.a_max, cfg.interpolation) {}

void PreCatch::reset(const planning::ReferenceState& start) noexcept {
  interp_.reset(start);
  ref_now_ = interp_.sample(start.t);
}

void PreCatch::measure(const ObjectMeasurement& m) noexcept {
  std::visit(
      [&](auto& f) {
        using F = std::decay_t<decltype(f)>;
        typename F::Measurement z;
        for (int j = 0; j < F::Measurement::RowsAtCompileTime; ++j) z(j) = m.p_m(f.axes()[static_cast<std::size_t>(j)]);
        f.update(m.t_s, z);
      },
      kf_);
}

void PreCatch::estimate(double t_s, bool planner_tick, PipelineState& s) noexcept {
  std::visit(
      [&](const auto& f) {
        s.has_estimate = f.started();
        if (!f.started()) return;
        const auto x = f.predicted_state(t_s);
        s.ball_est_m = cfg_.catching.unobserved_position;
        for (int j = 0; j < static_cast<int>(f.axes().size()); ++j) s.ball_est_m(f.axes()[static_cast<std::size_t>(j)]) = x(2 * j);
      },
      kf_);
  if (!planner_tick) return;
  estimation::CatchPrediction p = std::visit([&](const auto& f) { return predictor_.predict(f, t_s); }, kf_);
  if (p.usable() && cfg_.catch_height_auto && !height_chosen_) {
    choose_catch_height(t_s, s);
    p = std::visit([&](const auto& f) { return predictor_.predict(f, t_s); }, kf_);
  }
  if (p.usable()) {
    s.prediction = p;
    s.has_prediction = true;
  }
}

// The first stage (eq:general_QP_formulation_old), once, from the filter's current estimate.
void PreCatch::choose_catch_height(double t_s, PipelineState& s) noexcept {
  height_chosen_ = true;
  const planning::ReferenceState now = interp_.sample(t_s);
  const auto [t_o, z_o, vz_o] = std::visit(
      [&](const auto& f) {
        const int iz = f.index_of_axis(2);
        return std::make_tuple(f.time(), f.x()(2 * iz) - cfg_.catching.ball_radius_m, f.x()(2 * iz + 1));
      },
      kf_);
  height_ = height_selector_.select(now, t_o, z_o, vz_o, cfg_.kalman.gravity_mps2, cfg_.catching.catch_height_m);
  predictor_.set_catch_height(height_.height);
  s.catch_height_m = height_.height;
}

void PreCatch::plan(double t_s, bool planner_tick, PipelineState& s) noexcept {
  s.replanned = false;
  if (planner_tick && s.has_prediction && s.prediction.t_c > t_s) {
    s.replanned = true;
    const planning::ReferenceState now = interp_.sample(t_s);
    const planning::CatchTarget target =
        cfg_.orient_basket ? planning::to_facing_catch_target(s.prediction, cfg_.max_tilt_rad, cfg_.catching.ball_radius_m)
                           : planning::to_catch_target(s.prediction);
    const planning::Plan* plan = nullptr;
    if (cfg_.method.prc == PrcPlanner::velocity_matching) {
      s.plan_status = vm_.plan(now, target);
      plan = &vm_.current_plan();
      s.last_plan_solve_s = vm_.last_solve_time_s();
    } else if (cfg_.fp_profile == PipelineConfig::FpProfile::time_optimal) {
      s.plan_status = fp_.plan(now, target);
      plan = &fp_.current_plan();
      s.last_plan_solve_s = 0.0;
    } else {
      planning::ReferenceState at;  // constant position at the predicted catching point
      at.t = t_s;
      at.x.head<3>() = target.position;
      interp_.reset(at);
      s.plan_status = planning::PlanStatus::catch_plan;
      s.last_plan_solve_s = 0.0;
      ++s.plans;
    }
    last_plan_ = plan;
    if (plan != nullptr && s.plan_status != planning::PlanStatus::frozen) {
      interp_.load(*plan);
      plan_loaded_ = true;
      ++s.plans;
    }
  }
  ref_now_ = interp_.sample(t_s);
}

void PreCatch::hold(double t_s) noexcept {
  planning::ReferenceState at = ref_now_;
  at.t = t_s;
  at.v.setZero();
  interp_.reset(at);
  ref_now_ = interp_.sample(t_s);
}

int PreCatch::rejected_measurements() const noexcept {
  return std::visit([](const auto& f) { return f.rejected_count(); }, kf_);
}
int PreCatch::accepted_measurements() const noexcept {
  return std::visit([](const auto& f) { return f.accepted_count(); }, kf_);
}
int PreCatch::outlier_measurements() const noexcept {
  return std::visit([](const auto& f) { return f.outlier_count(); }, kf_);
}

}  // namespace imacatch::catcher
