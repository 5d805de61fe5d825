// Goldfarb-Idnani dual active-set QP solver; see include/imacatch/qp/dense_qp.hpp.
#include "imacatch/qp/dense_qp.hpp"

#include "pivoted_cholesky.hpp"

#include "imacatch/qp/kkt_check.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Householder>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace imacatch::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double clean_lower(double v) { return (std::isfinite(v) && std::abs(v) < kInfinity) ? v : -kInf; }
double clean_upper(double v) { return (std::isfinite(v) && std::abs(v) < kInfinity) ? v : kInf; }

// Rotates columns a and b of J (length n): a <- c a + s b, b <- -s a + c b.
inline void rotate_columns(double* a, double* b, int n, double c, double s) noexcept {
  for (int i = 0; i < n; ++i) {
    const double t1 = a[i];
    const double t2 = b[i];
    a[i] = c * t1 + s * t2;
    b[i] = -s * t1 + c * t2;
  }
}

constexpr int kSmall = 24;  // sizes factorised with plain loops
// A factorised H (+ eps I) above this condition estimate is verified: below it the round-off in x,
// ~ 1e-16 cond, stays 100 times under verify_tol.
constexpr double kVerifyCond = 1e8;
// Reduced-Hessian pivots of the polish below r * this fraction of its largest diagonal count as
// zero (r = its size: the round-off of forming Zᵀ H Z in double).
constexpr double kPolishRankTol = 1e-15;
// Ratio test of the Goldfarb-Idnani step: entries of r = R^{-1} d1 below this fraction of |r|_inf
// are round-off (see satisfy).
constexpr double kRatioTol = 1e-9;
// Feasible polish: a constraint blocks the step d only if its rate n_kᵀ d is below -this times
// |n_k| |d|_2 (it is then independent of the set beyond the QR's dependency test 1e-12).
constexpr double kPolishBlockTol = 1e-10;
// sin^2 of the H^{-1}-metric angle of a row to the working set at the round-off level of d = Jᵀ n.
constexpr double kRoundOffSin2 = 1e-26;

// Givens rotation zeroing b against a: h = |(a, b)|, c = a / h, s = b / h. Scaled so that tiny
// (subnormal) entries cannot underflow to h = 0. Returns false if there is nothing to rotate.
inline bool givens(double a, double b, double& c, double& s, double& h) noexcept {
  if (b == 0.0) return false;
  const double scale = std::max(std::abs(a), std::abs(b));
  const double as = a / scale;
  const double bs = b / scale;
  const double r = std::sqrt(as * as + bs * bs);
  h = scale * r;
  c = as / r;
  s = bs / r;
  return true;
}

// X = L^{-1} for lower-triangular L (X lower, its strict upper part zeroed), by halves:
// L = [L11 0; L21 L22] gives X11 = L11^{-1}, X22 = L22^{-1}, X21 = -X22 L21 X11 (n^3 / 3 flops in
// triangular matrix products, half the time of a triangular solve against the identity at
// n = 100). W: scratch of at least n/2 x n/2 (n - n/2 rows).
void invert_lower(const Eigen::Ref<const Eigen::MatrixXd>& L, Eigen::Ref<Eigen::MatrixXd> X,
                  Eigen::Ref<Eigen::MatrixXd> W) noexcept {
  const int n = static_cast<int>(L.rows());
  if (n <= 16) {
    for (int j = 0; j < n; ++j) {
      X(j, j) = 1.0 / L(j, j);
      for (int i = j + 1; i < n; ++i) {
        double v = 0.0;
        for (int k = j; k < i; ++k) v += L(i, k) * X(k, j);
        X(i, j) = -v / L(i, i);
      }
      for (int i = 0; i < j; ++i) X(i, j) = 0.0;
    }
    return;
  }
  const int h = n / 2;
  const int r = n - h;
  invert_lower(L.topLeftCorner(h, h), X.topLeftCorner(h, h), W);
  invert_lower(L.bottomRightCorner(r, r), X.bottomRightCorner(r, r), W);
  auto T = W.topLeftCorner(r, h);
  T.noalias() = L.bottomLeftCorner(r, h) * X.topLeftCorner(h, h).triangularView<Eigen::Lower>();
  X.bottomLeftCorner(r, h).noalias() = -(X.bottomRightCorner(r, r).triangularView<Eigen::Lower>() * T);
  X.topRightCorner(h, r).setZero();
}

enum Kind : std::uint8_t { kFree = 0, kInequality = 1, kEquality = 2, kIgnored = 3 };

// A bound in scaled units: cleaned (|v| >= kInfinity is no bound), then times s > 0; NaN is kept
// for validate() to report.
double scaled_bound(double v, double s, bool lower) {
  if (std::isnan(v)) return v;
  return (lower ? clean_lower(v) : clean_upper(v)) * s;
}

// One Ruiz factor from an infinity norm: 1 / sqrt(norm), clamped to [1e-4, 1e4]; 1 for a zero norm.
double ruiz_factor(double norm) {
  if (!(norm > 0.0)) return 1.0;
  return std::clamp(1.0 / std::sqrt(norm), 1e-4, 1e4);
}

}  // namespace

DenseQp::DenseQp(int n, int m, const DenseQpSettings& settings) : settings_(settings) {
  resize(n, m);
}

void DenseQp::resize(int n, int m) {
  n = std::max(n, 0);
  m = std::max(m, 0);
  n_cap_ = n;
  m_cap_ = m;
  n_ = n;
  m_ = m;
  H_.setZero(n, n);
  A_.setZero(m, n);
  g_.setZero(n);
  lb_.setConstant(n, -kInf);
  ub_.setConstant(n, kInf);
  bl_.setConstant(m, -kInf);
  bu_.setConstant(m, kInf);
  J0_.setZero(n, n);
  J_.setZero(n, n);
  R_.setZero(n, n);
  x_.setZero(n);
  xc_.setZero(n);
  g_eff_.setZero(n);
  d_.setZero(n);
  w_.setZero(n);
  dir_.setZero(n);
  z_.setZero(n);
  tmp_.setZero(std::max(n, m));
  r_.setZero(n + 1);
  u_.setZero(n + 1);
  lo_.setZero(n + m);
  up_.setZero(n + m);
  norm_.setOnes(n + m);
  y_bounds_.setZero(n);
  y_rows_.setZero(m);
  act_k_.assign(static_cast<std::size_t>(n + 1), 0);
  act_side_.assign(static_cast<std::size_t>(n + 1), 0);
  state_.assign(static_cast<std::size_t>(n + m), Active::inactive);
  kind_.assign(static_cast<std::size_t>(n + m), kFree);
  skip_.assign(static_cast<std::size_t>(n + m), 0);
  warm_k_.assign(static_cast<std::size_t>(n + 1), 0);
  warm_side_.assign(static_cast<std::size_t>(n + 1), 0);
  // Polish workspace (last: it is written before read and left untouched until needed).
  QR_.resize(n, n);
  Z_.resize(n, n);
  HZ_.resize(n, n);
  tau_.setZero(n);
  work_.setZero(n);
  pw_.setZero(n);
  xp_.setZero(n);
  perm_.assign(static_cast<std::size_t>(n), 0);
  pe_.setZero(n);
  pd_.setZero(n);
  ps_in_.assign(static_cast<std::size_t>(n + m), 0);
  ps_k_.assign(static_cast<std::size_t>(n + 1), 0);
  ps_side_.assign(static_cast<std::size_t>(n + 1), 0);
  // Scaling workspace.
  Hs_.setZero(n, n);
  As_.setZero(m, n);
  D_.setOnes(n);
  E_.setOnes(m);
  gs_.setZero(n);
  lbs_.setZero(n);
  ubs_.setZero(n);
  bls_.setZero(m);
  bus_.setZero(m);
  norm0_.setOnes(n + m);
  xu_.setZero(n);
  hxu_.setZero(n);
  ybu_.setZero(n);
  yru_.setZero(m);
  axu_.setZero(m);
  kkt_work_.setZero(2 * n + m);
  ipm_.resize(n, m);
  ipm_norm_.setZero(m);
  scale_n_ = scale_m_ = -1;
  core_scaled_ = false;
  h_dirty_ = true;
  a_dirty_ = true;
  norm_n_ = -1;
  fact_n_ = -1;
  q_ = 0;
  n_eq_ = 0;
  reset_warm_start();
  info_ = Info{};
}

void DenseQp::reset_warm_start() noexcept {
  warm_count_ = 0;
  warm_n_ = -1;
  have_x_ = false;
}

Status DenseQp::solve() noexcept {
  Changes c;
  c.H = h_dirty_;
  c.A = a_dirty_;
  h_dirty_ = false;
  a_dirty_ = false;
  return solve(QpView{H_, g_, lb_, ub_, A_, bl_, bu_}, c);
}

Status DenseQp::validate(const QpView& p, bool h_changed, bool a_changed) noexcept {
  const auto n = p.H.rows();
  const auto m = p.A.rows();
  if (n < 1 || n > n_cap_ || m > m_cap_ || p.H.cols() != n || p.g.size() != n ||
      p.lb.size() != n || p.ub.size() != n || (m > 0 && p.A.cols() != n) || p.bl.size() != m ||
      p.bu.size() != m) {
    return Status::invalid_input;
  }
  n_ = static_cast<int>(n);
  m_ = static_cast<int>(m);
  const bool check_A = a_changed || n_ != norm_n_ || m_ != norm_m_;
  const bool check_H = h_changed;
  if ((check_H && !p.H.allFinite()) || !p.g.allFinite() ||
      (check_A && m_ > 0 && !p.A.allFinite())) {
    norm_n_ = -1;
    return Status::invalid_input;
  }
  bool zero_row_infeasible = false;
  if (check_A) {
    eq_valid_ = false;
    norm_.head(n_).setOnes();
    if (m_ > 0) norm_.segment(n_, m_) = p.A.rowwise().norm();
    norm_n_ = n_;
    norm_m_ = m_;
  }
  for (int k = 0; k < n_ + m_; ++k) {
    const double l = k < n_ ? p.lb(k) : p.bl(k - n_);
    const double u = k < n_ ? p.ub(k) : p.bu(k - n_);
    if (std::isnan(l) || std::isnan(u) || l > u) return Status::invalid_input;
    lo_[k] = clean_lower(l);
    up_[k] = clean_upper(u);
    const bool has_lo = lo_[k] > -kInf;
    const bool has_up = up_[k] < kInf;
    std::uint8_t kind = kFree;
    if (has_lo && has_up && lo_[k] == up_[k]) {
      kind = kEquality;
    } else if (has_lo || has_up) {
      kind = kInequality;
    }
    if (kind != kFree && norm_[k] == 0.0) {  // 0 in [lo, up] or nothing can help
      const double tol = settings_.feas_tol;
      if ((has_lo && lo_[k] > tol * std::max(1.0, std::abs(lo_[k]))) ||
          (has_up && up_[k] < -tol * std::max(1.0, std::abs(up_[k])))) {
        zero_row_infeasible = true;
      }
      kind = kIgnored;
    }
    if (kind_[static_cast<std::size_t>(k)] != kind) eq_valid_ = false;  // pattern changed
    kind_[static_cast<std::size_t>(k)] = kind;
  }
  return zero_row_infeasible ? Status::infeasible : Status::optimal;  // optimal = "input ok"
}

