// Structured dual active-set solver of the per-axis planner QP; see axis_banded_qp.hpp.
#include "imacatch/qp/axis_banded_qp.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace imacatch::qp {
namespace {

constexpr int kBox = 0, kVel = 1, kAcc = 2;
constexpr int kMaxWidth = 24;         // profile width bound of one KKT row
constexpr double kDependent = 1e-12;  // relative pivot below which a row counts as dependent
constexpr double kInf = std::numeric_limits<double>::infinity();

bool bounded(double v) { return std::isfinite(v) && std::abs(v) < kInfinity; }

}  // namespace

AxisBandedQp::AxisBandedQp(int T_max, const AxisBandedSettings& settings)
    : settings_(settings), T_max_(std::max(T_max, 1)) {
  const int n = T_max_;
  const int N = 4 * n + 4;
  h0_.setZero(n);
  h1_.setZero(n);
  h2_.setZero(n);
  g_.setZero(n);
  for (std::size_t t = 0; t < 3; ++t) {
    ws_[t].assign(static_cast<std::size_t>(n + 1), 0);
    ws_saved_[t].assign(static_cast<std::size_t>(n + 1), 0);
    ws_sweep_[t].assign(static_cast<std::size_t>(n + 1), 0);
    u_[t].assign(static_cast<std::size_t>(n + 1), 0.0);
  }
  first_.assign(static_cast<std::size_t>(N), 0);
  off_.assign(static_cast<std::size_t>(N + 1), 0);
  blk_pos_.assign(static_cast<std::size_t>(n + 1), 0);
  sig_.assign(static_cast<std::size_t>(n + 1), 0);
  row_type_.assign(static_cast<std::size_t>(N), -1);
  row_j_.assign(static_cast<std::size_t>(N), 0);
  dead_.assign(static_cast<std::size_t>(N), 0);
  tmp_row_.assign(static_cast<std::size_t>(N), Row{});
  K_.setZero(N * kMaxWidth);
  L_.setZero(N * kMaxWidth);
  Dinv_.setZero(N);
  rhs_.setZero(N);
  z_.setZero(N);
  res_.setZero(N);
  tmp_.setZero(N);
  y_.setZero(n);
  yfull_.setZero(n + 1);
  v_.setZero(n);
}

void AxisBandedQp::reset_warm_start() noexcept {
  for (auto& w : ws_) std::fill(w.begin(), w.end(), std::int8_t{0});
}

void AxisBandedQp::guess_working_set(const AxisPlannerProblem& p,
                                     Eigen::Ref<const Eigen::VectorXd> v, double tol) noexcept {
  reset_warm_start();
  const int T = p.T;
  if (T < 1 || T > T_max_ || v.size() < T || !(p.dt > 0.0)) return;
  const double dv = p.dt * p.a_max;
  auto mark = [&](std::vector<std::int8_t>& ws, int j, double val, double lo, double up) {
    const auto ju = static_cast<std::size_t>(j);
    if (bounded(lo) && std::abs(val - lo) <= tol * std::max(1.0, std::abs(lo))) {
      ws[ju] = 1;
    } else if (bounded(up) && std::abs(val - up) <= tol * std::max(1.0, std::abs(up))) {
      ws[ju] = -1;
    }
  };
  double x = p.x0, prev = p.v_prev;
  for (int i = 0; i < T; ++i) {
    const int j = T - 1 - i;  // time-to-go of v_i and of the position after it
    mark(ws_[kVel], j, v[i], -p.v_max, p.v_max);
    mark(ws_[kAcc], j, v[i] - prev, -dv, dv);
    x += p.dt * v[i];
    if (i + 1 < T) mark(ws_[kBox], j, x, p.x_min, p.x_max);
    prev = v[i];
  }
}

int AxisBandedQp::working(AxisRow row, int j) const noexcept {
  if (j < 0 || j > T_max_) return 0;
  return ws_[static_cast<std::size_t>(row)][static_cast<std::size_t>(j)];
}

void AxisBandedQp::set_working(AxisRow row, int j, int side) noexcept {
  if (j < 0 || j > T_max_) return;
  ws_[static_cast<std::size_t>(row)][static_cast<std::size_t>(j)] =
      static_cast<std::int8_t>(side > 0 ? 1 : side < 0 ? -1 : 0);
}

