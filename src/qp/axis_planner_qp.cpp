// Per-axis velocity-matching planner QP (eq:general_QP_formulation); see axis_planner_qp.hpp.
#include "imacatch/qp/axis_planner_qp.hpp"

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

// H = e_{T-1} e_{T-1}ᵀ + rho DᵀD (D: first differences with v_{-1} eliminated).
template <class MH>
void fill_H(MH&& H, int T, double rho) {
  H.setZero();
  for (int i = 0; i < T; ++i) {
    H(i, i) = (i + 1 < T ? 2.0 : 1.0) * rho;
    if (i + 1 < T) {
      H(i, i + 1) = -rho;
      H(i + 1, i) = -rho;
    }
  }
  H(T - 1, T - 1) += 1.0;
}

// Vectors and rows of the axis problem, written into blocks of the right size.
template <class MA, class V>
void fill_rest(const AxisPlannerProblem& p, MA&& A, V&& g, V&& lb, V&& ub, V&& bl, V&& bu,
               bool fill_matrix) {
  const int T = p.T;
  g.setZero();
  g(T - 1) = -p.v_target;
  g(0) += -p.rho * p.v_prev;
  lb.setConstant(-p.v_max);
  ub.setConstant(p.v_max);
  if (fill_matrix) {
    A.setZero();
    A.row(0).setConstant(p.dt);
    for (int i = 0; i < T; ++i) {
      A.row(1 + i).head(i + 1).setConstant(p.dt);
      A(1 + T + i, i) = 1.0;
      if (i > 0) A(1 + T + i, i - 1) = -1.0;
    }
  }
  bl(0) = bu(0) = p.x_target - p.x0;
  const double dv = p.dt * p.a_max;
  for (int i = 0; i < T; ++i) {
    bl(1 + i) = p.x_min - p.x0;
    bu(1 + i) = p.x_max - p.x0;
    bl(1 + T + i) = -dv + (i == 0 ? p.v_prev : 0.0);
    bu(1 + T + i) = dv + (i == 0 ? p.v_prev : 0.0);
  }
}

}  // namespace

DenseProblem axis_planner_dense_form(const AxisPlannerProblem& p) {
  DenseProblem d;
  const int T = std::max(p.T, 1);
  const int m = 1 + 2 * T;
  d.H.resize(T, T);
  d.A.resize(m, T);
  d.g.resize(T);
  d.lb.resize(T);
  d.ub.resize(T);
  d.bl.resize(m);
  d.bu.resize(m);
  AxisPlannerProblem q = p;
  q.T = T;
  fill_H(d.H, T, q.rho);
  fill_rest(q, d.A, d.g, d.lb, d.ub, d.bl, d.bu, true);
  d.constant = 0.5 * q.v_target * q.v_target + 0.5 * q.rho * q.v_prev * q.v_prev;
  return d;
}

AxisPlannerQp::AxisPlannerQp(int T_max, const DenseQpSettings& settings)
    : T_max_(T_max), qp_(T_max, 1 + 2 * T_max, settings) {
  H_.setZero(T_max, T_max);
  A_.setZero(1 + 2 * T_max, T_max);
  g_.setZero(T_max);
  lb_.setZero(T_max);
  ub_.setZero(T_max);
  bl_.setZero(1 + 2 * T_max);
  bu_.setZero(1 + 2 * T_max);
}

Status AxisPlannerQp::solve(const AxisPlannerProblem& p) noexcept {
  if (!valid(p, T_max_)) {
    return Status::invalid_input;
  }
  const int T = p.T;
  const int m = 1 + 2 * T;
  const bool new_T = T != last_T_;
  const bool new_H = new_T || p.rho != last_rho_;
  auto H = H_.topLeftCorner(T, T);
  auto A = A_.topLeftCorner(m, T);
  auto g = g_.head(T);
  auto lb = lb_.head(T);
  auto ub = ub_.head(T);
  auto bl = bl_.head(m);
  auto bu = bu_.head(m);
  if (new_H) fill_H(H, T, p.rho);
  fill_rest(p, A, g, lb, ub, bl, bu, new_T);
  last_T_ = T;
  last_rho_ = p.rho;
  constant_ = 0.5 * p.v_target * p.v_target + 0.5 * p.rho * p.v_prev * p.v_prev;
  return qp_.solve(QpView{H, g, lb, ub, A, bl, bu}, new_H);
}

}  // namespace imacatch::qp