// Cholesky H + shift I = L Lᵀ (L stored in J_), then J0 = L^{-T} (invert_lower, transposed in
// place). min_pivot2: a squared pivot below it proves the matrix numerically singular (stop early).
// h_cond_ = |J0|_F^2 max diag = trace((H + shift I)^{-1}) max diag: within a factor n of the
// condition number.
bool DenseQp::cholesky_inverse(const Eigen::Ref<const Eigen::MatrixXd>& H, double shift,
                               double min_pivot2) noexcept {
  const int n = n_;
  auto L = J_.topLeftCorner(n, n);
  auto J0 = J0_.topLeftCorner(n, n);
  L = H;
  L.diagonal().array() += shift;
  const double L_diag_max = L.diagonal().maxCoeff();
  h_trace_ = std::max(L.diagonal().sum(), std::numeric_limits<double>::min());
  if (n <= kSmall) {  // plain loops: Eigen's blocked kernels cost more than the flops here
    for (int j = 0; j < n; ++j) {
      double djj = L(j, j);
      for (int k = 0; k < j; ++k) djj -= L(j, k) * L(j, k);
      if (!(djj > min_pivot2)) return false;
      const double ljj = std::sqrt(djj);
      L(j, j) = ljj;
      for (int i = j + 1; i < n; ++i) {
        double v = L(i, j);
        for (int k = 0; k < j; ++k) v -= L(i, k) * L(j, k);
        L(i, j) = v / ljj;
      }
    }
    // J0 = L^{-T} (upper triangular): column j solves Lᵀ c = e_j.
    J0.setZero();
    for (int j = 0; j < n; ++j) {
      for (int i = j; i >= 0; --i) {
        double v = i == j ? 1.0 : 0.0;
        for (int k = i + 1; k <= j; ++k) v -= L(k, i) * J0(k, j);
        J0(i, j) = v / L(i, i);
      }
    }
    h_cond_ = J0.squaredNorm() * L_diag_max;
    return true;
  }
  Eigen::Ref<Eigen::MatrixXd> Lref(L);
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(Lref);
  if (llt.info() != Eigen::Success) return false;
  invert_lower(L, J0, HZ_.topLeftCorner(n, n));  // HZ_: polish scratch, free here
  for (int j = 0; j < n; ++j) {
    for (int i = j + 1; i < n; ++i) std::swap(J0(i, j), J0(j, i));
  }
  h_cond_ = J0.squaredNorm() * L_diag_max;
  return true;
}

Status DenseQp::factorize(const QpView& p) noexcept {
  const int n = n_;
  const double max_diag = p.H.diagonal().maxCoeff();
  regularized_ = false;
  eq_valid_ = false;
  h_scale_ = std::max(1.0, max_diag);
  // |J0|_F^2 = trace(H^{-1}) is within a factor n of 1/lambda_min: a cheap condition estimate.
  const bool ok = max_diag > 0.0 && cholesky_inverse(p.H, 0.0, settings_.pd_tol * max_diag) &&
                  h_cond_ * settings_.pd_tol < 1.0;
  if (!ok) {
    // Scaled solve: the convexity rule is applied to the original H (a congruence keeps the
    // inertia, not the relative size of a slightly negative eigenvalue).
    if (orig_ != nullptr && !convex_by_rule(orig_->H)) {
      nonconvex_unscaled_ = true;
      fact_n_ = -1;
      return Status::non_convex;
    }
    eps_ = settings_.eps_reg * h_scale_;
    eps_floor_ = std::min(eps_, settings_.eps_min * h_scale_);
    if (!cholesky_inverse(p.H, eps_, 0.0)) {
      fact_n_ = -1;
      return Status::non_convex;
    }
    regularized_ = true;
  }
  fact_n_ = n;
  return Status::optimal;
}

// Adaptive proximal weight: eps <- eps / 100 (not below eps_min * scale) and H + eps I is
// factorised again; if that factorisation fails (H slightly indefinite) the old eps is restored.
// Returns false when eps cannot be reduced.
bool DenseQp::reduce_proximal_weight(const QpView& p) noexcept {
  if (eps_ <= eps_floor_) return false;
  const double old = eps_;
  eps_ = std::max(eps_floor_, 0.01 * eps_);
  eq_valid_ = false;
  fact_n_ = n_;
  if (cholesky_inverse(p.H, eps_, 0.0)) return true;
  eps_ = old;
  eps_floor_ = old;
  (void)cholesky_inverse(p.H, eps_, 0.0);  // succeeded before with this shift
  return false;
}

Status DenseQp::prefactor(const Eigen::Ref<const Eigen::MatrixXd>& H) noexcept {
  if (H.rows() < 1 || H.rows() > n_cap_ || H.cols() != H.rows() || !H.allFinite()) {
    return Status::invalid_input;
  }
  n_ = static_cast<int>(H.rows());
  core_scaled_ = false;
  const Eigen::VectorXd& none = g_;  // factorize reads only H
  return factorize(QpView{H, none.head(n_), none.head(n_), none.head(n_), A_.topRows(0).leftCols(n_),
                          bl_.head(0), bu_.head(0)});
}

double DenseQp::row_dot(const QpView& p, int k, const Eigen::VectorXd& v) const noexcept {
  if (k < n_) return v[k];
  return p.A.row(k - n_).dot(v.head(n_));
}

void DenseQp::compute_d(const QpView& p, int k, int side) noexcept {
  const int n = n_;
  const auto J = J_.topLeftCorner(n, n);
  if (k < n) {
    for (int i = 0; i < n; ++i) d_[i] = side * J(k, i);
  } else {
    const auto a = p.A.row(k - n);
    for (int i = 0; i < n; ++i) d_[i] = side * J.col(i).dot(a.transpose());
  }
}

void DenseQp::compute_step(int q) noexcept {
  const int n = n_;
  if (q < n) {
    z_.head(n).noalias() = J_.topLeftCorner(n, n).rightCols(n - q) * d_.segment(q, n - q);
  } else {
    z_.head(n).setZero();
  }
  for (int i = q - 1; i >= 0; --i) {
    double s = d_[i];
    for (int j = i + 1; j < q; ++j) s -= R_(i, j) * r_[j];
    r_[i] = s / R_(i, i);
  }
}

bool DenseQp::add_to_working_set(int k, int side) noexcept {
  const int n = n_;
  const int q = q_;
  for (int j = n - 1; j > q; --j) {
    const double a = d_[j - 1];
    const double b = d_[j];
    double c = 1.0, s = 0.0, h = 0.0;
    if (!givens(a, b, c, s, h)) continue;
    d_[j - 1] = h;
    d_[j] = 0.0;
    rotate_columns(&J_(0, j - 1), &J_(0, j), n, c, s);
  }
  if (d_[q] == 0.0) return false;
  for (int i = 0; i <= q; ++i) R_(i, q) = d_[i];
  act_k_[static_cast<std::size_t>(q)] = k;
  act_side_[static_cast<std::size_t>(q)] = side;
  ++q_;
  return true;
}

void DenseQp::drop_from_working_set(int pos) noexcept {
  const int n = n_;
  state_[static_cast<std::size_t>(act_k_[static_cast<std::size_t>(pos)])] = Active::inactive;
  for (int j = pos; j < q_ - 1; ++j) {
    for (int i = 0; i <= j + 1; ++i) R_(i, j) = R_(i, j + 1);
    act_k_[static_cast<std::size_t>(j)] = act_k_[static_cast<std::size_t>(j + 1)];
    act_side_[static_cast<std::size_t>(j)] = act_side_[static_cast<std::size_t>(j + 1)];
    u_[j] = u_[j + 1];
  }
  --q_;
  for (int j = pos; j < q_; ++j) {  // R is upper Hessenberg from column pos: restore triangular
    const double a = R_(j, j);
    const double b = R_(j + 1, j);
    double c = 1.0, s = 0.0, h = 0.0;
    if (!givens(a, b, c, s, h)) continue;
    R_(j, j) = h;
    R_(j + 1, j) = 0.0;
    for (int col = j + 1; col < q_; ++col) {
      const double t1 = R_(j, col);
      const double t2 = R_(j + 1, col);
      R_(j, col) = c * t1 + s * t2;
      R_(j + 1, col) = -s * t1 + c * t2;
    }
    rotate_columns(&J_(0, j), &J_(0, j + 1), n, c, s);
  }
}

