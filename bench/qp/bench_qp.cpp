// Benchmarks of the qp block: the controller's 3-level HQP (7 DoF, 21 limit rows), planner-shaped
// dense QPs (one axis T = 100, six axes stacked), and the structured 6-axis planner at T = 60.
// Per-solve times are recorded; counters report median / p99 / max in microseconds.
#include "imacatch/qp/axis_planner_qp.hpp"
#include "imacatch/qp/dense_qp.hpp"
#include "imacatch/qp/hqp.hpp"

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using namespace imacatch::qp;
using Clock = std::chrono::steady_clock;

struct Timings {
  std::vector<double> us;
  Timings() { us.reserve(1 << 20); }
  void report(benchmark::State& state) {
    if (us.empty()) return;
    std::sort(us.begin(), us.end());
    state.counters["median_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
    state.counters["max_us"] = us.back();
  }
};

template <class F>
double timed(F&& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

// Franka Panda geometric Jacobian (modified DH, flange), for Jacobian-like data.
Eigen::Matrix<double, 6, 7> panda_jacobian(const Eigen::Matrix<double, 7, 1>& q) {
  const std::array<double, 8> a{0, 0, 0, 0.0825, -0.0825, 0, 0.088, 0};
  const std::array<double, 8> d{0.333, 0, 0.316, 0, 0.384, 0, 0, 0.107};
  const double h = M_PI / 2;
  const std::array<double, 8> alpha{0, -h, h, h, -h, h, h, 0};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  std::array<Eigen::Vector3d, 7> z, p;
  for (int i = 0; i < 8; ++i) {
    const double th = i < 7 ? q(i) : 0.0;
    Eigen::Isometry3d Ti = Eigen::Isometry3d::Identity();
    Ti.rotate(Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX()));
    Ti.translate(Eigen::Vector3d(a[i], 0, 0));
    Ti.rotate(Eigen::AngleAxisd(th, Eigen::Vector3d::UnitZ()));
    Ti.translate(Eigen::Vector3d(0, 0, d[i]));
    T = T * Ti;
    if (i < 7) {
      z[i] = T.linear().col(2);
      p[i] = T.translation();
    }
  }
  Eigen::Matrix<double, 6, 7> J;
  for (int i = 0; i < 7; ++i) {
    J.col(i).head<3>() = z[i].cross(T.translation() - p[i]);
    J.col(i).tail<3>() = z[i];
  }
  return J;
}

// CLIK > DIM > regularisation, 7 variables, 21 rows: joint position / velocity / acceleration
// limits on qdot (dt = 1 ms). Warm started tick to tick along a slowly moving reference.
void BM_Hqp7Dof3Levels(benchmark::State& state) {
  using Vec7 = Eigen::Matrix<double, 7, 1>;
  const double dt = 1e-3;
  Vec7 q;
  q << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  Vec7 q_min, q_max, v_max, a_max;
  q_min << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973;
  q_max << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973;
  v_max << 2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61;
  a_max << 15, 7.5, 10, 12.5, 15, 20, 20;
  Vec7 qd_prev = Vec7::Zero();

  HierarchicalQp stack(7, 21);
  for (int b = 0; b < 3; ++b) stack.C().middleRows(7 * b, 7).setIdentity();
  Eigen::Matrix<double, 6, 1> xdot_d = Eigen::Matrix<double, 6, 1>::Zero();
  stack.add_level("clik").task(panda_jacobian(q), xdot_d);
  stack.add_level("dim").task(Eigen::RowVectorXd::Zero(7), Eigen::VectorXd::Zero(1));
  stack.add_level("regularisation").regularisation(1.0);
  stack.setup();
  HqpLevel& clik = stack.level(0);
  HqpLevel& dim = stack.level(1);
  Timings t;
  long tick = 0;
  for (auto _ : state) {
    const double time = dt * static_cast<double>(tick++ % 20000);
    const double w = 2.0 * M_PI * 0.5;
    xdot_d << 0.15 * std::sin(w * time), 0.1 * std::cos(w * time), -0.3 * std::sin(0.5 * w * time),
        0.2 * std::sin(w * time), 0.0, 0.1 * std::cos(w * time);
    clik.A() = panda_jacobian(q);
    clik.b() = xdot_d;
    for (int i = 0; i < 7; ++i) dim.A()(0, i) = std::sin(q(i) + 0.3 * i);  // DIM-like gradient row
    dim.b()(0) = 0.0;
    stack.cl().segment<7>(0) = (q_min - q) / dt;
    stack.cu().segment<7>(0) = (q_max - q) / dt;
    stack.cl().segment<7>(7) = -v_max;
    stack.cu().segment<7>(7) = v_max;
    stack.cl().segment<7>(14) = qd_prev - dt * a_max;
    stack.cu().segment<7>(14) = qd_prev + dt * a_max;
    Status s = Status::not_solved;
    const double us = timed([&] { s = stack.solve(); });
    t.us.push_back(us);
    state.SetIterationTime(us * 1e-6);
    if (s != Status::optimal) {
      std::fprintf(stderr, "tick %ld level %d status %s\n", tick, stack.info().failed_level,
                   std::string(to_string(s)).c_str());
      state.SkipWithError("HQP not optimal");
      break;
    }
    qd_prev = stack.x();
    q += dt * qd_prev;
    if (tick % 20000 == 0) q << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  }
  t.report(state);
}
BENCHMARK(BM_Hqp7Dof3Levels)->UseManualTime()->Unit(benchmark::kMicrosecond);

AxisPlannerProblem drop_axis(int T, int axis) {
  // 1-D drop along z (basket 0.47 m -> catch at 0.35 m meeting a ball at -2.5 m/s), other axes:
  // small corrections; angular axes use the angular limits of DESIGN.md.
  AxisPlannerProblem p;
  p.T = T;
  p.dt = 0.01;
  const bool angular = axis >= 3;
  p.v_max = angular ? 2.5 : 1.0;
  p.a_max = angular ? 25.0 : 6.0;
  p.x_min = angular ? -1.0 : -0.8;
  p.x_max = angular ? 1.0 : 0.8;
  p.rho = 1e-3;
  if (axis == 2) {
    p.x0 = 0.47;
    p.x_target = 0.35;
    p.v_target = -2.5;
    p.x_min = 0.2;
  } else {
    p.x0 = 0.02 * axis;
    p.x_target = p.x0 + 0.03;
    p.v_target = 0.1;
  }
  return p;
}

DenseProblem stacked_dense(int T, int axes) {
  DenseProblem out;
  const int n = axes * T;
  const int m1 = 1 + 2 * T;
  out.H.setZero(n, n);
  out.A.setZero(axes * m1, n);
  out.g.resize(n);
  out.lb.resize(n);
  out.ub.resize(n);
  out.bl.resize(axes * m1);
  out.bu.resize(axes * m1);
  for (int a = 0; a < axes; ++a) {
    const DenseProblem d = axis_planner_dense_form(drop_axis(T, a));
    out.H.block(a * T, a * T, T, T) = d.H;
    out.A.block(a * m1, a * T, m1, T) = d.A;
    out.g.segment(a * T, T) = d.g;
    out.lb.segment(a * T, T) = d.lb;
    out.ub.segment(a * T, T) = d.ub;
    out.bl.segment(a * m1, m1) = d.bl;
    out.bu.segment(a * m1, m1) = d.bu;
  }
  return out;
}

// scaling: DenseQp's Ruiz equilibration (off: as the planner axes solve it, AxisPlannerQp).
void dense_bench(benchmark::State& state, int T, int axes, bool warm, bool scaling = false) {
  const DenseProblem d = stacked_dense(T, axes);
  DenseQp qp(static_cast<int>(d.H.rows()), static_cast<int>(d.A.rows()));
  qp.settings().scaling = scaling;
  qp.H() = d.H;
  qp.g() = d.g;
  qp.lb() = d.lb;
  qp.ub() = d.ub;
  qp.A() = d.A;
  qp.bl() = d.bl;
  qp.bu() = d.bu;
  Timings t;
  long it = 0;
  for (auto _ : state) {
    if (!warm) {
      qp.H();  // marks the factorisation stale: full cold solve incl. Cholesky
      qp.reset_warm_start();
    } else {  // receding estimate: the catch position moves a little between solves
      const double dx = 1e-4 * static_cast<double>(it++ % 10);
      for (int a = 0; a < axes; ++a) qp.bl()(a * (1 + 2 * T)) = qp.bu()(a * (1 + 2 * T)) = d.bl(a * (1 + 2 * T)) + dx;
    }
    Status s = Status::not_solved;
    const double us = timed([&] { s = qp.solve(); });
    t.us.push_back(us);
    state.SetIterationTime(us * 1e-6);
    if (s != Status::optimal) {
      state.SkipWithError("dense QP not optimal");
      break;
    }
  }
  state.counters["iterations"] = qp.info().iterations;
  state.counters["polish_attempts"] = qp.info().polish_attempts;
  state.counters["scaling_passes"] = qp.info().scaling_passes;
  state.counters["refinements"] = qp.info().refinements;
  state.counters["unscaled_retry"] = qp.info().unscaled_retry ? 1 : 0;
  t.report(state);
}

void BM_DenseQp100(benchmark::State& state) { dense_bench(state, 100, 1, false); }
void BM_DenseQp600(benchmark::State& state) { dense_bench(state, 100, 6, false); }
void BM_DenseQp100Warm(benchmark::State& state) { dense_bench(state, 100, 1, true); }
void BM_DenseQp600Warm(benchmark::State& state) { dense_bench(state, 100, 6, true); }
void BM_DenseQp100Scaled(benchmark::State& state) { dense_bench(state, 100, 1, false, true); }
void BM_DenseQp100ScaledWarm(benchmark::State& state) { dense_bench(state, 100, 1, true, true); }
BENCHMARK(BM_DenseQp100)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DenseQp100Scaled)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DenseQp100ScaledWarm)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DenseQp600)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DenseQp100Warm)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DenseQp600Warm)->UseManualTime()->Unit(benchmark::kMicrosecond);

