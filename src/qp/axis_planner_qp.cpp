// Per-axis velocity-matching planner QP (eq:general_QP_formulation); see axis_planner_qp.hpp.
#include "imacatch/qp/axis_planner_qp.hpp"

#include "imacatch/qp/axis_closed_form.hpp"

#include <chrono>
#include <cmath>

namespace imacatch::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool valid(const AxisPlannerProblem& p, int T_max) {
  const double vals[] = {p.dt, p.x0, p.v_prev, p.x_target, p.v_target, p.rho};
  for (double v : vals) {
    if (!std::isfinite(v)) return false;
  }
  if (std::isnan(p.x_min) || std::isnan(p.x_max) || std::isnan(p.v_max) || std::isnan(p.a_max)) {
    return false;
  }
  return p.T >= 1 && p.T <= T_max && p.dt > 0.0 && p.rho > 0.0 && p.x_min <= p.x_max &&
         p.v_max >= 0.0 && p.a_max >= 0.0;
}

// The planner cost's part that the dense form's objective leaves out (1/2 v_o^2 + rho/2 v_prev^2).
double objective_constant(const AxisPlannerProblem& p) {
  return 0.5 * p.v_target * p.v_target + 0.5 * p.rho * p.v_prev * p.v_prev;
}

}  // namespace

// Natural order (for dumps and tests): variables v_0..v_{T-1};
// rows [catch equality; position rows i = 0..T-1; acceleration rows i = 0..T-1];
// H = e_{T-1} e_{T-1}ᵀ + rho DᵀD, g = -v_o e_{T-1} - rho v_prev e_0.
DenseProblem axis_planner_dense_form(const AxisPlannerProblem& p) {
  DenseProblem d;
  const int T = std::max(p.T, 1);
  const int m = 1 + 2 * T;
  d.H.setZero(T, T);
  d.A.setZero(m, T);
  d.g.setZero(T);
  d.lb.setConstant(T, -p.v_max);
  d.ub.setConstant(T, p.v_max);
  d.bl.resize(m);
  d.bu.resize(m);
  for (int i = 0; i < T; ++i) {
    d.H(i, i) = (i + 1 < T ? 2.0 : 1.0) * p.rho;
    if (i + 1 < T) d.H(i, i + 1) = d.H(i + 1, i) = -p.rho;
  }
  d.H(T - 1, T - 1) += 1.0;
  d.g(T - 1) = -p.v_target;
  d.g(0) += -p.rho * p.v_prev;
  d.A.row(0).setConstant(p.dt);
  d.bl(0) = d.bu(0) = p.x_target - p.x0;
  const double dv = p.dt * p.a_max;
  for (int i = 0; i < T; ++i) {
    d.A.row(1 + i).head(i + 1).setConstant(p.dt);
    d.bl(1 + i) = p.x_min - p.x0;
    d.bu(1 + i) = p.x_max - p.x0;
    d.A(1 + T + i, i) = 1.0;
    if (i > 0) d.A(1 + T + i, i - 1) = -1.0;
    d.bl(1 + T + i) = -dv + (i == 0 ? p.v_prev : 0.0);
    d.bu(1 + T + i) = dv + (i == 0 ? p.v_prev : 0.0);
  }
  d.constant = objective_constant(p);
  return d;
}

DenseProblem stack_block_diagonal(const std::vector<DenseProblem>& parts) {
  Eigen::Index n = 0, m = 0;
  for (const auto& d : parts) {
    n += d.H.rows();
    m += d.A.rows();
  }
  DenseProblem out;
  out.H.setZero(n, n);
  out.A.setZero(m, n);
  out.g.resize(n);
  out.lb.resize(n);
  out.ub.resize(n);
  out.bl.resize(m);
  out.bu.resize(m);
  Eigen::Index c = 0, r = 0;
  for (const auto& d : parts) {
    const auto nk = d.H.rows();
    const auto mk = d.A.rows();
    out.H.block(c, c, nk, nk) = d.H;
    out.A.block(r, c, mk, nk) = d.A;
    out.g.segment(c, nk) = d.g;
    out.lb.segment(c, nk) = d.lb;
    out.ub.segment(c, nk) = d.ub;
    out.bl.segment(r, mk) = d.bl;
    out.bu.segment(r, mk) = d.bu;
    out.constant += d.constant;
    c += nk;
    r += mk;
  }
  return out;
}