// The starting point: the unconstrained minimum, or (reuse_equalities) the minimiser on the
// equality manifold of the previous call's equality phase.
void DenseQp::start_point(bool reuse_equalities) noexcept {
  const int n = n_;
  const int K = n + m_;
  auto J = J_.topLeftCorner(n, n);
  std::fill(skip_.begin(), skip_.begin() + K, std::uint8_t{0});
  if (!reuse_equalities) {
    eq_valid_ = false;
    J = J0_.topLeftCorner(n, n);
    // Unconstrained minimum x = -H^{-1} g = -J Jᵀ g.
    d_.head(n).noalias() = J.transpose() * g_eff_.head(n);
    x_.head(n).noalias() = -J * d_.head(n);
    q_ = 0;
    n_eq_ = 0;
    std::fill(state_.begin(), state_.begin() + K, Active::inactive);
  } else {
    // Same H and equality rows as the previous call, new g: J1 (first n_eq columns) and R's
    // leading block are still those after the equality phase, J2 spans the same space. The
    // minimiser on the equality manifold is x = J1 R^{-T} b - J2 J2ᵀ g with multipliers
    // u = R^{-1} (R^{-T} b + J1ᵀ g).
    q_ = n_eq_;
    for (int k = 0; k < K; ++k) {
      if (state_[static_cast<std::size_t>(k)] != Active::equality) {
        state_[static_cast<std::size_t>(k)] = Active::inactive;
      }
    }
    const int e = n_eq_;
    d_.head(n).noalias() = J.transpose() * g_eff_.head(n);
    for (int i = 0; i < e; ++i) {  // z = R^{-T} b
      double v = lo_[act_k_[static_cast<std::size_t>(i)]];
      for (int j = 0; j < i; ++j) v -= R_(j, i) * z_[j];
      z_[i] = v / R_(i, i);
    }
    x_.head(n).noalias() = J.leftCols(e) * z_.head(e);
    if (e < n) x_.head(n).noalias() -= J.rightCols(n - e) * d_.segment(e, n - e);
    for (int i = e - 1; i >= 0; --i) {
      double v = z_[i] + d_[i];
      for (int j = i + 1; j < e; ++j) v -= R_(i, j) * u_[j];
      u_[i] = v / R_(i, i);
    }
  }

}

// Accepted violation (distance units): relative tolerance plus the round-off a step of size
// |x|_inf leaves behind (large when H is nearly singular and x started far away).
void DenseQp::update_noise() noexcept {
  noise_ = 1e-14 * std::sqrt(static_cast<double>(n_)) * x_.head(n_).lpNorm<Eigen::Infinity>();
}

double DenseQp::feas_tol_of(int k, double b) const noexcept {
  return settings_.feas_tol * std::max(1.0, std::abs(b) / norm_[k]) + noise_;
}

// Adds constraint (k, side) with a full step onto it (used for equalities and warm starts).
// Returns false if the constraint is linearly dependent on the working set.
// near_dependent: accept any part outside the working set above the round-off of d = Jᵀ n
// (sin^2 of its H^{-1}-metric angle above kRoundOffSin2) instead of the dep_tol test.
bool DenseQp::force_add(const QpView& p, int k, int side, bool near_dependent) noexcept {
  const int n = n_;
  compute_d(p, k, side);
  compute_step(q_);
  const double zz = q_ < n ? d_.segment(q_, n - q_).squaredNorm() : 0.0;
  const double dep = near_dependent ? kRoundOffSin2 * d_.head(n).squaredNorm()
                                    : settings_.dep_tol * norm_[k] * norm_[k] / h_trace_;
  const double res = rhs(k, side) - side * row_dot(p, k, x_);
  if (zz <= dep) return false;
  const double t = res / zz;
  x_.head(n) += t * z_.head(n);
  u_.head(q_) -= t * r_.head(q_);
  u_[q_] = t;
  return add_to_working_set(k, side);
}

// 1. Equalities (never leave the working set; multipliers of any sign); infeasible if dependent
// equalities are inconsistent, with a Farkas certificate.
Status DenseQp::equality_phase(const QpView& p, bool reuse_equalities) noexcept {
  const int K = n_ + m_;
  update_noise();
  bool dependent_equalities = false;
  for (int k = 0; k < K; ++k) {
    if (kind_[static_cast<std::size_t>(k)] != kEquality) continue;
    if (reuse_equalities) {
      dependent_equalities |= state_[static_cast<std::size_t>(k)] != Active::equality;
      continue;
    }
    if (force_add(p, k, +1)) {
      state_[static_cast<std::size_t>(k)] = Active::equality;
      ++n_eq_;
    } else {
      dependent_equalities = true;
    }
  }
  if (dependent_equalities) {
    // Rows dependent on the other equalities must hold at x (after refinement on the working
    // set, so that only data inconsistency, not round-off, counts): else infeasible.
    refine_working_set(p);
    update_noise();
    for (int k = 0; k < K; ++k) {
      if (kind_[static_cast<std::size_t>(k)] != kEquality ||
          state_[static_cast<std::size_t>(k)] == Active::equality) {
        continue;
      }
      const double signed_res = lo_[k] - row_dot(p, k, x_);
      const double res = std::abs(signed_res) / norm_[k];
      const double tol = std::max(feas_tol_of(k, lo_[k]),
                                  settings_.infeas_tol * std::max(1.0, std::abs(lo_[k]) / norm_[k]));
      if (res <= tol) continue;
      // Inconsistent: infeasible if the Farkas certificate holds (as in satisfy); otherwise the row
      // is only nearly parallel to the others (e.g. a copy perturbed by 1e-7): it joins the set.
      const int side = signed_res > 0.0 ? +1 : -1;
      compute_d(p, k, side);
      compute_step(q_);
      if (farkas_certificate(p, k, side)) return Status::infeasible;  // dependent, inconsistent equalities
      round_off_decisions_ = true;  // the final KKT check decides if the row stays out
      if (!force_add(p, k, +1, true)) continue;  // dependent to round-off, uncertified
      state_[static_cast<std::size_t>(k)] = Active::equality;
      ++n_eq_;
      update_noise();
    }
  }

  eq_valid_ = true;  // J1, R's leading block now hold the equality phase for this H and A
  return Status::optimal;
}

// 2. Warm start: previous working set, then drop negative multipliers (restores dual
// feasibility: x moves to the minimiser on the reduced set).
void DenseQp::warm_start_set(const QpView& p) noexcept {
  const int n = n_;
  const int m = m_;
  const int K = n + m;
  for (int w = 0; w < warm_count_; ++w) {
    const int code = warm_k_[static_cast<std::size_t>(w)];  // bound j: j; row i: -1 - i
    const int side = warm_side_[static_cast<std::size_t>(w)];
    const int k = code >= 0 ? (code < n ? code : K) : (-1 - code < m ? n + (-1 - code) : K);
    if (k >= K || kind_[static_cast<std::size_t>(k)] != kInequality ||
        state_[static_cast<std::size_t>(k)] != Active::inactive || q_ >= n) {
      continue;
    }
    if ((side > 0 && lo_[k] == -kInf) || (side < 0 && up_[k] == kInf)) continue;
    if (force_add(p, k, side)) {
      state_[static_cast<std::size_t>(k)] = side > 0 ? Active::lower : Active::upper;
    }
  }
  for (;;) {
    int worst = -1;
    double worst_u = 0.0;
    for (int j = n_eq_; j < q_; ++j) {
      if (u_[j] < worst_u) {
        worst_u = u_[j];
        worst = j;
      }
    }
    if (worst < 0) break;
    const int k = act_k_[static_cast<std::size_t>(worst)];
    const int side = act_side_[static_cast<std::size_t>(worst)];
    drop_from_working_set(worst);
    compute_d(p, k, side);
    compute_step(q_);
    x_.head(n) -= worst_u * z_.head(n);
    u_.head(q_) += worst_u * r_.head(q_);
  }

}

// Step 1: the most violated inactive inequality (distance units); pk = -1 if none.
void DenseQp::most_violated(const QpView& p, int& pk, int& pside) noexcept {
  const int n = n_;
  const int m = m_;
  const int K = n + m;
  if (m > 0) tmp_.head(m).noalias() = p.A * x_.head(n);
  update_noise();
  pk = -1;
  pside = 0;
  double worst = 0.0;
  for (int k = 0; k < K; ++k) {
    if (kind_[static_cast<std::size_t>(k)] != kInequality ||
        state_[static_cast<std::size_t>(k)] != Active::inactive || skip_[static_cast<std::size_t>(k)]) {
      continue;
    }
    const double ax = k < n ? x_[k] : tmp_[k - n];
    if (lo_[k] > -kInf) {
      const double v = (lo_[k] - ax) / norm_[k];
      if (v > feas_tol_of(k, lo_[k]) && v > worst) {
        worst = v;
        pk = k;
        pside = +1;
      }
    }
    if (up_[k] < kInf) {
      const double v = (ax - up_[k]) / norm_[k];
      if (v > feas_tol_of(k, up_[k]) && v > worst) {
        worst = v;
        pk = k;
        pside = -1;
      }
    }
  }
}

