// Exact refinement onto a face, in long double; see include/imacatch/qp/face_refinement.hpp.
#include "imacatch/qp/face_refinement.hpp"

#include "imacatch/qp/status.hpp"
#include "pivoted_cholesky.hpp"

#include <Eigen/Householder>
#include <Eigen/Jacobi>

#include <algorithm>
#include <cmath>
#include <limits>

namespace imacatch::qp {

namespace {

bool finite_side(double v) { return std::isfinite(v) && std::abs(v) < kInfinity; }

std::uint8_t side_bit(int side) { return side > 0 ? 1 : side < 0 ? 2 : 3; }

}  // namespace

void FaceRefinement::resize(int n, int m) {
  n_cap_ = n;
  m_cap_ = m;
  H_.setZero(n, n);
  A_.setZero(m, n);
  g_.setZero(n);
  Q_.setZero(n, n);
  held_cap_ = n + m;
  W_.setZero(n, held_cap_);
  held_k_.assign(static_cast<std::size_t>(held_cap_), 0);
  held_side_.assign(static_cast<std::size_t>(held_cap_), 0);
  order_.assign(static_cast<std::size_t>(held_cap_), 0);
  col_norm_.setZero(held_cap_);
  tau_.setZero(n);
  HZ_.setZero(n, n);
  K_.setZero(n, n);
  F_.setZero(n, n);
  hperm_.assign(static_cast<std::size_t>(n), 0);
  for (RVector* v : {&x_, &c_, &v_, &z_, &grad_, &dir_, &w_, &e_, &u_}) v->setZero(n);
  v_.setZero(std::max(n, m));
  basis_k_.assign(static_cast<std::size_t>(n), 0);
  basis_side_.assign(static_cast<std::size_t>(n), 0);
  perm_.assign(static_cast<std::size_t>(n), 0);
  held_.assign(static_cast<std::size_t>(n + m), 0);
  const int cands = 2 * (n + m);
  cand_k_.assign(static_cast<std::size_t>(cands), 0);
  cand_dir_.assign(static_cast<std::size_t>(cands), 0);
  in_set_.assign(static_cast<std::size_t>(cands), 0);
  blocked_.assign(static_cast<std::size_t>(cands), 0);
  set_.assign(static_cast<std::size_t>(n), 0);
  cand_u_.setZero(cands);
  for (RVector* v : {&ls_z_, &rhs_, &ntau_}) v->setZero(n);
  NQ_.setZero(n, n);
  T_.setZero(n, cands);
  qrhs_.setZero(n);
  work_.setZero(std::max({n, held_cap_, cands}));
}

// ---- Data, sides and the basis ------------------------------------------------------------

void FaceRefinement::begin(const QpView& p, const Eigen::Ref<const Eigen::VectorXd>& x) noexcept {
  n_ = static_cast<int>(p.H.rows());
  m_ = static_cast<int>(p.A.rows());
  H_.topLeftCorner(n_, n_) = p.H.cast<Real>();
  if (m_ > 0) A_.topLeftCorner(m_, n_) = p.A.cast<Real>();
  g_.head(n_) = p.g.cast<Real>();
  h_zero_ = p.H.cwiseAbs().maxCoeff() == 0.0;
  h_rank_ = 0;
  if (!h_zero_) factor_hessian();
  h_zero_ = h_rank_ == 0;
  normal_scale_ = 1.0L;  // bounds' normals are unit vectors
  for (int i = 0; i < m_; ++i) normal_scale_ = std::max(normal_scale_, A_.row(i).head(n_).norm());
  x_.head(n_) = x.cast<Real>();
  rank_ = 0;
  n_held_ = 0;
  rebuilds_ = 0;
  steps_ = 0;
  std::fill(held_.begin(), held_.begin() + n_ + m_, std::uint8_t{0});
}

bool FaceRefinement::held(int k, int side) const noexcept {
  return (held_[static_cast<std::size_t>(k)] & side_bit(side)) != 0;
}

// c_ <- the normal of constraint k (e_k for a bound, row k - n of A).
void FaceRefinement::load_normal(const QpView& p, int k) noexcept {
  (void)p;
  if (k < n_) {
    c_.head(n_).setZero();
    c_[k] = 1.0L;
  } else {
    c_.head(n_) = A_.row(k - n_).head(n_).transpose();
  }
}

// b of side (k, side): the lower side for +1 and 0 (equality), the upper side for -1.
FaceRefinement::Real FaceRefinement::side_value(const QpView& p, int k, int side) const noexcept {
  const double b = side < 0 ? (k < n_ ? p.ub[k] : p.bu[k - n_]) : (k < n_ ? p.lb[k] : p.bl[k - n_]);
  return static_cast<Real>(b);
}

FaceRefinement::Real FaceRefinement::constraint_value(const QpView& p, int k, const RVector& v) const noexcept {
  (void)p;
  return k < n_ ? v[k] : A_.row(k - n_).head(n_).dot(v.head(n_));
}

// Holds side (k, side) (the basis is rebuilt by rebuild_basis).
void FaceRefinement::hold(int k, int side) noexcept {
  held_[static_cast<std::size_t>(k)] |= side_bit(side);
  held_k_[static_cast<std::size_t>(n_held_)] = k;
  held_side_[static_cast<std::size_t>(n_held_)] = side;
  ++n_held_;
}

// The basis of step 1: Householder QR with column pivoting of the held normals W (n x h),
// W P = Q [R; 0]; the first r pivots with |R_jj| above kDependentTol |R_00| are the basis sides
// (the rest are dependent), Q explicit (n x n).
void FaceRefinement::rebuild_basis(const QpView& p) noexcept {
  ++rebuilds_;
  const int n = n_;
  const int h = n_held_;
  auto W = W_.topLeftCorner(n, h);
  for (int j = 0; j < h; ++j) {
    load_normal(p, held_k_[static_cast<std::size_t>(j)]);
    W.col(j) = c_.head(n);
    order_[static_cast<std::size_t>(j)] = j;
    col_norm_[j] = W.col(j).squaredNorm();
  }
  const int steps = std::min(n, h);
  Real r00 = 0.0L;
  rank_ = 0;
  for (int j = 0; j < steps; ++j) {
    int piv = j;
    for (int i = j + 1; i < h; ++i) {
      if (col_norm_[i] > col_norm_[piv]) piv = i;
    }
    if (piv != j) {
      W.col(j).swap(W.col(piv));
      std::swap(col_norm_[j], col_norm_[piv]);
      std::swap(order_[static_cast<std::size_t>(j)], order_[static_cast<std::size_t>(piv)]);
    }
    Real tau = 0.0L, beta = 0.0L;
    W.col(j).tail(n - j).makeHouseholderInPlace(tau, beta);
    if (j == 0) r00 = std::abs(beta);
    if (!(std::abs(beta) > kDependentTol * r00)) break;
    tau_[j] = tau;
    W(j, j) = beta;
    if (j + 1 < h) {
      W.block(j, j + 1, n - j, h - j - 1)
          .applyHouseholderOnTheLeft(W.col(j).tail(n - j - 1), tau, work_.data());
      for (int i = j + 1; i < h; ++i) col_norm_[i] = W.col(i).tail(n - j - 1).squaredNorm();
    }
    ++rank_;
  }
  const int r = rank_;
  for (int j = 0; j < r; ++j) {
    const auto i = static_cast<std::size_t>(order_[static_cast<std::size_t>(j)]);
    basis_k_[static_cast<std::size_t>(j)] = held_k_[i];
    basis_side_[static_cast<std::size_t>(j)] = held_side_[i];
  }
  auto Q = Q_.topLeftCorner(n, n);
  Q.setIdentity();
  for (int j = r - 1; j >= 0; --j) {
    Q.bottomRows(n - j).applyHouseholderOnTheLeft(W.col(j).tail(n - j - 1), tau_[j], work_.data());
  }
}

// A blocking side joins the basis by one reflector on Z (O(n^2)) when its part outside the
// basis is clearly independent (above kAppendTol |c|), and is held without a basis change when it
// is clearly dependent (below kDependentTol times the largest normal, the rebuild's own test);
// false in between (then rebuild_basis decides with pivoting).
bool FaceRefinement::append_to_basis(const QpView& p, int k, int side) noexcept {
  const int n = n_;
  const int r = rank_;
  if (r >= n) return false;
  load_normal(p, k);
  auto v = v_.head(n);
  v.noalias() = Q_.topLeftCorner(n, n).transpose() * c_.head(n);
  const Real outside = v.tail(n - r).norm();
  if (!(outside > kDependentTol * normal_scale_)) return true;  // dependent: held, basis as is
  if (!(outside > kAppendTol * c_.head(n).norm())) return false;
  Real tau = 0.0L, beta = 0.0L;
  auto tail = v.tail(n - r);
  tail.makeHouseholderInPlace(tau, beta);
  Q_.block(0, r, n, n - r).applyHouseholderOnTheRight(tail.tail(n - r - 1), tau, work_.data());
  W_.col(r).head(r) = v.head(r);
  W_(r, r) = beta;
  basis_k_[static_cast<std::size_t>(r)] = k;
  basis_side_[static_cast<std::size_t>(r)] = side;
  ++rank_;
  return true;
}

// x <- x + Y z, Rᵀ z = b - C x on the basis sides (step 2), twice: the second pass removes the
// first one's round-off (about u cond(R) |x|, 7e-11 on rows parallel to 1e-7 after one pass).
void FaceRefinement::project(const QpView& p) noexcept {
  for (int pass = 0; pass < 2; ++pass) project_once(p);
}

void FaceRefinement::project_once(const QpView& p) noexcept {
  const int r = rank_;
  for (int i = 0; i < r; ++i) {
    const int k = basis_k_[static_cast<std::size_t>(i)];
    Real s = side_value(p, k, basis_side_[static_cast<std::size_t>(i)]) - constraint_value(p, k, x_);
    for (int j = 0; j < i; ++j) s -= W_(j, i) * z_[j];
    z_[i] = s / W_(i, i);
  }
  if (r > 0) x_.head(n_).noalias() += Q_.topLeftCorner(n_, r) * z_.head(r);
}

// ---- The direction on the face (step 3) ----------------------------------------------------

// H = F Fᵀ (F: n x h_rank_, from the pivoted Cholesky of H, rows back in the original order), so
// that the reduced Hessian is the Gram matrix (Fᵀ Z)ᵀ (Fᵀ Z): O(h_rank n (n - r)) per step
// instead of O(n^2 (n - r)) (the generated LP-like problems have rank H <= 3).
void FaceRefinement::factor_hessian() noexcept {
  const int n = n_;
  auto M = HZ_.topLeftCorner(n, n);
  M = H_.topLeftCorner(n, n);
  h_rank_ = detail::pivoted_cholesky<RMatrix>(M, hperm_, kRankTol);
  auto F = F_.topLeftCorner(n, h_rank_);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < h_rank_; ++j) F(hperm_[static_cast<std::size_t>(i)], j) = j <= i ? M(i, j) : 0.0L;
  }
}