AxisPlannerQp::AxisPlannerQp(int T_max, const DenseQpSettings& settings)
    : T_max_(T_max), qp_(T_max, 1 + 2 * T_max, settings), banded_(T_max) {
  H_.setZero(T_max, T_max);
  A_.setZero(1 + 2 * T_max, T_max);
  g_.setZero(T_max);
  lb_.setZero(T_max);
  ub_.setZero(T_max);
  bl_.setZero(1 + 2 * T_max);
  bu_.setZero(1 + 2 * T_max);
  v_.setZero(T_max);
  cf_v_.setZero(T_max);
}

// Internal order: time reversed, w_j = v_{T-1-j}. Then H_T is the leading block of H_{T_max}
// (H(0,0) = 1 + rho, H(j,j) = 2 rho, off-diagonals -rho), so one factorisation serves every
// horizon, and row 1 + 2j (position) / 2 + 2j (acceleration) of reversed time j keeps its index
// when the horizon shrinks, so the working set carries over from tick to tick.
Status AxisPlannerQp::solve(const AxisPlannerProblem& p, bool closed_form) noexcept {
  if (!valid(p, T_max_)) {
    info_ = Info{};
    info_.status = Status::invalid_input;
    path_ = AxisPlannerPath::none;
    return Status::invalid_input;
  }
  const int T = p.T;
  constant_ = objective_constant(p);
  double structured_time = 0.0;
  if (closed_form && try_closed_form(p)) return Status::optimal;
  if (structured_) {
    const Status s = banded_.solve(p);
    if (s == Status::optimal) {
      v_.head(T) = banded_.v();
      T_ = T;
      info_ = banded_.info();
      info_.objective -= constant_;
      path_ = AxisPlannerPath::structured;
      return s;
    }
    structured_time = banded_.info().solve_time_s;
  }
  const int m = 1 + 2 * T;
  DenseQp::Changes changes;
  changes.H_is_leading_block = true;
  changes.A = T != last_T_;
  changes.H = T != last_T_ || p.rho != last_rho_;  // leading block of the prefactored H
  if (p.rho != last_rho_) {
    H_.setZero();
    for (int j = 0; j < T_max_; ++j) {
      H_(j, j) = 2.0 * p.rho;
      if (j + 1 < T_max_) H_(j, j + 1) = H_(j + 1, j) = -p.rho;
    }
    H_(0, 0) = 1.0 + p.rho;
    if (qp_.prefactor(H_) != Status::optimal) return Status::non_convex;
    last_rho_ = p.rho;
  }
  auto A = A_.topLeftCorner(m, T);
  if (changes.A) {
    A.setZero();
    A.row(0).setConstant(p.dt);
    for (int j = 0; j < T; ++j) {
      A.row(1 + 2 * j).segment(j, T - j).setConstant(p.dt);  // x_0 + dt sum_{j' >= j} w_j'
      A(2 + 2 * j, j) = 1.0;                                  // w_j - w_{j+1}  (or - v_prev)
      if (j + 1 < T) A(2 + 2 * j, j + 1) = -1.0;
    }
    last_T_ = T;
    last_dt_ = p.dt;
  } else if (p.dt != last_dt_) {
    A.row(0).setConstant(p.dt);
    for (int j = 0; j < T; ++j) A.row(1 + 2 * j).segment(j, T - j).setConstant(p.dt);
    last_dt_ = p.dt;
    changes.A = true;
  }
  auto g = g_.head(T);
  g.setZero();
  g(0) = -p.v_target;
  g(T - 1) += -p.rho * p.v_prev;
  lb_.head(T).setConstant(-p.v_max);
  ub_.head(T).setConstant(p.v_max);
  bl_(0) = bu_(0) = p.x_target - p.x0;
  const double dv = p.dt * p.a_max;
  for (int j = 0; j < T; ++j) {
    bl_(1 + 2 * j) = p.x_min - p.x0;
    bu_(1 + 2 * j) = p.x_max - p.x0;
    const double shift = j == T - 1 ? p.v_prev : 0.0;
    bl_(2 + 2 * j) = -dv + shift;
    bu_(2 + 2 * j) = dv + shift;
  }
  const Status s = qp_.solve(QpView{H_.topLeftCorner(T, T), g, lb_.head(T), ub_.head(T), A,
                                    bl_.head(m), bu_.head(m)},
                             changes);
  v_.head(T) = qp_.x().reverse();
  T_ = T;
  info_ = qp_.info();
  info_.solve_time_s += structured_time;
  path_ = AxisPlannerPath::dense;
  if (structured_ && s == Status::optimal) import_dense_working_set(T);
  return s;
}

