// imacatch qp solve FILE.json [--reps N]: solves one QP in OSQP's dense JSON form with the
// project's solver (imacatch::qp::DenseQp) and prints status, x, objective, solve_us, iterations.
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
};

void run_qp_solve(const QpSolveOptions& o) {
  qp::OsqpProblem problem;
  try {
    problem = qp::read_qp_json_file(o.file);
  } catch (const qp::QpJsonError& e) {
    throw app::CommandError(e.what(), 2);
  }
  const qp::OsqpSolveReport r = qp::solve_osqp(problem, o.reps);
  nlohmann::json out;
  out["status"] = std::string(qp::to_string(r.status));
  // x and objective are meaningful for optimal (and, as last iterate, iteration_limit) only.
  const bool has_x = r.status == qp::Status::optimal || r.status == qp::Status::iteration_limit;
  nlohmann::json x = nullptr;
  if (has_x) {
    x = nlohmann::json::array();
    for (Eigen::Index i = 0; i < r.x.size(); ++i) {
      x.push_back(std::isfinite(r.x(i)) ? nlohmann::json(r.x(i)) : nlohmann::json(nullptr));
    }
  }
  out["x"] = x;
  out["objective"] = has_x && std::isfinite(r.objective) ? nlohmann::json(r.objective)
                                                         : nlohmann::json(nullptr);
  out["solve_us"] = r.solve_us;
  out["iterations"] = r.iterations;
  out["reps"] = o.reps;
  std::cout << out.dump(2) << "\n";
  if (r.status == qp::Status::invalid_input) throw app::CommandError("invalid QP data", 2);
}

void setup_qp(CLI::App& sub) {
  sub.require_subcommand(1);
  auto opts = std::make_shared<QpSolveOptions>();
  CLI::App* solve = sub.add_subcommand("solve", "Solve one QP given in OSQP's dense JSON form");
  solve->add_option("file", opts->file, "QP file: {P, q, A, l, u} dense arrays")->required();
  solve->add_option("--reps", opts->reps, "solve N times (cold) and report the median time")
      ->check(CLI::PositiveNumber);
  solve->callback([opts] { run_qp_solve(*opts); });
}

const app::CommandRegistrar reg{"qp", "Dense QP solver: solve a QP in OSQP JSON form", &setup_qp};

}  // namespace
