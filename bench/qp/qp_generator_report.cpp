// Generator report for DenseQp (issue 21): solves the hard problem classes of
// tests/qp/qp_generators.hpp at sizes up to the Maros-Meszaros range and prints, per class, the
// status counts, worst objective error against the constructed optimum, worst KKT residual,
// iterations (active-set changes), refinement rounds and solve times.
//   qp_generator_report [problems_per_size=10] [max_n=300] [seed=1] [eps_min] [eps_start] [scaling=1]
// QP_ONLY=class, class:n or class:n:k (comma-separated list) solves only those problems (the same
// problems as in the full run: every problem is still generated).
#include "imacatch/qp/dense_qp.hpp"
#include "qp_generators.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

namespace {

using namespace imacatch::qp;
using test::HardClass;

struct ClassStats {
  int problems = 0;
  std::map<std::string, int> status;
  double worst_obj = 0.0, worst_kkt = 0.0, worst_ms = 0.0;
  int max_iters = 0, max_refine = 0;
  double max_iters_per_n = 0.0;
};

Status expected(HardClass c) {
  if (c == HardClass::nearly_indefinite) return Status::non_convex;
  if (c == HardClass::unbounded) return Status::unbounded;
  return Status::optimal;
}

// Whether problem key "class:n:k" is selected by QP_ONLY, a comma-separated list of keys or key
// prefixes ending at a ':' (e.g. "low_rank,tiny_curvature:400").
bool selected(const std::string& key) {
  const char* only = std::getenv("QP_ONLY");
  if (only == nullptr) return true;
  const std::string list(only);
  for (std::size_t start = 0; start <= list.size();) {
    const std::size_t end = std::min(list.find(',', start), list.size());
    const std::string want = list.substr(start, end - start);
    if (key == want || key.rfind(want + ":", 0) == 0) return true;
    start = end + 1;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  const int per_size = argc > 1 ? std::atoi(argv[1]) : 10;
  const int max_n = argc > 2 ? std::atoi(argv[2]) : 300;
  const unsigned seed = argc > 3 ? static_cast<unsigned>(std::atoi(argv[3])) : 1u;
  DenseQpSettings settings;
  settings.verify_always = true;  // residuals for every problem
  if (argc > 4) settings.eps_min = std::atof(argv[4]);
  if (argc > 5) settings.eps_start = std::atof(argv[5]);
  if (argc > 6) settings.scaling = std::atoi(argv[6]) != 0;
  const std::vector<int> sizes{10, 30, 60, 100, 150, 200, 300, 400};
  const HardClass classes[] = {HardClass::degenerate_lp, HardClass::low_rank,
                               HardClass::ill_conditioned, HardClass::nearly_indefinite,
                               HardClass::unbounded, HardClass::tiny_curvature,
                               HardClass::equal_cost_lp, HardClass::badly_scaled,
                               HardClass::near_parallel, HardClass::equality_heavy,
                               HardClass::free_bound_rows, HardClass::mm_mixed};
  std::mt19937 rng(seed);
  int wrong = 0;
  std::printf("%-18s %5s %-44s %9s %9s %7s %6s %7s %8s\n", "class", "count", "statuses",
              "obj_err", "kkt", "iters", "refine", "it/10n", "max_ms");
  for (HardClass c : classes) {
    ClassStats s;
    for (int n : sizes) {
      if (n > max_n) continue;
      for (int k = 0; k < per_size; ++k) {
        const test::Problem p = test::hard_problem(rng, c, n);
        if (!selected(std::string(to_string(c)) + ":" + std::to_string(n) + ":" + std::to_string(k))) {
          continue;
        }
        DenseQp qp;
        qp.settings() = settings;
        test::load(qp, p);
        const Status st = qp.solve();
        const Info& info = qp.info();
        ++s.problems;
        ++s.status[std::string(to_string(st))];
        s.max_iters = std::max(s.max_iters, info.iterations);
        s.max_refine = std::max(s.max_refine, info.refinements);
        s.max_iters_per_n = std::max(s.max_iters_per_n, info.iterations / (10.0 * n));
        s.worst_ms = std::max(s.worst_ms, 1e3 * info.solve_time_s);
        if (st != expected(c)) {
          ++wrong;
          std::printf("  %s n=%d m=%d #%d: %s after %d iterations, %d refinements, %d polish "
                      "attempts (residuals primal %.1e dual %.1e, proximal weight %.0e)\n",
                      to_string(c), n, p.m(), k, std::string(to_string(st)).c_str(),
                      info.iterations, info.refinements, info.polish_attempts,
                      info.primal_residual, info.dual_residual, info.prox_weight);
        }
        if (st == Status::optimal && expected(c) == Status::optimal) {
          const double err = std::abs(info.objective - p.f_star) / std::max(1.0, std::abs(p.f_star));
          const double kkt = test::kkt_error(p, qp.x(), qp.y_bounds(), qp.y_rows()).max();
          s.worst_obj = std::max(s.worst_obj, err);
          s.worst_kkt = std::max(s.worst_kkt, kkt);
          if (err > 1e-8) {
            ++wrong;
            std::printf("  %s n=%d m=%d #%d: objective error %.2e\n", to_string(c), n, p.m(), k, err);
          }
        }
      }
    }
    std::string statuses;
    for (const auto& [name, count] : s.status) statuses += name + ":" + std::to_string(count) + " ";
    std::printf("%-18s %5d %-44s %9.1e %9.1e %7d %6d %7.2f %8.1f\n", to_string(c), s.problems,
                statuses.c_str(), s.worst_obj, s.worst_kkt, s.max_iters, s.max_refine,
                s.max_iters_per_n, s.worst_ms);
  }
  std::printf("problems with a wrong status or objective: %d\n", wrong);
  return wrong == 0 ? 0 : 1;
}