// Constraint (type, i) in the free variables (free index k is y_{k+1}; y_0 = 0, y_T = Y).
AxisBandedQp::Row AxisBandedQp::make_row(int type, int i) const noexcept {
  Row r{};
  r.count = 0;
  r.c0 = 0.0;
  auto add = [&](int k, double c) {
    if (k == 0) return;
    if (k == T_) {
      r.c0 += c * Y_;
      return;
    }
    r.var[r.count] = k - 1;
    r.coef[r.count] = c;
    ++r.count;
  };
  if (type == kBox) {
    add(i, 1.0);
  } else if (type == kVel) {
    add(i + 1, 1.0);
    add(i, -1.0);
  } else if (i == 0) {
    add(1, 1.0);
    r.c0 -= vp_;
  } else {
    add(i + 1, 1.0);
    add(i, -2.0);
    add(i - 1, 1.0);
  }
  return r;
}

bool AxisBandedQp::bounds(int type, double& lo, double& up) const noexcept {
  if (type == kBox) {
    lo = box_lo_;
    up = box_up_;
    return has_box_;
  }
  if (type == kVel) {
    lo = -vmax_;
    up = vmax_;
    return has_vel_;
  }
  lo = -dv_;
  up = dv_;
  return has_acc_;
}

// Blocks run from the catch backwards: block b holds the free variable y_{T-1-b} and then the
// multipliers of the active rows whose earliest free variable it is, i.e. (by time-to-go)
// position b + 1, velocity b and acceleration b - 1; the last block also velocity T-1 and
// acceleration T-1, T-2 (the rows at the start). In this order a block's KKT rows depend only on
// b and on the working set of the blocks up to b, not on T, dt or the data of the tick, so the
// factor of unchanged blocks carries over from tick to tick.
int AxisBandedQp::block_of(int type, int i) const noexcept {
  const int k = type == kBox ? i - 1 : type == kVel ? std::max(i - 1, 0) : std::max(i - 2, 0);
  return nf_ - 1 - k;
}

int AxisBandedQp::natural(int type, int j) const noexcept {
  return type == kBox ? T_ - j : T_ - 1 - j;
}

unsigned AxisBandedQp::signature(int b) const noexcept {
  // The working-set flag first (the common case is inactive), the family's bounds after it.
  auto on = [&](int type, int j, bool has) {
    return j >= 0 && j <= T_max_ && ws_[static_cast<std::size_t>(type)][static_cast<std::size_t>(j)] != 0 && has;
  };
  return (on(kBox, b + 1, has_box_) ? 1u : 0u) | (on(kVel, b, has_vel_) ? 2u : 0u) |
         (on(kAcc, b - 1, has_acc_) ? 4u : 0u);
}

// Appends working-set row (type, i) at KKT row N (a no-op for rows outside the working set).
void AxisBandedQp::push_row(int type, int i, int& N) noexcept {
  const int j = T_ - 1 - i + (type == kBox ? 1 : 0);
  if (ws_[static_cast<std::size_t>(type)][static_cast<std::size_t>(j)] == 0) return;  // the common case
  double lo = 0.0, up = 0.0;
  if (!bounds(type, lo, up)) return;
  const auto r = static_cast<std::size_t>(N);
  row_type_[r] = type;
  row_j_[r] = j;
  // Profile start: the column of its variable nearest the catch.
  const Row row = make_row(type, i);
  int f = N;
  for (int t = 0; t < row.count; ++t) {
    f = std::min(f, blk_pos_[static_cast<std::size_t>(nf_ - 1 - row.var[t])]);
  }
  first_[r] = f;
  tmp_row_[r] = row;
  ++N;
}

// The KKT rows of blocks from_block..: each free variable, then the working-set rows it closes.
void AxisBandedQp::order_rows(int from_block) noexcept {
  const int nf = nf_;
  int N = blk_pos_[static_cast<std::size_t>(from_block)];
  for (int b = from_block; b < nf; ++b) {
    const int k = nf - 1 - b;  // free variable y_{k+1}
    blk_pos_[static_cast<std::size_t>(b)] = N;
    const auto r = static_cast<std::size_t>(N);
    row_type_[r] = -1;
    row_j_[r] = b;
    first_[r] = blk_pos_[static_cast<std::size_t>(std::max(b - 2, 0))];
    ++N;
    push_row(kBox, k + 1, N);
    push_row(kVel, k + 1, N);
    if (k + 2 <= T_ - 1) push_row(kAcc, k + 2, N);
    if (k == 0) {
      push_row(kVel, 0, N);
      push_row(kAcc, 0, N);
      if (T_ - 1 >= 1) push_row(kAcc, 1, N);
    }
    sig_[static_cast<std::size_t>(b)] = signature(b);
  }
  blk_pos_[static_cast<std::size_t>(nf)] = N;
  N_ = N;
  fact_nf_ = nf;
  blk_pos_[static_cast<std::size_t>(nf)] = N;
  N_ = N;
  fact_nf_ = nf;
}