// Step 2: move towards satisfying constraint pk (dual, partial or full steps), until it joins
// the working set, or is skipped as round-off, or the working set is refined once.
Status DenseQp::satisfy(const QpView& p, int pk, int pside, int& iters, int& refined_for) noexcept {
  const int n = n_;
  double s = pside * row_dot(p, pk, x_) - rhs(pk, pside);  // < 0
  double u_plus = 0.0;
  for (;;) {  // Step 2: move towards satisfying constraint pk.
    compute_d(p, pk, pside);
    compute_step(q_);
    const double dd = d_.head(n).squaredNorm();
    const double zz = q_ < n ? d_.segment(q_, n - q_).squaredNorm() : 0.0;
    // r = R^{-1} J1ᵀ n_pk carries round-off of about cond(R) u |r|_inf: entries below
    // kRatioTol |r|_inf are not a direction of the multiplier (a ratio u_j / r_j with such an r_j
    // blocked dual steps at 1e7 times the multiplier scale on LP-like problems).
    const double rtol = std::max(1e-14 * std::sqrt(dd), kRatioTol * r_.head(q_).lpNorm<Eigen::Infinity>());
    double t1 = kInf;
    int l = -1;
    for (int j = n_eq_; j < q_; ++j) {
      if (r_[j] > rtol) {
        // A multiplier pushed below 0 by round-off counts as 0: a negative ratio would step
        // backwards (x moves by t1 |z| away from the constraints, and the iteration diverges).
        const double ratio = std::max(u_[j], 0.0) / r_[j];
        if (ratio < t1) {
          t1 = ratio;
          l = j;
        }
      }
    }
    // Dependent: the part of n_pk outside the working set, in the H^{-1} metric, is below
    // dep_tol of |n_pk|^2 / trace(H) (then its Euclidean sin^2 to the working set is below
    // dep_tol). Not relative to |Jᵀ n_pk|^2: with H + eps I the H^{-1} metric stretches the
    // null space of H by 1/eps, and rows at a Euclidean angle of 1e-4 to the working set counted
    // as dependent (HQP level with frozen rows, eps 1e-7: a violated bound skipped, ill_conditioned).
    const double dep = settings_.dep_tol * norm_[pk] * norm_[pk] / h_trace_;
    const double t2 = zz > dep ? -s / zz : kInf;
    if (t1 == kInf && t2 == kInf) {
      // pk depends on the working set and nothing can be dropped: infeasible, unless the
      // violation was only round-off in the working-set residuals.
      if (refined_for != pk && u_plus == 0.0) {
        refine_working_set(p);
        refined_for = pk;
        break;
      }
      // Still violated after refinement: a violation within infeas_tol is round-off of
      // (nearly) redundant data (e.g. frozen rows of a higher HQP level): skip pk this solve.
      const double viol = -s / norm_[pk];
      if (u_plus == 0.0 &&
          viol <= settings_.infeas_tol * std::max(1.0, std::abs(rhs(pk, pside)) / norm_[pk])) {
        skip_[static_cast<std::size_t>(pk)] = 1;
        round_off_decisions_ = true;
        break;
      }
      // Farkas test before saying infeasible; if it fails, the dependency / sign decisions
      // were round-off: drop the constraint with the smallest ratio among any r_j > 0, or,
      // when the certificate shows pk implied by the working set (gap <= 0), skip pk.
      if (farkas_certificate(p, pk, pside)) return Status::infeasible;
      round_off_decisions_ = true;
      for (int j = n_eq_; j < q_; ++j) {
        if (r_[j] > 0.0 && u_[j] / r_[j] < t1) {
          t1 = u_[j] / r_[j];
          l = j;
        }
      }
      if (l < 0) {
        skip_[static_cast<std::size_t>(pk)] = 1;
        round_off_decisions_ = true;
        break;
      }
      t1 = std::max(0.0, t1);
    }
    ++iters;
    if (t2 == kInf) {  // pure dual step: constraint pk is dependent on the working set
      u_.head(q_) -= t1 * r_.head(q_);
      u_plus += t1;
      drop_from_working_set(l);
      if (iters >= max_iter_) return Status::iteration_limit;
      continue;
    }
    const double t = std::min(t1, t2);
    x_.head(n) += t * z_.head(n);
    u_.head(q_) -= t * r_.head(q_);
    u_plus += t;
    if (t2 <= t1) {  // full step: pk joins the working set
      u_[q_] = u_plus;
      if (add_to_working_set(pk, pside)) {
        state_[static_cast<std::size_t>(pk)] = pside > 0 ? Active::lower : Active::upper;
      }
      break;
    }
    drop_from_working_set(l);  // partial step
    s = pside * row_dot(p, pk, x_) - rhs(pk, pside);
    if (iters >= max_iter_) return Status::iteration_limit;
  }
  return Status::optimal;
}

// 3. Goldfarb-Idnani iterations: add the most violated constraint until none is.
Status DenseQp::gi_iterations(const QpView& p, int& iters) noexcept {
  int refined_for = -1;
  for (;;) {
    int pk = -1, pside = 0;
    most_violated(p, pk, pside);
    if (pk < 0) return Status::optimal;
    if (iters >= max_iter_) return Status::iteration_limit;
    if (pk != refined_for) refined_for = -1;
    const Status s = satisfy(p, pk, pside, iters, refined_for);
    if (s != Status::optimal) return s;
  }
}

// Remember the inequality part of the working set for the next (warm) solve.
void DenseQp::save_warm_start() noexcept {
  const int n = n_;
  warm_count_ = 0;
  for (int j = n_eq_; j < q_; ++j) {
    const int k = act_k_[static_cast<std::size_t>(j)];
    warm_k_[static_cast<std::size_t>(warm_count_)] = k < n ? k : -1 - (k - n);
    warm_side_[static_cast<std::size_t>(warm_count_)] = act_side_[static_cast<std::size_t>(j)];
    ++warm_count_;
  }
}

Status DenseQp::gi_solve(const QpView& p, int& iters, bool reuse_equalities) noexcept {
  std::fill(skip_.begin(), skip_.begin() + n_ + m_, std::uint8_t{0});
  start_point(reuse_equalities);
  Status s = equality_phase(p, reuse_equalities);
  if (s != Status::optimal) return s;
  warm_start_set(p);
  s = gi_iterations(p, iters);
  if (s != Status::optimal) return s;
  save_warm_start();
  return Status::optimal;
}

// Farkas certificate of the dependent violated constraint pk: multipliers lambda_pk = 1 and
// lambda_j = -r_j on the working set (r = R^{-1} J1ᵀ n_pk), inequality ones clipped at 0, as
// y = -side lambda (OSQP signs; unscaled in a scaled solve: y_row E_i, y_bound / D_j), checked
// on the original data by farkas_certified (kkt_check.hpp): sigma(y) < 0 and
// |y_b + Aᵀ y_r|_1 max(1, |x|_inf) <= cert_tol * (-sigma(y)).
bool DenseQp::farkas_certificate(const QpView& p, int pk, int pside) noexcept {
  const int n = n_;
  const int m = m_;
  const QpView& q = orig_ != nullptr ? *orig_ : p;
  ybu_.head(n).setZero();
  yru_.head(m).setZero();
  auto add = [&](int k, int side, double lambda) {
    double y = -side * lambda;
    if (orig_ != nullptr) y *= k < n ? 1.0 / D_[k] : E_[k - n];
    if (k < n) {
      ybu_[k] += y;
    } else {
      yru_[k - n] += y;
    }
  };
  add(pk, pside, 1.0);
  for (int j = 0; j < q_; ++j) {
    const double lambda = j < n_eq_ ? -r_[j] : std::max(0.0, -r_[j]);
    add(act_k_[static_cast<std::size_t>(j)], act_side_[static_cast<std::size_t>(j)], lambda);
  }
  const FarkasResiduals f = farkas_residuals(q, ybu_.head(n), yru_.head(m), kkt_work_);
  return farkas_certified(f, x_inf_unscaled(), settings_.cert_tol);
}

double DenseQp::x_inf_unscaled() const noexcept {
  if (orig_ == nullptr) return x_.head(n_).lpNorm<Eigen::Infinity>();
  return x_.head(n_).cwiseProduct(D_.head(n_)).lpNorm<Eigen::Infinity>();
}

// Iterative refinement on the working set: with residual e_j = b_j - n_jᵀ x of the active
// constraints, dx = J1 R^{-T} e is the H-norm-minimal correction (N_Wᵀ dx = e) and the
// multipliers change by R^{-1} R^{-T} e, keeping H x + g = N_W u. Removes the round-off that an
// ill-conditioned (regularised) H leaves in the active constraints.
void DenseQp::refine_working_set(const QpView& p) noexcept {
  const int n = n_;
  const int q = q_;
  if (q == 0) return;
  for (int pass = 0; pass < 2; ++pass) {
    for (int j = 0; j < q; ++j) {
      const int k = act_k_[static_cast<std::size_t>(j)];
      const int side = act_side_[static_cast<std::size_t>(j)];
      z_[j] = rhs(k, side) - side * row_dot(p, k, x_);
    }
    // w = R^{-T} e (forward substitution), x += J1 w, u += R^{-1} w.
    for (int i = 0; i < q; ++i) {
      double s = z_[i];
      for (int j = 0; j < i; ++j) s -= R_(j, i) * d_[j];
      d_[i] = s / R_(i, i);
    }
    x_.head(n).noalias() += J_.topLeftCorner(n, q) * d_.head(q);
    for (int i = q - 1; i >= 0; --i) {
      double s = d_[i];
      for (int j = i + 1; j < q; ++j) s -= R_(i, j) * r_[j];
      r_[i] = s / R_(i, i);
    }
    u_.head(q) += r_.head(q);
  }
}

// ---- Polish: the exact solve on the working set -------------------------------------------
// With a working set W (normals N = [n_j], right-hand sides b) the equality-constrained QP
//   min 1/2 x'Hx + g'x  s.t.  Nᵀ x = b
// is solved with the original H by the null-space method: N = Q [R; 0] (Householder, computed
// from the data, independent of the Givens-updated J), x = x0 + Q1 R^{-T} (b - Nᵀ x0) + Z w with
// Z = Q2 and the reduced Hessian Zᵀ H Z w = -Zᵀ (H x1 + g) factorised by pivoted Cholesky
// (directions of curvature at the round-off level keep w = 0). Multipliers: R u = Q1ᵀ (H x + g).
// Starting from the solver's working set, up to polish_steps primal active-set corrections are
// made (the most violated constraint joins W, else the most negative inequality multiplier
// leaves it). The point is accepted only as a KKT point: every constraint holds (feas_tol), the
// inequality multipliers are non-negative and |H x + g - N u|_inf is below polish_tol relative
// to its terms.

// Householder QR of N_W (n x q, the polish set) in QR_: R in the upper triangle, reflectors
// below, tau in tau_. Returns false if a column is dependent on the previous ones.
bool DenseQp::householder_qr(const QpView& p) noexcept {
  const int n = n_;
  const int q = ps_q_;
  auto QR = QR_.topLeftCorner(n, q);
  for (int j = 0; j < q; ++j) {
    const int k = ps_k_[static_cast<std::size_t>(j)];
    const double side = ps_side_[static_cast<std::size_t>(j)];
    if (k < n) {
      QR.col(j).setZero();
      QR(k, j) = side;
    } else {
      QR.col(j) = side * p.A.row(k - n).transpose();
    }
  }
  for (int j = 0; j < q; ++j) {
    double beta = 0.0;
    QR.col(j).tail(n - j).makeHouseholderInPlace(tau_[j], beta);
    QR(j, j) = beta;
    if (!(std::abs(beta) > 1e-12 * norm_[ps_k_[static_cast<std::size_t>(j)]])) return false;
    if (j + 1 < q) {
      QR.bottomRightCorner(n - j, q - j - 1)
          .applyHouseholderOnTheLeft(QR.col(j).tail(n - j - 1), tau_[j], work_.data());
    }
  }
  return true;
}

// v <- Q v, or Qᵀ v with transpose (Q = H_0 H_1 ... H_{q-1}).
void DenseQp::apply_q(Eigen::Ref<Eigen::VectorXd> v, bool transpose) noexcept {
  const int n = n_;
  const int q = ps_q_;
  for (int s = 0; s < q; ++s) {
    const int j = transpose ? s : q - 1 - s;
    v.tail(n - j).applyHouseholderOnTheLeft(QR_.col(j).segment(j + 1, n - j - 1), tau_[j],
                                            work_.data());
  }
}

