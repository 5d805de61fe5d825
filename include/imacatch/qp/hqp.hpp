#pragma once
// Strict-priority hierarchical QP ("stack of tasks"): lexicographic least squares
//
//   level k:  min_x |A_k x - b_k|^2 (+ |w_k|^2 for inequality tasks lo_k <= C_k x - w_k <= hi_k)
//             s.t. lb <= x <= ub, cl <= C x <= cu                  (shared by all levels)
//                  optimality of every level j < k
//
// Method (Kanoun et al. 2011 / Escande et al. 2014, "frozen residuals"): the optimal set of a
// least-squares level over a polyhedron is {x : A_j x = A_j x_j*} (the optimal A_j x is unique), and
// of an inequality level {x : lo_j + w_j* <= C_j x <= hi_j + w_j*} (the optimal slack is unique).
// So every lower level is solved as one dense QP (DenseQp) with those rows appended as equality /
// inequality constraints: exact, no weights. Chosen over a null-space reparametrisation because
// it keeps the shared bounds as cheap bounds and reuses one solver (a null-space variant was not
// implemented, so not measured). Level QPs are only semidefinite (A_kᵀA_k); DenseQp's proximal
// refinement makes them exact. Each level's QP keeps its own working set between ticks (warm
// start per level). Take references to levels (level(k)) after the last add_level().
//
// Usage (sizes fixed at construction of the stack, data updated in place every tick):
//   HierarchicalQp stack(7, 21);                 // 7 variables, 21 shared rows
//   stack.C() = limits_rows; ...
//   stack.add_level("clik").task(J, xdot_err);   // eq:..., 6 rows
//   stack.add_level("dim").task(grad_dim, rhs);  // 1 row
//   stack.add_level("regularisation").regularisation(1.0);
//   stack.setup();                               // allocates every level's QP
//   ... per tick: stack.level(0).A() = J; stack.level(0).b() = e; stack.solve(); stack.x();
#include "imacatch/qp/dense_qp.hpp"

#include <Eigen/Core>

#include <string>
#include <string_view>
#include <vector>

namespace imacatch::qp {

class HierarchicalQp;

class HqpLevel {
public:
  explicit HqpLevel(std::string name, int n) : name_(std::move(name)), n_(n) {}

  // Setup-time builders (allocate; append rows). Chainable.
  HqpLevel& task(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b);
  HqpLevel& inequality(const Eigen::Ref<const Eigen::MatrixXd>& C,
                       const Eigen::Ref<const Eigen::VectorXd>& lo,
                       const Eigen::Ref<const Eigen::VectorXd>& hi);
  HqpLevel& regularisation(double weight = 1.0);                     // task(weight*I, 0)
  HqpLevel& regularisation(const Eigen::Ref<const Eigen::VectorXd>& weights);  // diag(weights)

  // Per-tick data (write in place; sizes are fixed by the builders).
  Eigen::MatrixXd& A() { return A_; }
  Eigen::VectorXd& b() { return b_; }
  Eigen::MatrixXd& C() { return C_; }
  Eigen::VectorXd& lo() { return lo_; }
  Eigen::VectorXd& hi() { return hi_; }
  const std::string& name() const { return name_; }
  int equality_rows() const { return static_cast<int>(A_.rows()); }
  int inequality_rows() const { return static_cast<int>(C_.rows()); }

  // After solve(): this level's optimal task residual A x_k* - b and slack w_k* (both unique).
  const Eigen::VectorXd& residual() const { return residual_; }
  const Eigen::VectorXd& slack() const { return slack_; }
  const Info& info() const { return qp_.info(); }
  const DenseQp& qp() const { return qp_; }  // this level's QP as last solved (for dumps)

private:
  friend class HierarchicalQp;
  std::string name_;
  int n_;
  Eigen::MatrixXd A_{0, n_}, C_{0, n_};
  Eigen::VectorXd b_, lo_, hi_;
  Eigen::VectorXd residual_, slack_, frozen_;  // frozen_ = A x_k* (equality rows)
  DenseQp qp_;
  int frozen_rows_ = 0;  // rows of higher levels appended to this level's QP
};

struct HqpInfo {
  Status status = Status::not_solved;
  int failed_level = -1;
  int iterations = 0;
  double solve_time_s = 0.0;
};

// Level QP settings used by default: a smaller proximal weight than DenseQp's default (the level
// QPs are well scaled least-squares problems), which saves one refinement round per level.
inline DenseQpSettings hqp_settings() {
  DenseQpSettings s;
  s.eps_reg = 1e-7;
  // No Ruiz scaling: the task rows change every tick, so each solve would re-equilibrate
  // (BM_Hqp7Dof3Levels median 7.5 us off, 15.3 us on; the level QPs are well scaled).
  s.scaling = false;
  return s;
}

class HierarchicalQp {
public:
  explicit HierarchicalQp(int n, int m_shared = 0, const DenseQpSettings& settings = hqp_settings());

  // Shared constraints: lb <= x <= ub, cl <= C x <= cu (default: unbounded, C = 0).
  Eigen::VectorXd& lb() { return lb_; }
  Eigen::VectorXd& ub() { return ub_; }
  Eigen::MatrixXd& C() { return C_; }
  Eigen::VectorXd& cl() { return cl_; }
  Eigen::VectorXd& cu() { return cu_; }

  HqpLevel& add_level(std::string name);  // setup time; highest priority first
  HqpLevel& level(int k) { return levels_[static_cast<std::size_t>(k)]; }
  HqpLevel* level(std::string_view name);
  int levels() const { return static_cast<int>(levels_.size()); }

  void setup();             // allocates every level's QP; call after the last builder
  Status solve() noexcept;  // no allocation, no throw, no logging

  Eigen::Ref<const Eigen::VectorXd> x() const { return x_; }
  const HqpInfo& info() const { return info_; }
  void reset_warm_start() noexcept;

private:
  void fill_level(int k) noexcept;

  int n_, m_;
  DenseQpSettings settings_;
  Eigen::VectorXd lb_, ub_, cl_, cu_, x_;
  Eigen::MatrixXd C_;
  std::vector<HqpLevel> levels_;
  bool ready_ = false;
  HqpInfo info_{};
};

}  // namespace imacatch::qp