// The entries of the KKT matrix [H C'; C 0] of rows r_start.. (lower triangle, profile storage);
// false if a row is wider than the storage allows.
bool AxisBandedQp::fill_kkt(int r_start) noexcept {
  const int nf = nf_, N = N_;
  int total = off_[static_cast<std::size_t>(r_start)];
  for (int r = r_start; r < N; ++r) {
    const auto ru = static_cast<std::size_t>(r);
    const int f = first_[ru];
    if (r - f + 1 > kMaxWidth) {
      fact_nf_ = 0;
      return false;
    }
    off_[ru] = total;
    double* Kr = K_.data() + total;
    std::fill(Kr, Kr + (r - f + 1), 0.0);
    if (row_type_[ru] < 0) {
      const int b = row_j_[ru];
      const int k = nf - 1 - b;
      Kr[r - f] = h0_[k];
      if (b >= 1) Kr[blk_pos_[static_cast<std::size_t>(b - 1)] - f] = h1_[k];
      if (b >= 2) Kr[blk_pos_[static_cast<std::size_t>(b - 2)] - f] = h2_[k];
    } else {
      const Row& row = tmp_row_[ru];
      for (int t = 0; t < row.count; ++t) {
        Kr[blk_pos_[static_cast<std::size_t>(nf - 1 - row.var[t])] - f] += row.coef[t];
      }
    }
    total += r - f + 1;
  }
  off_[static_cast<std::size_t>(N)] = total;
  return true;
}

// LDL' without pivoting (Crout, row-wise over the profile): every leading block is the KKT
// matrix of a subset of rows over the variables they touch, nonsingular while the working set
// is independent. A multiplier row whose pivot collapses is dependent on the rows before it:
// in the warm start it leaves the working set (its column is dropped), later it is an error.
bool AxisBandedQp::factor_rows(int r_start) noexcept {
  const int nf = nf_, N = N_;
  const int total = off_[static_cast<std::size_t>(N)];
  std::copy(K_.data() + off_[static_cast<std::size_t>(r_start)], K_.data() + total,
            L_.data() + off_[static_cast<std::size_t>(r_start)]);
  for (int r = r_start; r < N; ++r) {
    const auto ru = static_cast<std::size_t>(r);
    const int f = first_[ru];
    double* Lr = L_.data() + off_[ru];
    for (int c = f; c < r; ++c) {
      const auto cu = static_cast<std::size_t>(c);
      if (dead_[cu]) {
        tmp_[c] = 0.0;
        Lr[c - f] = 0.0;
        continue;
      }
      const int fc = first_[cu];
      const double* Lc = L_.data() + off_[cu];
      double sum = Lr[c - f];
      for (int k = std::max(f, fc); k < c; ++k) sum -= tmp_[k] * Lc[k - fc];
      tmp_[c] = sum;
      Lr[c - f] = sum * Dinv_[c];
    }
    double d = Lr[r - f];
    double big = std::abs(d);
    for (int k = f; k < r; ++k) {
      const double t = tmp_[k] * Lr[k - f];
      d -= t;
      big = std::max(big, std::abs(t));
    }
    Lr[r - f] = 1.0;
    dead_[ru] = 0;
    bool ok = std::isfinite(d);
    if (ok && row_type_[ru] < 0) {
      ok = d > 1e-13 * big;  // a variable pivot must stay positive
    } else if (ok && !(d < -kDependent * big)) {
      if (!allow_drop_) {
        ok = false;
      } else {
        dead_[ru] = 1;
        ws_[static_cast<std::size_t>(row_type_[ru])][static_cast<std::size_t>(row_j_[ru])] = 0;
        Dinv_[r] = 0.0;
        continue;
      }
    }
    if (!ok) {
      // Keep the blocks before this row's block valid for reuse, drop the rest.
      int b = 0;
      while (b < nf && blk_pos_[static_cast<std::size_t>(b + 1)] <= r) ++b;
      fact_nf_ = b;
      return false;
    }
    Dinv_[r] = 1.0 / d;
  }
  return true;
}

// Rebuilds the KKT rows of blocks from_block.. and factorises them; the rows of earlier blocks
// and their factor are unchanged (LDL' is computed row by row in order).
bool AxisBandedQp::refactor(int from_block) noexcept {
  from_block = std::clamp(from_block, 0, nf_);
  if (from_block >= nf_) return true;
  const int r_start = blk_pos_[static_cast<std::size_t>(from_block)];
  order_rows(from_block);
  if (!fill_kkt(r_start)) return false;
  return factor_rows(r_start);
}