// In-place pivoted Cholesky P M Pᵀ = L Lᵀ (L in the lower triangle, P in perm_); stops at the
// first pivot below kPolishRankTol * r * max diag M (curvature that Zᵀ H Z, formed in double
// with |Z| = 1, cannot resolve against round-off in |H|). Returns the rank.
int DenseQp::pivoted_cholesky(Eigen::Ref<Eigen::MatrixXd> M) noexcept {
  return detail::pivoted_cholesky<Eigen::MatrixXd>(M, perm_, kPolishRankTol);
}

double DenseQp::working_set_signature() const noexcept {
  double sig = 0.0;
  for (int j = 0; j < q_; ++j) {
    sig += (act_k_[static_cast<std::size_t>(j)] + 1.0) * (j + 1.0) * act_side_[static_cast<std::size_t>(j)];
  }
  return sig;
}

bool DenseQp::polish_attempted() const noexcept {
  return q_ == polish_q_ && working_set_signature() == polish_sig_;
}

// The minimiser xp_ of the equality-constrained QP on the polish set, from x_ (see above).
bool DenseQp::polish_point(const QpView& p, bool correction_only) noexcept {
  const int n = n_;
  const int q = ps_q_;
  const int r = n - q;
  if (!householder_qr(p)) return false;
  // x1 = x + Q1 R^{-T} e, e = b - Nᵀ x (forward substitution, then Q).
  for (int i = 0; i < q; ++i) {
    const int k = ps_k_[static_cast<std::size_t>(i)];
    const int side = ps_side_[static_cast<std::size_t>(i)];
    double v = rhs(k, side) - side * row_dot(p, k, x_);
    for (int j = 0; j < i; ++j) v -= QR_(j, i) * pw_[j];
    pw_[i] = v / QR_(i, i);
  }
  pw_.segment(q, r).setZero();
  apply_q(pw_.head(n), false);
  xp_.head(n) = x_.head(n) + pw_.head(n);
  ps_rank_ = 0;
  ps_slope_ = 0.0;
  if (r == 0 || correction_only) return true;
  // Z = Q [0; I_r], H Z, reduced Hessian M = Zᵀ H Z (in QR_'s unused columns q..n-1).
  auto Z = Z_.topLeftCorner(n, r);
  Z.setZero();
  Z.bottomRows(r).setIdentity();
  for (int j = q - 1; j >= 0; --j) {
    Z.bottomRows(n - j).applyHouseholderOnTheLeft(QR_.col(j).segment(j + 1, n - j - 1), tau_[j],
                                                   work_.data());
  }
  auto HZ = HZ_.topLeftCorner(n, r);
  HZ.noalias() = p.H * Z;
  auto M = QR_.block(0, q, r, r);
  M.noalias() = Z.transpose() * HZ;
  // c = Zᵀ (H x1 + g); M w = -c on the resolved directions (pivoted: P M Pᵀ = L Lᵀ).
  tmp_.head(n).noalias() = p.H * xp_.head(n);
  tmp_.head(n) += p.g;
  w_.head(r).noalias() = Z.transpose() * tmp_.head(n);
  const int rank = pivoted_cholesky(M);
  ps_rank_ = rank;
  for (int i = 0; i < rank; ++i) {  // L y = -P c
    double v = -w_[perm_[static_cast<std::size_t>(i)]];
    for (int j = 0; j < i; ++j) v -= M(i, j) * pw_[j];
    pw_[i] = v / M(i, i);
  }
  // Gradient left on the unresolved coordinates after minimising over the resolved ones:
  // e = (P c)_2 + L21 y (the Schur complement of those coordinates is at the round-off level).
  ps_slope_ = 0.0;
  for (int i = rank; i < r; ++i) {
    double v = w_[perm_[static_cast<std::size_t>(i)]];
    for (int j = 0; j < rank; ++j) v += M(i, j) * pw_[j];
    pe_[i] = v;
    ps_slope_ = std::max(ps_slope_, std::abs(v));
  }
  for (int i = rank - 1; i >= 0; --i) {  // Lᵀ w' = y
    double v = pw_[i];
    for (int j = i + 1; j < rank; ++j) v -= M(j, i) * pw_[j];
    pw_[i] = v / M(i, i);
  }
  dir_.head(r).setZero();
  for (int i = 0; i < rank; ++i) dir_[perm_[static_cast<std::size_t>(i)]] = pw_[i];
  xp_.head(n).noalias() += Z * dir_.head(r);
  return true;
}

// The most violated bound or row side at xp_ outside the polish set (k, side), or k = -1.
void DenseQp::polish_violated(const QpView& p, int& pk, int& pside) noexcept {
  const int n = n_;
  const int m = m_;
  const DenseQpSettings& st = settings_;
  if (m > 0) tmp_.head(m).noalias() = p.A * xp_.head(n);
  const double noise = 1e-14 * std::sqrt(static_cast<double>(n)) * xp_.head(n).lpNorm<Eigen::Infinity>();
  double worst = 0.0;
  pk = -1;
  pside = 0;
  auto consider = [&](int k, int side, double viol, double b) {
    if (viol > st.feas_tol * std::max(1.0, std::abs(b) / norm_[k]) + noise && viol > worst) {
      worst = viol;
      pk = k;
      pside = side;
    }
  };
  for (int k = 0; k < n + m; ++k) {
    const auto kind = kind_[static_cast<std::size_t>(k)];
    if (kind == kFree || kind == kIgnored || ps_in_[static_cast<std::size_t>(k)] == 2) continue;
    const double v = k < n ? xp_[k] : tmp_[k - n];
    if (lo_[k] > -kInf) consider(k, +1, (lo_[k] - v) / norm_[k], lo_[k]);
    if (up_[k] < kInf) consider(k, -1, (v - up_[k]) / norm_[k], up_[k]);
  }
}

// Multipliers of xp_ on the polish set into pw_ (R u = (Qᵀ (H x + g)).head(q)); returns the
// stationarity residual |H x + g - N u|_inf relative to max(1, |H x|_inf, |g|_inf) (not to N u:
// large multipliers cancelling each other must not hide a residual).
double DenseQp::polish_multipliers(const QpView& p) noexcept {
  const int n = n_;
  const int q = ps_q_;
  dir_.head(n).noalias() = p.H * xp_.head(n);
  double scale = std::max({1.0, dir_.head(n).lpNorm<Eigen::Infinity>(), p.g.lpNorm<Eigen::Infinity>()});
  dir_.head(n) += p.g;
  w_.head(n) = dir_.head(n);
  apply_q(w_.head(n), true);
  for (int i = q - 1; i >= 0; --i) {
    double v = w_[i];
    for (int j = i + 1; j < q; ++j) v -= QR_(i, j) * pw_[j];
    pw_[i] = v / QR_(i, i);
  }
  for (int j = 0; j < q; ++j) {
    const int k = ps_k_[static_cast<std::size_t>(j)];
    const double c = ps_side_[static_cast<std::size_t>(j)] * pw_[j];
    if (k < n) {
      dir_[k] -= c;
    } else {
      dir_.head(n) -= c * p.A.row(k - n).transpose();
    }
  }
  return dir_.head(n).lpNorm<Eigen::Infinity>() / scale;
}

bool DenseQp::polish(const QpView& p) noexcept {
  const int n = n_;
  const DenseQpSettings& st = settings_;
  polish_q_ = q_;
  polish_sig_ = working_set_signature();
  ++info_.polish_attempts;
  ps_q_ = q_;
  std::copy(act_k_.begin(), act_k_.begin() + q_, ps_k_.begin());
  std::copy(act_side_.begin(), act_side_.begin() + q_, ps_side_.begin());
  std::fill(ps_in_.begin(), ps_in_.begin() + n + m_, std::uint8_t{0});
  const int steps = st.polish_steps >= 0 ? st.polish_steps : std::max(10, n / 4);
  for (int step = 0; step <= steps; ++step) {
    if (!polish_point(p)) return false;
    int pk = -1, pside = 0;
    polish_violated(p, pk, pside);
    if (pk >= 0) {  // the most violated constraint joins the set
      if (ps_q_ >= n || step == steps) return false;
      add_to_polish_set(pk, pside);
      continue;
    }
    const double stat = polish_multipliers(p);
    if (stat > st.polish_tol) return false;
    const int worst = most_negative_multiplier();
    if (worst < 0) {
      accept_polished();
      return true;
    }
    if (step == steps) return false;
    remove_from_polish_set(worst);  // the most negative multiplier leaves the set
  }
  return false;
}

// The polished point, its set and multipliers become the solver's result (x_, u_, working set).
void DenseQp::accept_polished() noexcept {
  const int n = n_;
  for (int j = n_eq_; j < q_; ++j) {
    state_[static_cast<std::size_t>(act_k_[static_cast<std::size_t>(j)])] = Active::inactive;
  }
  for (int j = n_eq_; j < ps_q_; ++j) {
    const int k = ps_k_[static_cast<std::size_t>(j)];
    const int side = ps_side_[static_cast<std::size_t>(j)];
    state_[static_cast<std::size_t>(k)] = side > 0 ? Active::lower : Active::upper;
  }
  q_ = ps_q_;
  std::copy(ps_k_.begin(), ps_k_.begin() + q_, act_k_.begin());
  std::copy(ps_side_.begin(), ps_side_.begin() + q_, act_side_.begin());
  x_.head(n) = xp_.head(n);
  u_.head(q_) = pw_.head(q_);
  polished_ = true;
}

// ---- Feasible polish: a primal active-set method from a feasible point ----------------------
// When the polish above fails (its corrections leave the feasible set, e.g. rows parallel to
// 1e-7 whose working sets carry multipliers 1e7 times the gradient), the working-set QP is
// solved by a primal active-set method that stays feasible: from a feasible x (the last
// proximal round's point) and the solver's working set, each step goes to the minimiser on the
// set (polish_point), or, when the reduced Hessian leaves a gradient e on directions of zero
// curvature (|e|_inf above polish_tol times the stationarity scale), along the descent ray
// d = Z [-L11^{-T} L21ᵀ w2; w2], w2 = -e, of zero curvature; the ratio test stops at the first
// constraint outside the set, which joins it. At the minimiser on the set, the most negative
// inequality multiplier (below -polish_tol |u|_inf) leaves it; none: the point is a KKT point
// and accepted (the final certified check decides). A ray that no constraint blocks, a
// dependent blocking constraint or more than polish_steps_feasible steps (automatic 4 n + 20)
// stop it unsuccessfully. Cost O(n^3) per step; run at most once per solve.