// The closed-form path: the optimum when no inequality row (or only the terminal velocity row)
// is active; its working set becomes the structured solver's warm start.
bool AxisPlannerQp::try_closed_form(const AxisPlannerProblem& p, bool clip) noexcept {
  if (!structured_ || !valid(p, T_max_)) return false;
  const auto t0 = std::chrono::steady_clock::now();
  AxisClosedForm cf;
  refused_T_ = 0;
  if (!solve_axis_closed_form(p, cf_v_.head(p.T), cf, clip)) {
    if (cf.relaxed) {  // cf_v_ holds the relaxed line
      refused_T_ = p.T;
      refused_dt_ = p.dt;
    }
    return false;
  }
  v_.head(p.T) = cf_v_.head(p.T);
  T_ = p.T;
  constant_ = objective_constant(p);
  set_closed_form_working_set(cf, p.T);  // the next tick's warm start: this optimum's working set
  info_ = Info{};
  info_.status = Status::optimal;
  info_.objective = cf.cost - constant_;
  info_.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  path_ = AxisPlannerPath::closed_form;
  return true;
}

// The relaxed line clipped to the velocity box: its ramps stay tight where the box does not cut
// them, the samples beyond the box become velocity rows, and a plateau carries no acceleration
// row (a ramp row and two velocity rows on one sample would be inconsistent).
bool AxisPlannerQp::guess_relaxed_working_set(const AxisPlannerProblem& p) noexcept {
  if (refused_T_ == 0 || refused_T_ != p.T || refused_dt_ != p.dt) return false;
  auto v = cf_v_.head(p.T);
  if (std::isfinite(p.v_max)) v = v.cwiseMax(-p.v_max).cwiseMin(p.v_max);
  banded_.guess_working_set(p, v);
  return true;
}

int AxisPlannerQp::relaxed_box_side(const AxisPlannerProblem& p) const noexcept {
  if (refused_T_ == 0 || refused_T_ != p.T || refused_dt_ != p.dt || !std::isfinite(p.v_max)) return 0;
  const auto v = cf_v_.head(p.T);
  const bool above = v.maxCoeff() > p.v_max, below = v.minCoeff() < -p.v_max;
  return above == below ? 0 : above ? 1 : -1;
}

// Working set by time-to-go: the terminal velocity row is j = 0, the ramp at the start of the
// horizon the largest j.
void AxisPlannerQp::set_closed_form_working_set(const AxisClosedForm& cf, int T) noexcept {
  banded_.reset_warm_start();
  banded_.set_working(AxisRow::velocity, 0, cf.terminal_side);
  for (int i = 0; i < cf.ramp_start; ++i) banded_.set_working(AxisRow::acceleration, T - 1 - i, cf.start_side);
  for (int i = 0; i < cf.ramp_end; ++i) banded_.set_working(AxisRow::acceleration, i, cf.end_side);
}

// Dense (time-reversed) indices are time-to-go: bound j = velocity j, row 1 + 2j = position j,
// row 2 + 2j = acceleration j; the structured solver stores its working set the same way.
void AxisPlannerQp::import_dense_working_set(int T) noexcept {
  auto side = [](Active a) { return a == Active::lower ? 1 : a == Active::upper ? -1 : 0; };
  for (int j = 0; j <= T_max_; ++j) {
    const bool in = j < T;
    banded_.set_working(AxisRow::velocity, j, in ? side(qp_.active(j)) : 0);
    banded_.set_working(AxisRow::position, j, in && j >= 1 ? side(qp_.active(T + 1 + 2 * j)) : 0);
    banded_.set_working(AxisRow::acceleration, j, in ? side(qp_.active(T + 2 + 2 * j)) : 0);
  }
}

}  // namespace imacatch::qp