void AxisBandedQp::kkt_solve(Eigen::VectorXd& xv, int start) const noexcept {
  const int N = N_;
  double* x = xv.data();
  const double* L = L_.data();
  const int* first = first_.data();
  const int* off = off_.data();
  for (int r = start; r < N; ++r) {  // L z = b (b = 0 before start; two partial sums)
    const int f = first[r];
    const double* Lr = L + off[r] - f;
    double s0 = x[r], s1 = 0.0;
    int c = f;
    for (; c + 1 < r; c += 2) {
      s0 -= Lr[c] * x[c];
      s1 -= Lr[c + 1] * x[c + 1];
    }
    if (c < r) s0 -= Lr[c] * x[c];
    x[r] = s0 + s1;
  }
  const double* Dinv = Dinv_.data();
  for (int r = 0; r < N; ++r) x[r] *= Dinv[r];  // 0 on dropped rows
  for (int r = N - 1; r >= 0; --r) {  // L' x = D^-1 z
    const int f = first[r];
    const double* Lr = L + off[r] - f;
    const double xr = x[r];
    for (int c = f; c < r; ++c) x[c] -= Lr[c] * xr;
  }
}

// Equality QP of the working set through its KKT system with one step of iterative refinement:
// y_ = its minimiser, u_ = its multipliers (>= 0 = the right sign). from_current: the current
// (y_, u_) is the first solution (after Goldfarb-Idnani steps), so only the refinement is done.
bool AxisBandedQp::solve_eqp(bool from_current, bool refine) noexcept {
  const int N = N_;
  for (int r = 0; r < N; ++r) {
    const auto ru = static_cast<std::size_t>(r);
    const int type = row_type_[ru];
    if (type < 0) {
      const int k = nf_ - 1 - row_j_[ru];
      rhs_[r] = -g_[k];
      z_[r] = y_[k];
      continue;
    }
    const auto j = static_cast<std::size_t>(row_j_[ru]);
    const int side = ws_[static_cast<std::size_t>(type)][j];
    if (dead_[ru] || side == 0) {
      rhs_[r] = 0.0;
      z_[r] = 0.0;
      continue;
    }
    double lo = 0.0, up = 0.0;
    bounds(type, lo, up);
    rhs_[r] = (side > 0 ? lo : up) - make_row(type, natural(type, row_j_[ru])).c0;
    z_[r] = -side * u_[static_cast<std::size_t>(type)][j];
  }
  if (!from_current) {
    z_.head(N) = rhs_.head(N);
    kkt_solve(z_);
  }
  if (refine) refine_step();
  for (int r = 0; r < N; ++r) {
    const auto ru = static_cast<std::size_t>(r);
    if (!std::isfinite(z_[r])) return false;
    const int type = row_type_[ru];
    if (type < 0) {
      y_[nf_ - 1 - row_j_[ru]] = z_[r];
    } else if (!dead_[ru]) {
      const auto j = static_cast<std::size_t>(row_j_[ru]);
      u_[static_cast<std::size_t>(type)][j] = -ws_[static_cast<std::size_t>(type)][j] * z_[r];
    }
  }
  return true;
}

// One step of iterative refinement of z_ against the unfactorised K and rhs_.
void AxisBandedQp::refine_step() noexcept {
  const int N = N_;
  res_.head(N) = rhs_.head(N);
  for (int r = 0; r < N; ++r) {
    const auto ru = static_cast<std::size_t>(r);
    if (dead_[ru]) continue;
    const int f = first_[ru];
    const double* Kr = K_.data() + off_[ru];
    double acc = Kr[r - f] * z_[r];
    const double zr = z_[r];
    for (int c = f; c < r; ++c) {
      acc += Kr[c - f] * z_[c];
      res_[c] -= Kr[c - f] * zr;
    }
    res_[r] -= acc;
  }
  for (int r = 0; r < N; ++r) {
    if (dead_[static_cast<std::size_t>(r)]) res_[r] = 0.0;
  }
  kkt_solve(res_);
  z_.head(N) += res_.head(N);
}