// The zero-curvature descent ray on the polish set into pd_ (after polish_point).
void DenseQp::polish_ray() noexcept {
  const int n = n_;
  const int r = n - ps_q_;
  const int rank = ps_rank_;
  auto M = QR_.block(0, ps_q_, r, r);
  for (int i = rank; i < r; ++i) pe_[i] = -pe_[i];  // w2 = -e
  for (int j = rank - 1; j >= 0; --j) {  // L11ᵀ w1 = -L21ᵀ w2
    double v = 0.0;
    for (int i = rank; i < r; ++i) v -= M(i, j) * pe_[i];
    for (int i = j + 1; i < rank; ++i) v -= M(i, j) * pe_[i];
    pe_[j] = v / M(j, j);
  }
  dir_.head(r).setZero();
  for (int i = 0; i < r; ++i) dir_[perm_[static_cast<std::size_t>(i)]] = pe_[i];
  pd_.head(n).noalias() = Z_.topLeftCorner(n, r) * dir_.head(r);
}

// Ratio test along pd_ from x_: the largest step <= t_max keeping every constraint outside the
// polish set feasible; the blocking constraint in pk, pside (-1 if none).
double DenseQp::polish_ratio(const QpView& p, double t_max, int& pk, int& pside) noexcept {
  const int n = n_;
  const int m = m_;
  if (m > 0) {
    tmp_.head(m).noalias() = p.A * pd_.head(n);
    axu_.head(m).noalias() = p.A * x_.head(n);
  }
  const double dn = pd_.head(n).norm();
  double t = t_max;
  pk = -1;
  pside = 0;
  auto consider = [&](int k, int side, double slack, double rate) {
    if (!(rate < -kPolishBlockTol * norm_[k] * dn)) return;
    const double tk = std::max(slack, 0.0) / -rate;
    if (tk < t) {
      t = tk;
      pk = k;
      pside = side;
    }
  };
  for (int k = 0; k < n + m; ++k) {
    const auto kind = kind_[static_cast<std::size_t>(k)];
    if (kind != kInequality || ps_in_[static_cast<std::size_t>(k)]) continue;
    const double v = k < n ? x_[k] : axu_[k - n];
    const double rate = k < n ? pd_[k] : tmp_[k - n];
    if (lo_[k] > -kInf) consider(k, +1, v - lo_[k], rate);
    if (up_[k] < kInf) consider(k, -1, up_[k] - v, -rate);
  }
  return t;
}

// The polish-set inequality with the most negative multiplier in pw_ (below -polish_tol |u|_inf),
// or -1.
int DenseQp::most_negative_multiplier() const noexcept {
  const int q = ps_q_;
  const double u_tol = settings_.polish_tol * std::max(1.0, pw_.head(q).lpNorm<Eigen::Infinity>());
  int worst = -1;
  for (int j = n_eq_; j < q; ++j) {
    if (pw_[j] < -u_tol && (worst < 0 || pw_[j] < pw_[worst])) worst = j;
  }
  return worst;
}

void DenseQp::remove_from_polish_set(int j) noexcept {
  ps_in_[static_cast<std::size_t>(ps_k_[static_cast<std::size_t>(j)])] = 0;
  for (int i = j; i + 1 < ps_q_; ++i) {
    ps_k_[static_cast<std::size_t>(i)] = ps_k_[static_cast<std::size_t>(i + 1)];
    ps_side_[static_cast<std::size_t>(i)] = ps_side_[static_cast<std::size_t>(i + 1)];
  }
  --ps_q_;
}

void DenseQp::add_to_polish_set(int k, int side) noexcept {
  ps_k_[static_cast<std::size_t>(ps_q_)] = k;
  ps_side_[static_cast<std::size_t>(ps_q_)] = side;
  ps_in_[static_cast<std::size_t>(k)] = 1;
  ++ps_q_;
}

// The largest violation at x_ of any bound or row side, per unit row norm, relative to
// max(1, |b| / |a|).
double DenseQp::start_violation(const QpView& p) noexcept {
  const int n = n_;
  const int m = m_;
  if (m > 0) axu_.head(m).noalias() = p.A * x_.head(n);
  double worst = 0.0;
  for (int k = 0; k < n + m; ++k) {
    const auto kind = kind_[static_cast<std::size_t>(k)];
    if (kind == kFree || kind == kIgnored) continue;
    const double v = k < n ? x_[k] : axu_[k - n];
    if (lo_[k] > -kInf) worst = std::max(worst, (lo_[k] - v) / norm_[k] / std::max(1.0, std::abs(lo_[k]) / norm_[k]));
    if (up_[k] < kInf) worst = std::max(worst, (v - up_[k]) / norm_[k] / std::max(1.0, std::abs(up_[k]) / norm_[k]));
  }
  return worst;
}

bool DenseQp::feasible_polish(const QpView& p) noexcept {
  const int n = n_;
  const DenseQpSettings& st = settings_;
  feasible_polish_tried_ = true;
  ++info_.polish_attempts;
  if (start_violation(p) > st.verify_tol) return false;  // x is far from feasible: no start
  int pk = -1, pside = 0;
  ps_q_ = q_;
  std::copy(act_k_.begin(), act_k_.begin() + q_, ps_k_.begin());
  std::copy(act_side_.begin(), act_side_.begin() + q_, ps_side_.begin());
  std::fill(ps_in_.begin(), ps_in_.begin() + n + m_, std::uint8_t{0});
  for (int j = 0; j < q_; ++j) ps_in_[static_cast<std::size_t>(act_k_[static_cast<std::size_t>(j)])] = 1;
  const int steps = st.polish_steps_feasible >= 0 ? st.polish_steps_feasible : 4 * n + 20;
  // Restoration: the rows the dual iteration skipped as round-off (violated by less than
  // verify_tol) join the set one by one, x moving onto it by the minimum-norm correction.
  // A row dependent on the set (at the round-off level) stays out, marked 2.
  for (int step = 0; step < steps; ++step) {
    xp_.head(n) = x_.head(n);
    polish_violated(p, pk, pside);
    if (pk < 0 || ps_in_[static_cast<std::size_t>(pk)] == 1) break;
    if (ps_q_ >= n) return false;
    add_to_polish_set(pk, pside);
    if (polish_point(p, true)) {
      x_.head(n) = xp_.head(n);
    } else {
      --ps_q_;
      ps_in_[static_cast<std::size_t>(pk)] = 2;
    }
  }
  for (int step = 0; step < steps; ++step) {
    if (!polish_point(p)) return false;
    tmp_.head(n).noalias() = p.H * x_.head(n);
    const double scale = std::max({1.0, tmp_.head(n).lpNorm<Eigen::Infinity>(),
                                   p.g.lpNorm<Eigen::Infinity>()});
    const bool ray = ps_slope_ > st.polish_tol * scale;
    if (ray) {
      polish_ray();
    } else {
      pd_.head(n) = xp_.head(n) - x_.head(n);
    }
    const double t = polish_ratio(p, ray ? kInf : 1.0, pk, pside);
    if (pk >= 0) {  // blocked: the constraint joins the set
      if (ps_q_ >= n) return false;
      x_.head(n) += t * pd_.head(n);
      add_to_polish_set(pk, pside);
      continue;
    }
    if (ray) return false;  // a descent ray no constraint blocks (the ray test decides)
    x_.head(n) = xp_.head(n);
    polish_violated(p, pk, pside);  // a start violation within infeas_tol left over
    if (pk >= 0) {
      if (ps_q_ >= n) return false;
      add_to_polish_set(pk, pside);
      continue;
    }
    if (polish_multipliers(p) > st.verify_tol) return false;
    const int worst = most_negative_multiplier();
    if (worst < 0) {
      accept_polished();
      return true;
    }
    remove_from_polish_set(worst);
  }
  return false;
}

void DenseQp::finish(const QpView& p) noexcept {
  const int n = n_;
  const int m = m_;
  y_bounds_.head(n).setZero();
  y_rows_.head(m).setZero();
  for (int j = 0; j < q_; ++j) {
    const int k = act_k_[static_cast<std::size_t>(j)];
    const double y = -act_side_[static_cast<std::size_t>(j)] * u_[j];
    if (k < n) {
      y_bounds_[k] += y;
    } else {
      y_rows_[k - n] += y;
    }
  }
  tmp_.head(n).noalias() = p.H * x_.head(n);
  info_.objective = 0.5 * x_.head(n).dot(tmp_.head(n)) + p.g.dot(x_.head(n));
}

