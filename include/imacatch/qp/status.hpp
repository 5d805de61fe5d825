#pragma once
// Result codes and per-solve information shared by the QP solvers of imacatch::qp.
#include <string_view>

namespace imacatch::qp {

// Values with |v| >= kInfinity (or non-finite +-inf) are treated as "no bound".
inline constexpr double kInfinity = 1e20;

enum class Status {
  optimal,          // KKT conditions hold to the solver tolerances
  infeasible,       // the constraints admit no point (primal infeasible)
  iteration_limit,  // Settings::max_iter (or max_refine) reached; x is the last iterate
  non_convex,       // H has a negative eigenvalue larger than the regularisation
  unbounded,        // a certified ray d: H d = 0, d in the constraints' recession cone, g·d < 0
  ill_conditioned,  // the solve ended but the KKT residuals of x fail the tolerances
  invalid_input,    // NaN in the data, lb > ub, bl > bu, or sizes above capacity
  not_solved,       // no solve() yet
};

constexpr std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::optimal: return "optimal";
    case Status::infeasible: return "infeasible";
    case Status::iteration_limit: return "iteration_limit";
    case Status::non_convex: return "non_convex";
    case Status::unbounded: return "unbounded";
    case Status::ill_conditioned: return "ill_conditioned";
    case Status::invalid_input: return "invalid_input";
    case Status::not_solved: return "not_solved";
  }
  return "unknown";
}

struct Info {
  Status status = Status::not_solved;
  int iterations = 0;       // active-set changes (adds + drops), summed over refinement rounds
  int refinements = 0;      // proximal refinement rounds (0 when H is positive definite)
  bool regularized = false; // H was only semidefinite: the proximal term eps*I was used
  bool polished = false;    // x, y from the exact solve on the final working set (DenseQp)
  int polish_attempts = 0;  // exact working-set solves tried (DenseQp)
  int restarts = 0;         // fresh factorisations after a failed regularised solve (DenseQp)
  bool scaled = false;      // solved on the Ruiz-equilibrated problem (DenseQp; residuals unscaled)
  int scaling_passes = 0;   // Ruiz passes of that scaling (0 when reused or not scaled)
  bool interior_point = false;  // x, y from the interior-point recovery (DenseQp)
  int ipm_iterations = 0;       // its steps (0: not run)
  bool unscaled_retry = false;  // the scaled solve gave no verified verdict: solved again unscaled
  double prox_weight = 0.0; // final proximal weight eps relative to max(1, max diag H) (0: not regularised)
  double primal_residual = -1.0;  // final KKT check (DenseQp): worst violation, relative (-1: not run)
  double dual_residual = -1.0;    // final KKT check: |H x + g + Nᵀ y|_inf relative to its terms
  double dual_sign_residual = -1.0;  // ... multipliers on sides without bound (kkt_check.hpp)
  double duality_gap = -1.0;      // ... |f - d| / max(1, |f|, |d|) (kkt_check.hpp)
  double objective = 0.0;   // 1/2 x'Hx + g'x with the original H
  double solve_time_s = 0.0;
};

}  // namespace imacatch::qp