// Calls visit(type, i, side, distance) for every inactive row violated beyond feas_tol (relative
// to its bound): side +1 below its lower bound, -1 above its upper bound; distance in y.
template <class Visit>
void AxisBandedQp::for_each_violated(Visit&& visit) noexcept {
  // Full sequence y_0..y_T (y_0 = 0, y_T = Y) and whether each is free.
  double* yf = yfull_.data();
  yf[0] = 0.0;
  for (int k = 0; k < nf_; ++k) yf[k + 1] = y_[k];
  yf[T_] = Y_;
  auto free2 = [&](int m) { return m >= 1 && m <= T_ - 1 ? 1.0 : 0.0; };
  for (int type = 0; type < 3; ++type) {
    double lo = 0.0, up = 0.0;
    if (!bounds(type, lo, up)) continue;
    const double tol_lo = settings_.feas_tol * std::max(1.0, std::abs(lo));
    const double tol_up = settings_.feas_tol * std::max(1.0, std::abs(up));
    const std::int8_t* ws = ws_[static_cast<std::size_t>(type)].data();
    for (int i = type == kBox ? 1 : 0; i < T_; ++i) {
      const int j = type == kBox ? T_ - i : T_ - 1 - i;
      if (ws[j] != 0) continue;
      double val = 0.0;
      if (type == kBox) {
        val = yf[i];
      } else if (type == kVel) {
        val = yf[i + 1] - yf[i];
      } else {
        val = i == 0 ? yf[1] - vp_ : yf[i + 1] - 2.0 * yf[i] + yf[i - 1];
      }
      double viol = 0.0;
      int side = 0;
      if (lo - val > tol_lo) {
        viol = lo - val;
        side = 1;
      } else if (val - up > tol_up) {
        viol = val - up;
        side = -1;
      } else {
        continue;
      }
      // Distance: divide by the norm of the row's free coefficients.
      double nn = 1.0;
      if (type == kVel) {
        nn = free2(i + 1) + free2(i);
      } else if (type == kAcc) {
        nn = i == 0 ? 1.0 : free2(i + 1) + 4.0 * free2(i) + free2(i - 1);
      }
      visit(type, i, side, viol / std::sqrt(nn));
    }
  }
}

// The inactive row violated most (distance in y beyond feas_tol relative to its bound).
bool AxisBandedQp::most_violated(int& type_out, int& i_out, int& side_out) noexcept {
  double worst = 0.0;
  bool found = false;
  for_each_violated([&](int type, int i, int side, double dist) {
    if (dist > worst) {
      worst = dist;
      type_out = type;
      i_out = i;
      side_out = side;
      found = true;
    }
  });
  return found;
}

// Validates p and sets the problem's scalars (T, the free variables, the active rows' bounds).
Status AxisBandedQp::load_problem(const AxisPlannerProblem& p) noexcept {
  const double vals[] = {p.dt, p.x0, p.v_prev, p.x_target, p.v_target, p.rho};
  for (double v : vals) {
    if (!std::isfinite(v)) return Status::invalid_input;
  }
  if (std::isnan(p.x_min) || std::isnan(p.x_max) || std::isnan(p.v_max) || std::isnan(p.a_max) ||
      p.T < 1 || p.T > T_max_ || p.dt <= 0.0 || p.rho <= 0.0) {
    return Status::invalid_input;
  }
  T_ = p.T;
  nf_ = p.T - 1;
  Y_ = (p.x_target - p.x0) / p.dt;
  vp_ = p.v_prev;
  has_box_ = bounded(p.x_min) || bounded(p.x_max);
  box_lo_ = bounded(p.x_min) ? (p.x_min - p.x0) / p.dt : -kInf;
  box_up_ = bounded(p.x_max) ? (p.x_max - p.x0) / p.dt : kInf;
  has_vel_ = bounded(p.v_max);
  vmax_ = p.v_max;
  has_acc_ = bounded(p.a_max);
  dv_ = p.dt * p.a_max;
  if (T_ < 2 || (has_vel_ && !(vmax_ > 0.0)) || (has_acc_ && !(dv_ > 0.0)) ||
      (has_box_ && !(box_lo_ < box_up_)) || (has_box_ && !(box_lo_ <= Y_ && Y_ <= box_up_))) {
    T_ = 0;
    return Status::not_solved;
  }
  return Status::optimal;
}

// The cost in the free variables (three bands of H, g); returns trace(H).
// Cost: rho/2 sum_i (acceleration row i)^2 + 1/2 (last velocity row - v_o)^2.
double AxisBandedQp::build_cost(const AxisPlannerProblem& p) noexcept {
  const int nf = nf_;
  h0_.head(nf).setZero();
  h1_.head(nf).setZero();
  h2_.head(nf).setZero();
  g_.head(nf).setZero();
  auto add_term = [&](const Row& r, double w, double b) {
    for (int a = 0; a < r.count; ++a) {
      const int va = r.var[a];
      h0_[va] += w * r.coef[a] * r.coef[a];
      g_[va] += w * b * r.coef[a];
      for (int c = a + 1; c < r.count; ++c) {
        const int vc = r.var[c];
        const double h = w * r.coef[a] * r.coef[c];
        if (std::abs(va - vc) == 1) {
          h1_[std::min(va, vc)] += h;
        } else {
          h2_[std::min(va, vc)] += h;
        }
      }
    }
  };
  for (int i = 0; i < T_; ++i) {
    const Row r = make_row(kAcc, i);
    add_term(r, p.rho, r.c0);
  }
  {
    const Row r = make_row(kVel, T_ - 1);
    add_term(r, 1.0, r.c0 - p.v_target);
  }
  double htrace = 0.0;
  for (int k = 0; k < nf; ++k) htrace += h0_[k];
  return htrace;
}