// Proximal-point refinement for semidefinite H (see the header): rounds of
// x_{k+1} = argmin 1/2 x'Hx + g'x + eps/2 |x - x_k|^2 over the constraints. Stops when the
// stationarity residual eps |dx|_inf of the original problem is below stat_tol * scale and the
// rounds contract (rate rho = |dx_k| / |dx_{k-1}| <= 1/2, or the geometric tail
// |dx| rho / (1 - rho) below x_tol max(1, |x|_inf), or |dx| at the round-off level
// 1e-13 cond(H + eps I) |x|). Rounds above that level contracting slower than 1/2 divide
// eps by 100 (down to eps_min); rounds that do not contract at all are tested for a ray of
// unboundedness.
Status DenseQp::proximal_solve(const QpView& p, int& iters) noexcept {
  const int n = n_;
  const DenseQpSettings& st = settings_;
  if (have_x_) {
    xc_.head(n) = x_.head(n);
  } else {
    xc_.head(n).setZero();
  }
  const double gscale = std::max(p.g.lpNorm<Eigen::Infinity>(), h_scale_);
  // Cold start of a larger problem: begin with the larger weight eps_start (rounds are easier
  // for the dual active-set method when x starts near the centre); H + eps_reg I was factorised
  // first (convexity test), so every reduction down to eps_reg succeeds.
  const double eps_start = st.eps_start * h_scale_;
  if (!have_x_ && warm_count_ == 0 && n > kSmall && eps_start > eps_) {
    eps_ = eps_start;
    eq_valid_ = false;
    fact_n_ = n;
    (void)cholesky_inverse(p.H, eps_, 0.0);  // H + eps_reg I is positive definite
  }
  double dx_prev = kInf;
  for (int round = 0; round < st.max_refine; ++round) {
    g_eff_.head(n) = p.g - eps_ * xc_.head(n);
    const Status s = gi_solve(p, iters, eq_valid_ && n_ == eq_n_ && m_ == eq_m_);
    eq_n_ = n_;
    eq_m_ = m_;
    info_.refinements = round + 1;
    if (s != Status::optimal) return s;
    dir_.head(n) = x_.head(n) - xc_.head(n);
    xc_.head(n) = x_.head(n);
    const double dx = dir_.head(n).lpNorm<Eigen::Infinity>();
    const double rho = dx_prev == kInf ? 0.0 : dx / dx_prev;
    const double xscale = std::max(1.0, x_.head(n).lpNorm<Eigen::Infinity>());
    // Steps at the round-off level of a solve with cond(H + eps I) ~ scale / eps carry no rate.
    const double noise = 1e-13 * (h_scale_ / eps_) * xscale;
    if (eps_ * dx <= st.stat_tol * gscale &&
        (rho <= 0.5 || dx <= noise || (rho < 1.0 && dx * rho / (1.0 - rho) <= st.x_tol * xscale))) {
      return Status::optimal;
    }
    if (rho >= 0.9 && unbounded_ray(p)) return Status::unbounded;
    // A stalled round: the working set may already be the optimal one; solve on it exactly.
    if (st.polish && rho > 0.5 && dx > noise) {
      if (!polish_attempted() && polish(p)) return Status::optimal;
      if (!feasible_polish_tried_ && feasible_polish(p)) return Status::optimal;
    }
    if (rho > 0.5 && dx > noise) reduce_proximal_weight(p);
    dx_prev = dx;
    if (iters >= max_iter_) return Status::iteration_limit;
  }
  // Still contracting slower than 1/2 at the smallest weight: H is too ill-conditioned for the
  // proximal recovery to resolve x (the objective may be accurate, x is not).
  return eps_ <= eps_floor_ ? Status::ill_conditioned : Status::iteration_limit;
}

// Certificate of unboundedness for the direction d = dir_ / |dir_|_inf: g·d < -cert_tol |g|_1,
// dᵀ H d max(1, |x|_inf) <= cert_tol |g·d| (f(t d) = t g·d + t^2/2 dᵀHd has no minimum within
// max(1, |x|_inf) / cert_tol) and d in the recession cone of every bound and row side within
// cert_tol * |row|. (|H d|_inf in place of dᵀ H d failed on true rays: d from a proximal round
// keeps a component of 1e-9 along curved directions, and max(1, |x|) grows along the ray.)
// Scaled solve: the test runs on the original data with d = D d~.
bool DenseQp::unbounded_ray(const QpView& ps) noexcept {
  const int n = n_;
  const int m = m_;
  const QpView& p = orig_ != nullptr ? *orig_ : ps;
  const Eigen::VectorXd& norms = orig_ != nullptr ? norm0_ : norm_;
  if (orig_ != nullptr) dir_.head(n) = dir_.head(n).cwiseProduct(D_.head(n));
  const double dn = dir_.head(n).lpNorm<Eigen::Infinity>();
  if (!(dn > 0.0)) return false;
  dir_.head(n) /= dn;
  const double tol = settings_.cert_tol;
  const double slope = p.g.dot(dir_.head(n));
  if (!(slope < -tol * p.g.lpNorm<1>())) return false;
  // Curvature along d small against the slope: the minimum along the line (if any) lies
  // beyond 1/cert_tol times the size of x.
  w_.head(n).noalias() = p.H * dir_.head(n);
  const double xscale = std::max(1.0, x_inf_unscaled());
  if (dir_.head(n).dot(w_.head(n)) * xscale > tol * -slope) return false;
  if (m > 0) tmp_.head(m).noalias() = p.A * dir_.head(n);
  for (int k = 0; k < n + m; ++k) {
    if (kind_[static_cast<std::size_t>(k)] == kFree || kind_[static_cast<std::size_t>(k)] == kIgnored) {
      continue;
    }
    const double nd = k < n ? dir_[k] : tmp_[k - n];
    if ((lo_[k] > -kInf && nd < -tol * norms[k]) || (up_[k] < kInf && nd > tol * norms[k])) {
      return false;
    }
  }
  return true;
}

// Final check of the returned point (kkt_check.hpp, on the original data): primal violation,
// stationarity, multiplier signs and the duality gap against verify_tol / gap_tol (else the
// status is ill_conditioned). Scaled solve: x, y unscaled first.
bool DenseQp::kkt_verified(const QpView& p) noexcept {
  const int n = n_;
  const int m = m_;
  KktResiduals r;
  if (orig_ == nullptr) {
    r = kkt_residuals(p, x_.head(n), y_bounds_.head(n), y_rows_.head(m), kkt_work_,
                      norm_.segment(n, m));
  } else {
    xu_.head(n) = x_.head(n).cwiseProduct(D_.head(n));
    ybu_.head(n) = y_bounds_.head(n).cwiseQuotient(D_.head(n));
    yru_.head(m) = y_rows_.head(m).cwiseProduct(E_.head(m));
    r = kkt_residuals(*orig_, xu_.head(n), ybu_.head(n), yru_.head(m), kkt_work_,
                      norm0_.segment(n, m));
  }
  info_.primal_residual = r.primal;
  info_.dual_residual = r.dual;
  info_.dual_sign_residual = r.dual_sign;
  info_.duality_gap = r.gap;
  const KktTolerances tol{settings_.verify_tol, settings_.verify_tol, settings_.gap_tol};
  return kkt_certified(r, tol);
}

// After the iterations: refinement on the working set, results, the KKT check (see the header
// for when it runs; residuals -1 when it did not) and, for an unverified x or a capped solve,
// the exact solve on its working set (polish).
Status DenseQp::conclude(const QpView& p, Status status) noexcept {
  if (status == Status::optimal && !polished_) refine_working_set(p);
  info_.prox_weight = regularized_ ? eps_ / h_scale_ : 0.0;
  finish(p);
  info_.primal_residual = info_.dual_residual = info_.dual_sign_residual = info_.duality_gap = -1.0;
  const bool check = settings_.verify_always || orig_ != nullptr || verify_retry_ ||
                     round_off_decisions_ || h_cond_ > kVerifyCond || polished_ ||
                     status != Status::optimal;
  const bool verified = check ? kkt_verified(p) : true;
  if (!verified && status == Status::optimal) status = Status::ill_conditioned;
  const bool recoverable = status == Status::ill_conditioned || status == Status::iteration_limit;
  if (recoverable && settings_.polish && !polished_ && !polish_attempted() && polish(p)) {
    finish(p);
    if (kkt_verified(p)) status = Status::optimal;
  }
  return status;
}

Status DenseQp::solve(const QpView& p, const Changes& changes) noexcept {
  const bool scaled = settings_.scaling && !changes.H_is_leading_block && p.H.rows() >= 1 &&
                      p.H.rows() <= n_cap_ && p.A.rows() <= m_cap_;
  Status status;
  if (scaled) {
    status = solve_scaled(p, changes);
  } else {
    Changes c = changes;
    if (core_scaled_) {  // the cached factorisation and row norms belong to the scaled data
      c.H = c.A = true;
      c.H_is_leading_block = false;
      core_scaled_ = false;
    }
    status = solve_core(p, c);
  }
  if (settings_.interior_point &&
      (status == Status::ill_conditioned || status == Status::iteration_limit)) {
    const auto t0 = std::chrono::steady_clock::now();
    status = interior_point_recovery(p, scaled && (info_.scaled || info_.unscaled_retry), status);
    info_.status = status;
    info_.solve_time_s +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return status;
}

// ---- Interior-point recovery (see the header) ----------------------------------------------

// The interior point's x, y (unscaled) into x_, y_bounds_, y_rows_ if they pass the certified
// KKT check on the original data.
bool DenseQp::accept_interior_point(const QpView& p, bool use_scaled) noexcept {
  const auto n = static_cast<int>(p.H.rows());
  const auto m = static_cast<int>(p.A.rows());
  xu_.head(n) = ipm_.x();
  ybu_.head(n) = ipm_.y_bounds();
  yru_.head(m) = ipm_.y_rows();
  if (use_scaled) {
    xu_.head(n) = xu_.head(n).cwiseProduct(D_.head(n));
    ybu_.head(n) = ybu_.head(n).cwiseQuotient(D_.head(n));
    yru_.head(m) = yru_.head(m).cwiseProduct(E_.head(m));
  }
  const KktResiduals r =
      kkt_residuals(p, xu_.head(n), ybu_.head(n), yru_.head(m), kkt_work_, ipm_norm_.head(m));
  const KktTolerances tol{settings_.verify_tol, settings_.verify_tol, settings_.gap_tol};
  if (!kkt_certified(r, tol)) return false;
  x_.head(n) = xu_.head(n);
  y_bounds_.head(n) = ybu_.head(n);
  y_rows_.head(m) = yru_.head(m);
  hxu_.head(n).noalias() = p.H * x_.head(n);
  info_.objective = 0.5 * x_.head(n).dot(hxu_.head(n)) + p.g.dot(x_.head(n));
  info_.primal_residual = r.primal;
  info_.dual_residual = r.dual;
  info_.dual_sign_residual = r.dual_sign;
  info_.duality_gap = r.gap;
  return true;
}

Status DenseQp::interior_point_recovery(const QpView& p, bool use_scaled, Status status) noexcept {
  const auto n = static_cast<int>(p.H.rows());
  const auto m = static_cast<int>(p.A.rows());
  const QpView s{Hs_.topLeftCorner(n, n), gs_.head(n), lbs_.head(n), ubs_.head(n),
                 As_.topLeftCorner(m, n), bls_.head(m), bus_.head(m)};
  if (m > 0) ipm_norm_.head(m) = p.A.rowwise().norm();
  // The scaled problem first (when scaling is on), then the original data.
  for (int attempt = use_scaled ? 0 : 1; attempt < 2; ++attempt) {
    const bool scaled = attempt == 0;
    const QpView& view = scaled ? s : p;
    if (ipm_.solve(view) == Status::invalid_input) return status;
    info_.ipm_iterations += ipm_.info().iterations;
    bool accepted = accept_interior_point(p, scaled);
    for (double slack_tol : {1e-9, 1e-7, 1e-5}) {  // crossover sets, tight to loose
      if (accepted) break;
      ipm_.crossover(view, slack_tol);
      accepted = accept_interior_point(p, scaled);
    }
    if (accepted) {
      info_.interior_point = true;
      return Status::optimal;
    }
  }
  return status;
}

Status DenseQp::solve_core(const QpView& p, const Changes& changes) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  info_ = Info{};
  // H is checked for NaN whenever it will be (re)factorised or the caller says it changed.
  const auto n_new = static_cast<int>(p.H.rows());
  const bool check_H = changes.H || fact_n_ < n_new ||
                       (fact_n_ != n_new && !changes.H_is_leading_block);
  Status status = validate(p, check_H, changes.A);
  if (status == Status::optimal) {
    // The working set is kept across size changes (rows / bounds are matched by index; any
    // set is a valid start, see the header); the proximal centre only for the same n.
    if (!settings_.warm_start) warm_count_ = 0;
    if (!settings_.warm_start || n_ != warm_n_) have_x_ = false;
    const bool leading_ok = changes.H_is_leading_block && fact_n_ >= n_;
    if (changes.H ? !leading_ok : fact_n_ != n_ && !leading_ok) status = factorize(p);
  } else {
    q_ = 0;
    eq_valid_ = false;
  }
  if (status == Status::optimal) {
    int iters = 0;
    round_off_decisions_ = false;
    polished_ = false;
    feasible_polish_tried_ = false;
    polish_q_ = -1;
    max_iter_ = settings_.max_iter >= 0 ? settings_.max_iter : std::max(2000, 10 * (n_ + m_));
    if (!regularized_) {
      g_eff_.head(n_) = p.g;
      status = gi_solve(p, iters, eq_valid_ && n_ == eq_n_ && m_ == eq_m_);
    } else {
      status = proximal_solve(p, iters);
    }
    eq_n_ = n_;
    eq_m_ = m_;
    info_.regularized = regularized_;
    status = conclude(p, status);
    // Recovery of a regularised solve that failed: the Givens-updated factorisation may have
    // drifted over many changes. Factorise H + eps I afresh and run the rounds once more, warm
    // started from the last working set and point, with a fresh iteration budget.
    if (regularized_ && settings_.polish &&
        (status == Status::ill_conditioned || status == Status::iteration_limit)) {
      (void)cholesky_inverse(p.H, eps_, 0.0);  // succeeded before with this weight
      eq_valid_ = false;
      have_x_ = true;
      int retry_iters = 0;
      status = conclude(p, proximal_solve(p, retry_iters));
      iters += retry_iters;
      ++info_.restarts;
    }
    info_.iterations = iters;
    info_.polished = polished_;
    if (status == Status::optimal || status == Status::iteration_limit ||
        status == Status::ill_conditioned) {
      warm_n_ = n_;
      have_x_ = true;
    } else {
      reset_warm_start();
    }
  }
  info_.status = status;
  info_.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return status;
}

// ---- Scaling (see the header) --------------------------------------------------------------

// Scaled solve: equilibrate when H or A changed, solve the scaled problem, return unscaled results;
// a solve without a verified verdict is repeated on the original data.
Status DenseQp::solve_scaled(const QpView& p, const Changes& changes) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  const auto n = static_cast<int>(p.H.rows());
  const auto m = static_cast<int>(p.A.rows());
  const bool shapes_ok = p.H.cols() == n && p.g.size() == n && p.lb.size() == n &&
                         p.ub.size() == n && (m == 0 || p.A.cols() == n) && p.bl.size() == m &&
                         p.bu.size() == m;
  const bool rescale = changes.H || changes.A || !core_scaled_ || scale_n_ != n || scale_m_ != m;
  // NaN or inf in H or A: the scaled matrices keep them (Ruiz factors are clamped), and
  // validate() reports them when it checks the rescaled data.
  if (!shapes_ok) {
    Changes c;  // validate() reports the invalid input
    core_scaled_ = false;
    scale_n_ = -1;
    return solve_core(p, c);
  }
  if (rescale) equilibrate(p);
  scale_vectors(p);
  if (have_x_ && warm_n_ == n) x_.head(n) = x_.head(n).cwiseQuotient(D_.head(n));
  Changes c;
  c.H = c.A = rescale;
  core_scaled_ = true;
  nonconvex_unscaled_ = false;
  orig_ = &p;
  const QpView s{Hs_.topLeftCorner(n, n), gs_.head(n), lbs_.head(n), ubs_.head(n),
                 As_.topLeftCorner(m, n), bls_.head(m), bus_.head(m)};
  Status status = solve_core(s, c);
  orig_ = nullptr;
  unscale_results(p);
  info_.scaled = true;
  info_.scaling_passes = rescale ? scaling_passes_ : 0;
  const bool verdict = status == Status::optimal || status == Status::infeasible ||
                       status == Status::unbounded || status == Status::invalid_input ||
                       (status == Status::non_convex && nonconvex_unscaled_);
  if (!verdict) {  // warm started from the scaled solve's working set (matched by index)
    const int scaled_iters = info_.iterations;
    const int scaled_polish = info_.polish_attempts;
    Changes u;
    core_scaled_ = false;
    scale_n_ = -1;
    verify_retry_ = true;  // the scaled solve failed: the retry's verdict is always checked
    status = solve_core(p, u);
    verify_retry_ = false;
    info_.iterations += scaled_iters;
    info_.polish_attempts += scaled_polish;
    info_.unscaled_retry = true;
  }
  info_.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return status;
}

// Ruiz equilibration of K = [H Aᵀ; A 0]: D_ (variables) and E_ (rows), then Hs_ = D H D and
// As_ = E A D. Each pass reads the norms of the current scaled K from the original data
// (|H_ij| D_i D_j, |A_ij| E_i D_j: one sweep over H and one over A) and writes the scaled
// matrices once at the end. The original row norms for the verdicts go into norm0_.
void DenseQp::equilibrate(const QpView& p) noexcept {
  const auto n = static_cast<int>(p.H.rows());
  const auto m = static_cast<int>(p.A.rows());
  auto D = D_.head(n);
  auto E = E_.head(m);
  auto col = xu_.head(n);   // scratch: column norms, then factors
  auto row = yru_.head(m);  // scratch: row norms, then factors
  auto a = axu_.head(m);    // scratch: one column of |E A D|
  D.setOnes();
  E.setOnes();
  scaling_passes_ = 0;
  for (int pass = 0; pass < settings_.scaling_iter; ++pass) {
    row.setZero();
    for (int j = 0; j < n; ++j) {
      double c = p.H.col(j).cwiseAbs().cwiseProduct(D).maxCoeff() * D[j];
      if (m > 0) {
        a = p.A.col(j).cwiseAbs().cwiseProduct(E) * D[j];
        c = std::max(c, a.maxCoeff());
        row = row.cwiseMax(a);
      }
      col[j] = c;
    }
    double deviation = 0.0;
    for (int j = 0; j < n; ++j) {
      if (col[j] > 0.0) deviation = std::max(deviation, std::abs(1.0 - col[j]));
    }
    for (int i = 0; i < m; ++i) {
      if (row[i] > 0.0) deviation = std::max(deviation, std::abs(1.0 - row[i]));
    }
    if (deviation <= settings_.scaling_tol) break;
    for (int j = 0; j < n; ++j) D[j] *= ruiz_factor(col[j]);
    for (int i = 0; i < m; ++i) E[i] *= ruiz_factor(row[i]);
    ++scaling_passes_;
  }
  auto H = Hs_.topLeftCorner(n, n);
  auto A = As_.topLeftCorner(m, n);
  H = D.asDiagonal() * p.H * D.asDiagonal();
  if (m > 0) A = E.asDiagonal() * p.A * D.asDiagonal();
  norm0_.head(n).setOnes();
  if (m > 0) norm0_.segment(n, m) = p.A.rowwise().norm();
  scale_n_ = n;
  scale_m_ = m;
}

// g~ = D g, bounds lb / D, ub / D, rows E bl, E bu.
void DenseQp::scale_vectors(const QpView& p) noexcept {
  const auto n = static_cast<int>(p.H.rows());
  const auto m = static_cast<int>(p.A.rows());
  gs_.head(n) = p.g.cwiseProduct(D_.head(n));
  for (int j = 0; j < n; ++j) {
    lbs_[j] = scaled_bound(p.lb[j], 1.0 / D_[j], true);
    ubs_[j] = scaled_bound(p.ub[j], 1.0 / D_[j], false);
  }
  for (int i = 0; i < m; ++i) {
    bls_[i] = scaled_bound(p.bl[i], E_[i], true);
    bus_[i] = scaled_bound(p.bu[i], E_[i], false);
  }
}

// x = D x~, y_bounds = y~_bounds / D, y_rows = E y~_rows; the objective on the original data.
void DenseQp::unscale_results(const QpView& p) noexcept {
  const auto n = static_cast<int>(p.H.rows());
  const auto m = static_cast<int>(p.A.rows());
  x_.head(n) = x_.head(n).cwiseProduct(D_.head(n));
  y_bounds_.head(n) = y_bounds_.head(n).cwiseQuotient(D_.head(n));
  y_rows_.head(m) = y_rows_.head(m).cwiseProduct(E_.head(m));
  hxu_.head(n).noalias() = p.H * x_.head(n);
  info_.objective = 0.5 * x_.head(n).dot(hxu_.head(n)) + p.g.dot(x_.head(n));
}

// The convexity rule on H itself: H + eps_reg max(1, max diag H) I positive definite (Cholesky
// in the polish's Z_ scratch).
bool DenseQp::convex_by_rule(const Eigen::Ref<const Eigen::MatrixXd>& H) noexcept {
  const auto n = static_cast<int>(H.rows());
  auto M = Z_.topLeftCorner(n, n);
  M = H;
  M.diagonal().array() += settings_.eps_reg * std::max(1.0, H.diagonal().maxCoeff());
  Eigen::Ref<Eigen::MatrixXd> Mref(M);
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(Mref);
  return llt.info() == Eigen::Success;
}

}  // namespace imacatch::qp