// With c = Zᵀ grad (in u_): w on the resolved coordinates (L Lᵀ w = -P c), and e_ the gradient
// left on the unresolved ones (e = (P c)_2 + L21 y).
void FaceRefinement::minimiser_on_resolved(int r, int rank) noexcept {
  const auto L = K_.topLeftCorner(r, r);
  for (int i = 0; i < rank; ++i) {  // L11 y = -(P c)_1
    Real s = -u_[perm_[static_cast<std::size_t>(i)]];
    for (int j = 0; j < i; ++j) s -= L(i, j) * w_[j];
    w_[i] = s / L(i, i);
  }
  for (int i = rank; i < r; ++i) {
    Real s = u_[perm_[static_cast<std::size_t>(i)]];
    for (int j = 0; j < rank; ++j) s += L(i, j) * w_[j];
    e_[i] = s;
  }
  for (int i = rank - 1; i >= 0; --i) {  // L11ᵀ w = y
    Real s = w_[i];
    for (int j = i + 1; j < rank; ++j) s -= L(j, i) * w_[j];
    w_[i] = s / L(i, i);
  }
}

// The zero-curvature descent ray: w2 = -e, L11ᵀ w1 = -L21ᵀ w2 (in w_, pivoted order).
void FaceRefinement::zero_curvature_ray(int r, int rank) noexcept {
  const auto L = K_.topLeftCorner(r, r);
  for (int i = rank; i < r; ++i) w_[i] = -e_[i];
  for (int j = rank - 1; j >= 0; --j) {
    Real s = 0.0L;
    for (int i = rank; i < r; ++i) s -= L(i, j) * w_[i];
    for (int i = j + 1; i < rank; ++i) s -= L(i, j) * w_[i];
    w_[j] = s / L(j, j);
  }
}