// The working-set rows whose multiplier has the wrong sign (below -dtol).
int AxisBandedQp::wrong_sign_rows(double dtol) const noexcept {
  int n = 0;
  for (int r = 0; r < N_; ++r) {
    const auto ru = static_cast<std::size_t>(r);
    const int type = row_type_[ru];
    if (type >= 0 && !dead_[ru] &&
        u_[static_cast<std::size_t>(type)][static_cast<std::size_t>(row_j_[ru])] < -dtol) {
      ++n;
    }
  }
  return n;
}

// Every working-set row whose multiplier has the wrong sign (below -dtol) leaves; returns the first
// block whose rows changed (nf_ if none).
int AxisBandedQp::drop_wrong_sign_rows(double dtol) noexcept {
  int first = nf_;
  for (int r = 0; r < N_; ++r) {
    const auto ru = static_cast<std::size_t>(r);
    const int type = row_type_[ru];
    if (type < 0 || dead_[ru]) continue;
    const auto j = static_cast<std::size_t>(row_j_[ru]);
    if (u_[static_cast<std::size_t>(type)][j] < -dtol) {
      ws_[static_cast<std::size_t>(type)][j] = 0;
      first = std::min(first, block_of(type, natural(type, row_j_[ru])));
    }
  }
  return first;
}

// 1. Warm start: the equality QP of the previous working set (dependent rows skipped; the
// factor of the blocks whose rows did not change is reused), then drop the rows whose
// multiplier has the wrong sign until none has: the minimiser on the remaining set is dual
// feasible, a valid start of the dual method.
Status AxisBandedQp::warm_start(const AxisPlannerProblem& p, double dtol, int& iters) noexcept {
  const int nf = nf_;
  allow_drop_ = true;
  int from = p.rho == fact_rho_ ? std::min(nf - 1, fact_nf_ - 1) : 0;
  from = std::max(from, 0);
  for (int b = 0; b < from; ++b) {
    if (signature(b) != sig_[static_cast<std::size_t>(b)]) {
      from = b;
      break;
    }
  }
  fact_rho_ = p.rho;
  if (!refactor(from) || !solve_eqp(false, false)) return Status::iteration_limit;
  for (;;) {
    const int first_drop = drop_wrong_sign_rows(dtol);
    if (first_drop == nf) break;
    if (++iters > settings_.max_iter) return Status::iteration_limit;
    if (!refactor(first_drop) || !solve_eqp(false, false)) return Status::iteration_limit;
  }
  allow_drop_ = false;
  return Status::optimal;
}

// The rows a sweep adds: every violated velocity and acceleration row (ramps and plateaus are
// runs of them), but of each run of consecutive violated position rows only the most violated one
// (a smooth path touches the box at a point; the whole run would over-constrain it and the sweeps
// would oscillate). apply: put them in the working set and lower first to the first block
// touched. Returns their number.
int AxisBandedQp::sweep_additions(bool apply, int& first) noexcept {
  int count = 0, run_end = -2, run_side = 0, best_i = -1;
  double best = 0.0;
  auto add = [&](int type, int i, int side) {
    ++count;
    if (!apply) return;
    const auto j = static_cast<std::size_t>(type == kBox ? T_ - i : T_ - 1 - i);
    ws_[static_cast<std::size_t>(type)][j] = static_cast<std::int8_t>(side);
    u_[static_cast<std::size_t>(type)][j] = 0.0;
    first = std::min(first, block_of(type, i));
  };
  auto close_run = [&] {
    if (best_i >= 0) add(kBox, best_i, run_side);
    best_i = -1;
  };
  for_each_violated([&](int type, int i, int side, double dist) {
    if (type != kBox) {
      add(type, i, side);
      return;
    }
    if (i != run_end + 1 || side != run_side) close_run();
    run_end = i;
    run_side = side;
    if (best_i < 0 || dist > best) {
      best_i = i;
      best = dist;
    }
  });
  close_run();
  return count;
}

