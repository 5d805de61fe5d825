// `imacatch qp solve` end to end (issue 15 item 8, issue 21): exit 0 only for optimal, exit 3 with
// the status for unbounded / infeasible / non_convex / ill_conditioned problems (x not printed),
// --reps N prints one cold time per repetition, --warm the warm-start time. Truths in closed form.
#include "cli_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <string>

namespace imacatch::test {
namespace {

struct QpCli {
  int code;
  nlohmann::json out;
};

// Writes the QP text to a file, runs `imacatch qp solve FILE extra` (stdout only) and parses it.
QpCli solve(const std::string& name, const std::string& qp_json, const std::string& extra = "") {
  const auto dir = clean_dir("qp_cli_" + name);
  const auto file = dir / (name + ".json");
  std::ofstream(file) << qp_json;
  const CliRun r = cli("qp solve " + file.string() + " " + extra, false);
  return {r.code, nlohmann::json::parse(r.out)};
}

constexpr int kExitNotSuccess = 3;

TEST(qpCli, OptimalExitsZeroWithColdTimesPerRep) {
  // min 1/2|x|^2 - x1 - x2  s.t. x1 + x2 <= 1: x = (0.5, 0.5), objective -0.75.
  const QpCli r = solve("optimal", R"({"P": [[1, 0], [0, 1]], "q": [-1, -1], "A": [[1, 1]],
                                       "l": [null], "u": [1]})",
                        "--reps 4 --warm");
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(r.out["status"], "optimal");
  EXPECT_NEAR(r.out["x"][0].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(r.out["x"][1].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(r.out["objective"].get<double>(), -0.75, 1e-12);
  // The CLI always runs the certified KKT check (kkt_check.hpp): at this exact optimum (y = 0.5 on
  // the active row) the multiplier signs are right and primal and dual objectives agree.
  EXPECT_GE(r.out["dual_sign_residual"].get<double>(), 0.0);
  EXPECT_LE(r.out["dual_sign_residual"].get<double>(), 1e-12);
  EXPECT_GE(r.out["duality_gap"].get<double>(), 0.0);
  EXPECT_LE(r.out["duality_gap"].get<double>(), 1e-12);
  ASSERT_EQ(r.out["solve_us_per_rep"].size(), 4u);
  for (const auto& t : r.out["solve_us_per_rep"]) EXPECT_GT(t.get<double>(), 0.0);
  EXPECT_GT(r.out["warm_us"].get<double>(), 0.0);
}

TEST(qpCli, UnboundedExitsNotSuccess) {
  // P = diag(0, 1), q = (-1, 0), x1 + x2 >= 0: x1 -> inf decreases the objective without bound.
  const QpCli r = solve("unbounded", R"({"P": [[0, 0], [0, 1]], "q": [-1, 0], "A": [[1, 1]],
                                         "l": [0], "u": [null]})");
  EXPECT_EQ(r.code, kExitNotSuccess);
  EXPECT_EQ(r.out["status"], "unbounded");
  EXPECT_TRUE(r.out["x"].is_null());
}

TEST(qpCli, InfeasibleExitsNotSuccess) {
  const QpCli r = solve("infeasible", R"({"P": [[1]], "q": [0], "A": [[1], [1]],
                                          "l": [1, null], "u": [null, 0]})");
  EXPECT_EQ(r.code, kExitNotSuccess);
  EXPECT_EQ(r.out["status"], "infeasible");
  EXPECT_TRUE(r.out["x"].is_null());
}

TEST(qpCli, NonConvexSaysHowIndefinite) {
  const QpCli r = solve("nonconvex", R"({"P": [[2, 0], [0, -0.004]], "q": [0, 0], "A": [[1, 0]],
                                         "l": [0], "u": [1]})");
  EXPECT_EQ(r.code, kExitNotSuccess);
  EXPECT_EQ(r.out["status"], "non_convex");
  EXPECT_NEAR(r.out["min_eigenvalue_ratio"].get<double>(), -0.002, 1e-15);  // -0.004 / 2
}

TEST(qpCli, TinyCurvatureNeverAWrongOptimum) {
  // P = diag(1, 1e-12), q = (0, 1e-12): x* = (0, -1). Optimal only with that x, else exit 3.
  const QpCli r = solve("illcond", R"({"P": [[1, 0], [0, 1e-12]], "q": [0, 1e-12]})");
  const bool optimal = r.out["status"] == "optimal";
  EXPECT_EQ(r.code, optimal ? 0 : kExitNotSuccess);
  if (optimal) {
    EXPECT_NEAR(r.out["x"][1].get<double>(), -1.0, 1e-6);
  } else {
    EXPECT_EQ(r.out["status"], "ill_conditioned");
    EXPECT_TRUE(r.out["x"].is_null());
  }
}

}  // namespace
}  // namespace imacatch::test