// dir_ on the face: the step to the minimiser, or a descent ray (ray = true). False when no
// direction is left (x is the minimiser).
bool FaceRefinement::direction(const QpView& p, bool& ray) noexcept {
  (void)p;
  const int n = n_;
  const int r = n - rank_;
  ray = false;
  if (r == 0) return false;
  auto grad = grad_.head(n);
  grad.noalias() = H_.topLeftCorner(n, n) * x_.head(n);
  grad += g_.head(n);
  const Real scale = std::max(1.0L, grad.cwiseAbs().maxCoeff());
  const auto Z = Q_.block(0, rank_, n, r);
  auto c = u_.head(r);
  c.noalias() = Z.transpose() * grad;
  if (h_zero_) {
    if (!(c.cwiseAbs().maxCoeff() > kSlopeTol * scale)) return false;
    dir_.head(n).noalias() = -(Z * c);
    ray = true;
    return true;
  }
  auto FZ = HZ_.topLeftCorner(h_rank_, r);
  FZ.noalias() = F_.topLeftCorner(n, h_rank_).transpose() * Z;
  K_.topLeftCorner(r, r).noalias() = FZ.transpose() * FZ;
  const int rank = detail::pivoted_cholesky<RMatrix>(K_.topLeftCorner(r, r), perm_, kRankTol);
  minimiser_on_resolved(r, rank);
  Real slope = 0.0L;
  for (int i = rank; i < r; ++i) slope = std::max(slope, std::abs(e_[i]));
  ray = slope > kSlopeTol * scale;
  if (ray) zero_curvature_ray(r, rank);
  auto w = z_.head(r);
  w.setZero();
  const int resolved = ray ? r : rank;
  for (int i = 0; i < resolved; ++i) w[perm_[static_cast<std::size_t>(i)]] = w_[i];
  dir_.head(n).noalias() = Z * w;
  return dir_.head(n).cwiseAbs().maxCoeff() > 0.0L;
}