// The whole 6-axis planner solve at T = 60 with AxisPlannerQp: receding-horizon ticks (the catch
// estimate moves, T shrinks by one every 10 ticks, warm started); Cold: no warm start, T = 60.
// Dense: AxisPlannerQp restricted to its DenseQp path (the reference), for comparison with the
// default structured path (AxisBandedQp).
void planner_bench(benchmark::State& state, bool cold, bool dense = false) {
  std::array<AxisPlannerQp, 6> axes{AxisPlannerQp(100), AxisPlannerQp(100), AxisPlannerQp(100),
                                    AxisPlannerQp(100), AxisPlannerQp(100), AxisPlannerQp(100)};
  for (auto& a : axes) a.set_structured(!dense);
  Timings t;
  long it = 0;
  for (auto _ : state) {
    const int k = static_cast<int>(it++ % 100);
    Status s = Status::optimal;
    const double us = timed([&] {
      for (int a = 0; a < 6; ++a) {
        AxisPlannerProblem p = drop_axis(cold ? 60 : 60 - k / 10, a);
        p.x_target += 1e-4 * (k % 10);
        if (cold) axes[static_cast<std::size_t>(a)].reset_warm_start();
        const Status sa = axes[static_cast<std::size_t>(a)].solve(p);
        if (sa != Status::optimal) s = sa;
      }
    });
    t.us.push_back(us);
    state.SetIterationTime(us * 1e-6);
    if (s != Status::optimal) {
      state.SkipWithError("planner QP not optimal");
      break;
    }
  }
  t.report(state);
}
void BM_PlannerQpStructured(benchmark::State& state) { planner_bench(state, false); }
void BM_PlannerQpStructuredCold(benchmark::State& state) { planner_bench(state, true); }
void BM_PlannerQpDense(benchmark::State& state) { planner_bench(state, false, true); }
void BM_PlannerQpDenseCold(benchmark::State& state) { planner_bench(state, true, true); }
BENCHMARK(BM_PlannerQpStructured)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlannerQpStructuredCold)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlannerQpDense)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlannerQpDenseCold)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace
