// imacatch qp solve FILE.json [--reps N] [--warm]: solves one QP in OSQP's dense JSON form with
// the project's solver (imacatch::qp::DenseQp) and prints status, detail, x, objective, iterations,
// refinements, KKT residuals (primal, dual, multiplier signs, duality gap), cold times per
// repetition (and the warm-start time).
#include "imacatch/error.hpp"
#include "command_registry.hpp"

#include "imacatch/qp/qp_json.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <iostream>
#include <memory>
#include <string>

namespace {

using namespace imacatch;

struct QpSolveOptions {
  std::string file;
  int reps = 1;
  bool warm = false;
};

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// Prints the result as JSON on stdout; a status other than optimal exits kExitNotSuccess (3)
// with the status and its detail on stderr, invalid data kExitBadInput (2).
void run_qp_solve(const QpSolveOptions& o) {
  const qp::OsqpProblem problem = qp::read_qp_json_file(o.file);
  const qp::OsqpSolveReport r = qp::solve_osqp(problem, o.reps, {}, o.warm);
  const bool optimal = r.status == qp::Status::optimal;
  nlohmann::json out;
  out["status"] = std::string(qp::to_string(r.status));
  out["detail"] = r.detail;
  if (r.status == qp::Status::non_convex) out["min_eigenvalue_ratio"] = r.min_eig_ratio;
  // x and objective only for a verified optimum (never a last iterate that looks like one).
  nlohmann::json x = nullptr;
  if (optimal) {
    x = nlohmann::json::array();
    for (Eigen::Index i = 0; i < r.x.size(); ++i) x.push_back(finite_or_null(r.x(i)));
  }
  out["x"] = x;
  out["objective"] = optimal ? finite_or_null(r.objective) : nlohmann::json(nullptr);
  out["iterations"] = r.info.iterations;
  out["refinements"] = r.info.refinements;
  out["interior_point"] = r.info.interior_point;  // the point came from the interior-point recovery
  out["ipm_iterations"] = r.info.ipm_iterations;
  out["primal_residual"] = r.info.primal_residual;
  out["dual_residual"] = r.info.dual_residual;
  out["dual_sign_residual"] = r.info.dual_sign_residual;  // -1 when the KKT check did not run
  out["duality_gap"] = r.info.duality_gap;
  out["solve_us"] = r.median_us;
  out["solve_us_per_rep"] = r.solve_us;
  out["warm_us"] = o.warm ? nlohmann::json(r.warm_us) : nlohmann::json(nullptr);
  out["reps"] = o.reps;
  std::cout << out.dump(2) << "\n";
  if (r.status == qp::Status::invalid_input) {
    throw app::CommandError("invalid QP data: " + r.detail, app::kExitBadInput);
  }
  if (!optimal) {
    throw app::CommandError("QP not solved: " + std::string(qp::to_string(r.status)) + ": " + r.detail,
                            app::kExitNotSuccess);
  }
}

void setup_qp(CLI::App& sub) {
  sub.require_subcommand(1);
  auto opts = std::make_shared<QpSolveOptions>();
  CLI::App* solve = sub.add_subcommand(
      "solve", "Solve one QP given in OSQP's dense JSON form (exit 0 only if optimal, else 3)");
  solve->add_option("file", opts->file, "QP file: {P, q, A, l, u} dense arrays")->required();
  solve->add_option("--reps", opts->reps,
                    "solve N times, each cold (no warm start, fresh factorisation); "
                    "prints every time and the median")
      ->check(CLI::Range(1, 100000));
  solve->add_flag("--warm", opts->warm,
                  "also time N warm re-solves of the same data (working set and factorisation kept)");
  solve->callback([opts] { run_qp_solve(*opts); });
}

const app::CommandRegistrar reg{"qp", "Dense QP solver: solve a QP in OSQP JSON form", &setup_qp};

}  // namespace