// ---- Ratio test and the loop (step 4) -------------------------------------------------------

// The largest t <= t_max keeping every side not held feasible along dir_; blocking side in bk,
// bside (bk = -1: none).
FaceRefinement::Real FaceRefinement::ratio_test(const QpView& p, Real t_max, int& bk, int& bside) noexcept {
  const Real d_norm = dir_.head(n_).norm();
  Real t = t_max;
  bk = -1;
  bside = 0;
  for (int k = 0; k < n_ + m_; ++k) {
    const double lo = k < n_ ? p.lb[k] : p.bl[k - n_];
    const double up = k < n_ ? p.ub[k] : p.bu[k - n_];
    const bool equality = finite_side(lo) && lo == up;
    const Real value = constraint_value(p, k, x_);
    const Real rate = constraint_value(p, k, dir_);
    const Real norm = k < n_ ? 1.0L : A_.row(k - n_).head(n_).norm();
    auto consider = [&](int side, Real slack, Real approach) {
      if (held(k, side) || !(approach > kBlockTol * norm * d_norm)) return;
      const Real tk = std::max(slack, 0.0L) / approach;
      if (tk < t) {
        t = tk;
        bk = k;
        bside = equality ? 0 : side;
      }
    };
    if (finite_side(lo)) consider(equality ? 0 : 1, value - static_cast<Real>(lo), -rate);
    if (finite_side(up)) consider(equality ? 0 : -1, static_cast<Real>(up) - value, rate);
  }
  return t;
}