// 1b. Primal-dual active-set sweeps (after every warm start: carried-over, guessed or empty): every
// violated row joins the working set and every wrong-sign row leaves it at once, and the equality
// QP is solved again, while more than one row would change (up to kActiveSetSweeps times). Where
// Goldfarb-Idnani adds one row per working-set solve, a sweep settles a whole acceleration ramp.
// A sweep whose working set turns out dependent is undone. The warm start's drop loop then makes
// the start dual feasible again for step 2, which certifies the result.
// solves: the working-set solves it made (its own budget; step 2 keeps max_iter).
Status AxisBandedQp::active_set_sweeps(const AxisPlannerProblem& p, double dtol, int& solves) noexcept {
  constexpr int kActiveSetSweeps = 8;
  int last_changes = std::numeric_limits<int>::max();
  for (int sweep = 0; sweep < kActiveSetSweeps; ++sweep) {
    int changes = wrong_sign_rows(dtol);
    int unused = nf_;
    changes += sweep_additions(false, unused);
    // Few changes, or no progress (the sweeps' one-in-one-out tail): step 2 finishes.
    if (changes <= 2 || changes >= last_changes) break;
    last_changes = changes;
    ++solves;
    for (std::size_t t = 0; t < 3; ++t) {
      std::copy(ws_[t].begin(), ws_[t].begin() + T_ + 1, ws_sweep_[t].begin());
    }
    int first = drop_wrong_sign_rows(dtol);
    sweep_additions(true, first);
    allow_drop_ = true;
    const bool ok = refactor(first) && solve_eqp(false, false);
    allow_drop_ = false;
    if (!ok) {
      for (std::size_t t = 0; t < 3; ++t) {
        std::copy(ws_sweep_[t].begin(), ws_sweep_[t].begin() + T_ + 1, ws_[t].begin());
      }
      break;
    }
  }
  if (solves == 0) return Status::optimal;  // no sweep: the warm start's solution stands
  return warm_start(p, dtol, solves);
}

// 2. Goldfarb-Idnani iterations on the banded KKT system: add the most violated row with the
// dual step, dropping blocking rows; each change refactorises from its block on.
// The warm start's solution is refined once no row is violated (and scanned again); after
// Goldfarb-Idnani steps the polish below refines instead.
Status AxisBandedQp::dual_iterations(double dtol, double htrace, int& iters, bool& changed) noexcept {
  bool refined = false;
  changed = false;
  for (;;) {
    int pt = -1, pi = 0, pside = 0;
    if (!most_violated(pt, pi, pside)) {
      if (changed || refined) break;
      if (!solve_eqp(true)) return Status::iteration_limit;
      refined = true;
      if (wrong_sign_rows(dtol) > 0) return Status::iteration_limit;  // round-off flipped a sign: DenseQp
      continue;
    }
    changed = true;
    const Status s = add_row(pt, pi, pside, htrace, iters);
    if (s != Status::optimal) return s;
  }
  return Status::optimal;
}

// One Goldfarb-Idnani step sequence: row (pt, pi) on side pside enters the working set, with the
// dual step and every blocking row that leaves on the way.
Status AxisBandedQp::add_row(int pt, int pi, int pside, double htrace, int& iters) noexcept {
  const int nf = nf_;
  const Row np = make_row(pt, pi);
  double lo = 0.0, up = 0.0;
  bounds(pt, lo, up);
  const double b = pside > 0 ? lo - np.c0 : -(up - np.c0);  // n'y >= b with n = side * c
  double nn = 0.0;
  for (int t = 0; t < np.count; ++t) nn += np.coef[t] * np.coef[t];
  auto slack = [&] {
    double v = 0.0;
    for (int t = 0; t < np.count; ++t) v += pside * np.coef[t] * y_[np.var[t]];
    return v - b;
  };
  auto pos_of_var = [&](int k) { return blk_pos_[static_cast<std::size_t>(nf - 1 - k)]; };
  double sl = slack();
  double u_plus = 0.0;
  int dirty = nf;
  for (;;) {
    if (dirty < nf && !refactor(dirty)) return Status::iteration_limit;
    dirty = nf;
    // Direction: [H C'; C 0] [z; w] = [n_p; 0]; the multipliers change by side_i w_i.
    const int N = N_;
    z_.head(N).setZero();
    int start = N;
    for (int t = 0; t < np.count; ++t) {
      z_[pos_of_var(np.var[t])] = pside * np.coef[t];
      start = std::min(start, pos_of_var(np.var[t]));
    }
    kkt_solve(z_, start);
    double zz = 0.0;
    for (int t = 0; t < np.count; ++t) zz += pside * np.coef[t] * z_[pos_of_var(np.var[t])];
    double rmax = 0.0;
    for (int r = 0; r < N; ++r) {
      const auto ru = static_cast<std::size_t>(r);
      if (row_type_[ru] >= 0 && !dead_[ru]) rmax = std::max(rmax, std::abs(z_[r]));
    }
    double t1 = kInf;
    int l = -1;
    for (int r = 0; r < N; ++r) {
      const auto ru = static_cast<std::size_t>(r);
      const int type = row_type_[ru];
      if (type < 0 || dead_[ru]) continue;
      const auto j = static_cast<std::size_t>(row_j_[ru]);
      const double rr = ws_[static_cast<std::size_t>(type)][j] * z_[r];
      if (rr > 1e-14 * rmax) {
        const double ratio = u_[static_cast<std::size_t>(type)][j] / rr;
        if (ratio < t1) {
          t1 = ratio;
          l = r;
        }
      }
    }
    const double t2 = zz > 1e-12 * nn / htrace ? -sl / zz : kInf;
    if (l < 0 && !std::isfinite(t2)) return Status::infeasible;
    if (++iters > settings_.max_iter) return Status::iteration_limit;
    const double t = std::min(t1, t2);
    for (int r = 0; r < N; ++r) {
      const auto ru = static_cast<std::size_t>(r);
      const int type = row_type_[ru];
      if (type < 0) {
        if (std::isfinite(t2)) y_[nf - 1 - row_j_[ru]] += t * z_[r];
      } else if (!dead_[ru]) {
        const auto j = static_cast<std::size_t>(row_j_[ru]);
        u_[static_cast<std::size_t>(type)][j] -= t * ws_[static_cast<std::size_t>(type)][j] * z_[r];
      }
    }
    u_plus += t;
    if (std::isfinite(t2) && t2 <= t1) {  // full step: p joins the working set
      const auto j = static_cast<std::size_t>(pt == kBox ? T_ - pi : T_ - 1 - pi);
      ws_[static_cast<std::size_t>(pt)][j] = static_cast<std::int8_t>(pside);
      u_[static_cast<std::size_t>(pt)][j] = u_plus;
      if (!refactor(block_of(pt, pi))) return Status::iteration_limit;
      break;
    }
    // Partial (or pure dual) step: the blocking row l leaves.
    const auto lu = static_cast<std::size_t>(l);
    const int lt = row_type_[lu];
    ws_[static_cast<std::size_t>(lt)][static_cast<std::size_t>(row_j_[lu])] = 0;
    dirty = block_of(lt, natural(lt, row_j_[lu]));
    sl = slack();
  }
  return Status::optimal;
}