FaceRefinement::Result FaceRefinement::refine(const QpView& p, Eigen::Ref<Eigen::VectorXd> x,
                                              const int* k, const int* side, int count) noexcept {
  begin(p, x);
  for (int i = 0; i < count && n_held_ < held_cap_; ++i) hold(k[i], side[i]);
  return walk(p, x);
}

// Steps 1-4 from the held sides: the basis, the projection, then directions and ratio tests
// until the minimiser on the face; x receives it.
FaceRefinement::Result FaceRefinement::walk(const QpView& p, Eigen::Ref<Eigen::VectorXd> x) noexcept {
  if (rebuilds_ >= kRebuildBudget) return Result::step_limit;
  rebuild_basis(p);
  project(p);
  const int budget = kStepBudgetPerSide * (n_ + m_) + 10;  // over refine and every release
  for (; steps_ <= budget; ++steps_) {
    bool ray = false;
    if (!direction(p, ray)) break;
    int bk = -1, bside = 0;
    const Real t = ratio_test(p, ray ? std::numeric_limits<Real>::infinity() : 1.0L, bk, bside);
    if (bk < 0 && ray) return Result::unbounded;
    x_.head(n_) += t * dir_.head(n_);
    if (bk < 0) break;  // the minimiser on the face
    if (n_held_ >= held_cap_) return Result::step_limit;
    hold(bk, bside);
    if (!append_to_basis(p, bk, bside)) {
      if (rebuilds_ >= kRebuildBudget) return Result::step_limit;
      rebuild_basis(p);
    }
    project(p);
  }
  if (steps_ > budget) return Result::step_limit;
  x = x_.head(n_).cast<double>();
  return Result::minimiser;
}

FaceRefinement::Result FaceRefinement::release(const QpView& p, Eigen::Ref<Eigen::VectorXd> x) noexcept {
  std::fill(held_.begin(), held_.begin() + n_ + m_, std::uint8_t{0});
  n_held_ = 0;
  for (int i = 0; i < n_cand_; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const int k = cand_k_[si];
    const double lo = k < n_ ? p.lb[k] : p.bl[k - n_];
    const double up = k < n_ ? p.ub[k] : p.bu[k - n_];
    const bool equality = finite_side(lo) && lo == up;
    if (equality) {
      if (!held(k, 0)) hold(k, 0);
    } else if (in_set_[si] && cand_u_[i] > 0.0L) {
      hold(k, cand_dir_[si]);
    }
  }
  return walk(p, x);
}

// ---- Multipliers by NNLS (step 5) ---------------------------------------------------------

// Candidates: the sides active at x (an equality: both inward normals).
void FaceRefinement::nnls_candidates(const QpView& p, double slack_tol) noexcept {
  n_cand_ = 0;
  auto add = [this](int k, int dir) {
    cand_k_[static_cast<std::size_t>(n_cand_)] = k;
    cand_dir_[static_cast<std::size_t>(n_cand_++)] = dir;
  };
  for (int k = 0; k < n_ + m_; ++k) {
    const double lo = k < n_ ? p.lb[k] : p.bl[k - n_];
    const double up = k < n_ ? p.ub[k] : p.bu[k - n_];
    const Real norm = k < n_ ? 1.0L : A_.row(k - n_).head(n_).norm();
    if (!(norm > 0.0L)) continue;
    const Real value = constraint_value(p, k, x_);
    auto active = [&](Real slack, double b) {
      return slack / norm <= slack_tol * std::max(1.0L, std::abs(static_cast<Real>(b)) / norm);
    };
    if (finite_side(lo) && lo == up) {
      add(k, 1);
      add(k, -1);
      continue;
    }
    if (finite_side(lo) && active(value - lo, lo)) add(k, 1);
    if (finite_side(up) && active(up - value, up)) add(k, -1);
  }
}

// The inward normal of candidate i into out.
void FaceRefinement::nnls_column(int i, Eigen::Ref<RVector> out) const noexcept {
  const int k = cand_k_[static_cast<std::size_t>(i)];
  const Real dir = static_cast<Real>(cand_dir_[static_cast<std::size_t>(i)]);
  if (k < n_) {
    out.setZero();
    out[k] = dir;
  } else {
    out = dir * A_.row(k - n_).head(n_).transpose();
  }
}

// T = Qᵀ N (every candidate's normal in the passive QR's coordinates) and Qᵀ rhs, reset to
// Q = I (no passive column).
void FaceRefinement::nnls_reset() noexcept {
  for (int i = 0; i < n_cand_; ++i) nnls_column(i, T_.col(i).head(n_));
  qrhs_.head(n_) = rhs_.head(n_);
  q_pass_ = 0;
}

// Applies reflector j of the passive QR to T's rows j.. and to Qᵀ rhs (its own inverse).
void FaceRefinement::nnls_reflect(int j) noexcept {
  const int n = n_;
  const auto essential = NQ_.col(j).segment(j + 1, n - j - 1);
  T_.block(j, 0, n - j, n_cand_).applyHouseholderOnTheLeft(essential, ntau_[j], work_.data());
  qrhs_.segment(j, n - j).applyHouseholderOnTheLeft(essential, ntau_[j], work_.data());
}

// Appends candidate i to the passive QR (O(n * candidates): T and Qᵀ rhs follow); false when
// the set is full or the column is dependent.
bool FaceRefinement::nnls_append(int i) noexcept {
  const int n = n_;
  const int q = q_pass_;
  if (q >= n) return false;
  const auto t = T_.col(i).head(n);
  if (!(t.tail(n - q).norm() > kDependentTol * normal_scale_)) return false;
  auto col = NQ_.col(q).head(n);
  col = t;
  Real beta = 0.0L;
  col.tail(n - q).makeHouseholderInPlace(ntau_[q], beta);
  col[q] = beta;
  set_[static_cast<std::size_t>(q)] = i;
  nnls_reflect(q);
  ++q_pass_;
  return true;
}

// Removes the last passive column (its reflector undone on T and Qᵀ rhs).
void FaceRefinement::nnls_pop() noexcept {
  --q_pass_;
  nnls_reflect(q_pass_);
}

// Removes the passive column at position j: the later columns shift left, and Givens rotations
// on rows (i, i + 1), i = j .. q - 2, applied to T and Qᵀ rhs, make R = T(:q, set) triangular
// again (O(q * candidates), no refactorisation).
void FaceRefinement::nnls_remove(int j) noexcept {
  const int q = q_pass_;
  for (int i = j; i + 1 < q; ++i) set_[static_cast<std::size_t>(i)] = set_[static_cast<std::size_t>(i + 1)];
  for (int i = j; i + 1 < q; ++i) {
    const int col = set_[static_cast<std::size_t>(i)];
    Eigen::JacobiRotation<Real> G;
    G.makeGivens(T_(i, col), T_(i + 1, col));
    T_.leftCols(n_cand_).applyOnTheLeft(i, i + 1, G.adjoint());
    qrhs_.applyOnTheLeft(i, i + 1, G.adjoint());
  }
  q_pass_ = q - 1;
}

// Least squares on the passive set: ls_z_[j] for set_[j] (R z = (Qᵀ rhs).head(q), R(i, j) =
// T(i, set_[j])).
void FaceRefinement::nnls_solve_passive() noexcept {
  const int q = q_pass_;
  for (int i = q - 1; i >= 0; --i) {
    Real v = qrhs_[i];
    for (int j = i + 1; j < q; ++j) v -= T_(i, set_[static_cast<std::size_t>(j)]) * ls_z_[j];
    ls_z_[i] = v / T_(i, set_[static_cast<std::size_t>(i)]);
  }
}

// Lawson-Hanson's inner loop: while the passive least squares has a non-positive entry, move u
// towards it up to the first such entry, which leaves with any other that reached zero.
void FaceRefinement::nnls_feasible_least_squares() noexcept {
  for (int inner = 0; inner <= n_cand_; ++inner) {
    nnls_solve_passive();
    Real alpha = 1.0L;
    for (int j = 0; j < q_pass_; ++j) {
      const Real u = cand_u_[set_[static_cast<std::size_t>(j)]];
      if (ls_z_[j] <= 0.0L) alpha = std::min(alpha, u / std::max(u - ls_z_[j], 1e-300L));
    }
    bool removed = false;
    for (int j = q_pass_ - 1; j >= 0; --j) {  // from the end: a removal shifts later positions
      const int i = set_[static_cast<std::size_t>(j)];
      cand_u_[i] += alpha * (ls_z_[j] - cand_u_[i]);
      if (alpha < 1.0L ? cand_u_[i] <= 1e-300L : ls_z_[j] <= 0.0L) {
        cand_u_[i] = 0.0L;
        in_set_[static_cast<std::size_t>(i)] = 0;
        nnls_remove(j);
        removed = true;
      }
    }
    if (!removed) return;
  }
}

// The entering column (largest angle cosine of its part outside the passive span with the
// residual, above kNnlsCosineTol), or -1 when none is left or the residual is converged. With u
// the passive least-squares solution, Qᵀ res = [0; (Qᵀ rhs) tail], so n_kᵀ res and the part
// outside come from T's tails (O(n) per candidate).
int FaceRefinement::nnls_entering() noexcept {
  const int n = n_;
  const int q = q_pass_;
  const auto res = qrhs_.segment(q, n - q);
  const Real res_norm = res.norm();
  if (!(res_norm > kNnlsResidualTol * std::max(1.0L, rhs_.head(n).norm()))) return -1;
  int best = -1;
  Real best_cos = kNnlsCosineTol;
  for (int i = 0; i < n_cand_; ++i) {
    if (in_set_[static_cast<std::size_t>(i)] || blocked_[static_cast<std::size_t>(i)]) continue;
    const auto t = T_.col(i).segment(q, n - q);
    const Real w = t.dot(res);
    if (!(w > 0.0L)) continue;
    const Real outside = t.norm();
    if (!(outside > kDependentTol * normal_scale_)) continue;
    const Real cosine = w / (outside * res_norm);
    if (cosine > best_cos) {
      best_cos = cosine;
      best = i;
    }
  }
  return best;
}

// Candidate i enters the passive set, unless it is dependent or its least-squares coefficient
// there is not positive (Lawson & Hanson's safeguard: in exact arithmetic a column with a
// positive angle to the residual gets a positive one, but its part outside the passive span can
// be too small to resolve); then it is blocked.
void FaceRefinement::enter(int i) noexcept {
  const auto si = static_cast<std::size_t>(i);
  if (!nnls_append(i)) {
    blocked_[si] = 1;
    return;
  }
  nnls_solve_passive();
  if (ls_z_[q_pass_ - 1] > 0.0L) {
    in_set_[si] = 1;
  } else {
    nnls_pop();
    blocked_[si] = 1;
  }
}

bool FaceRefinement::multipliers(const QpView& p, double slack_tol,
                                 Eigen::Ref<Eigen::VectorXd> v) noexcept {
  nnls_candidates(p, slack_tol);
  rhs_.head(n_).noalias() = H_.topLeftCorner(n_, n_) * x_.head(n_);
  rhs_.head(n_) += g_.head(n_);
  for (int i = 0; i < n_cand_; ++i) {
    cand_u_[i] = 0.0L;
    in_set_[static_cast<std::size_t>(i)] = blocked_[static_cast<std::size_t>(i)] = 0;
  }
  nnls_reset();
  bool converged = false;
  for (int outer = 0; outer <= 3 * n_cand_ + 10 && !converged; ++outer) {
    nnls_feasible_least_squares();
    const int entering = nnls_entering();
    converged = entering < 0;
    if (!converged) enter(entering);
  }
  residual_ = qrhs_.segment(q_pass_, n_ - q_pass_).norm() / std::max(1.0L, rhs_.head(n_).norm());
  v.head(n_ + m_).setZero();
  for (int i = 0; i < n_cand_; ++i) {
    if (!in_set_[static_cast<std::size_t>(i)]) continue;
    v[cand_k_[static_cast<std::size_t>(i)]] +=
        static_cast<double>(cand_dir_[static_cast<std::size_t>(i)] * cand_u_[i]);
  }
  return converged;
}

}  // namespace imacatch::qp