// 3. Polish on the final working set and certify the KKT conditions.
Status AxisBandedQp::polish(double dtol) noexcept {
  if (!solve_eqp(true)) return Status::iteration_limit;
  int pt = -1, pi = 0, pside = 0;
  if (most_violated(pt, pi, pside) || wrong_sign_rows(dtol) > 0) return Status::iteration_limit;
  return Status::optimal;
}

// The velocities of the solution and the planner's cost.
double AxisBandedQp::store_solution(const AxisPlannerProblem& p) noexcept {
  double prev_y = 0.0, prev_v = p.v_prev, cost = 0.0;
  for (int i = 0; i < T_; ++i) {
    const double yi = i + 1 < T_ ? y_[i] : Y_;
    v_[i] = yi - prev_y;
    cost += 0.5 * p.rho * (v_[i] - prev_v) * (v_[i] - prev_v);
    prev_y = yi;
    prev_v = v_[i];
  }
  cost += 0.5 * (prev_v - p.v_target) * (prev_v - p.v_target);
  return cost;
}

Status AxisBandedQp::solve(const AxisPlannerProblem& p) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  info_ = Info{};
  auto done = [&](Status s) {
    info_.status = s;
    info_.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return s;
  };
  Status s = load_problem(p);
  if (s != Status::optimal) return done(s);
  const double htrace = build_cost(p);
  const double dtol = settings_.dual_tol * std::max({1.0, std::abs(p.v_target), std::abs(p.v_prev)});
  for (std::size_t t = 0; t < 3; ++t) {  // the warm start to restore if this solve fails
    std::copy(ws_[t].begin(), ws_[t].begin() + T_ + 1, ws_saved_[t].begin());
  }
  int iters = 0;
  bool changed = false;
  s = warm_start(p, dtol, iters);
  int sweep_solves = 0;
  // The sweeps also follow a warm start: when the structure of the optimum moves (a ramp
  // lengthens, a touch point shifts), one sweep settles what Goldfarb-Idnani would change one row
  // per working-set solve (17-28 changes on the thrower's mid-flight re-plans); an unchanged
  // structure costs one scan.
  if (s == Status::optimal) s = active_set_sweeps(p, dtol, sweep_solves);
  if (s == Status::optimal) s = dual_iterations(dtol, htrace, iters, changed);
  if (s == Status::optimal && changed) s = polish(dtol);
  if (s != Status::optimal) {
    for (std::size_t t = 0; t < 3; ++t) {
      std::copy(ws_saved_[t].begin(), ws_saved_[t].begin() + T_ + 1, ws_[t].begin());
    }
    info_.iterations = iters + sweep_solves;
    T_ = 0;
    return done(s);
  }
  info_.iterations = iters + sweep_solves + 1;
  info_.objective = store_solution(p);
  return done(Status::optimal);
}

}  // namespace imacatch::qp
