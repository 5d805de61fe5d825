// Dense primal-dual interior-point QP solver; see include/imacatch/qp/interior_point.hpp.
#include "imacatch/qp/interior_point.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Householder>

#include <algorithm>
#include <cmath>
#include <limits>

namespace imacatch::qp {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool finite_bound(double v) { return std::isfinite(v) && std::abs(v) < kInfinity; }

// Largest alpha in (0, alpha] keeping v + alpha dv >= 0 (v > 0).
double boundary_step(const Eigen::VectorXd& v, const Eigen::VectorXd& dv, int k, double alpha) {
  return dv[k] < 0.0 ? std::min(alpha, -v[k] / dv[k]) : alpha;
}

// In-place Cholesky of the lower triangle of M (upper part untouched); false if not positive.
template <class Matrix>
bool cholesky_in_place(Eigen::Ref<Matrix> M) {
  Eigen::LLT<Eigen::Ref<Matrix>> llt(M);
  return llt.info() == Eigen::Success;
}

}  // namespace

void InteriorPointQp::resize(int n, int m) {
  n_cap_ = n;
  m_cap_ = m;
  const int c = n + m;
  kind_.assign(static_cast<std::size_t>(c), none);
  eq_k_.assign(static_cast<std::size_t>(c), 0);
  for (Eigen::VectorXd* v : {&lo_, &up_, &cx_, &sl_, &su_, &zl_, &zu_, &lam_, &rpl_, &rpu_, &re_,
                             &w_, &h_, &dcx_, &dsl_, &dsu_, &dzl_, &dzu_, &rcl_, &rcu_, &v_,
                             &dlam_, &rhs_e_, &lam_e_, &rhs2_, &wcx_}) {
    v->setZero(c);
  }
  for (Eigen::VectorXd* v : {&x_, &rd_, &rho_, &t_, &dx_, &tmp_n_, &yb_, &best_x_}) v->setZero(n);
  best_v_.setZero(c);
  cand_k_.assign(static_cast<std::size_t>(2 * c), 0);
  cand_side_.assign(static_cast<std::size_t>(2 * c), 0);
  ipm_x_.setZero(n);
  last_x_.setZero(n);
  face_.resize(n, m);
  yr_.setZero(m);
  fa_.setZero(n);
  fr_.setZero(n);
  fb_.setZero(c);
  M_.setZero(n, n);
  G_.setZero(n, n);  // at most n equalities (see solve)
  S_.setZero(n, n);
}

// Sides of every bound and row: equality (equal finite sides), lower, upper, both or none.
void InteriorPointQp::classify(const QpView& p) noexcept {
  n_sides_ = 0;
  m_eq_ = 0;
  for (int k = 0; k < n_ + m_; ++k) {
    const double l = k < n_ ? p.lb[k] : p.bl[k - n_];
    const double u = k < n_ ? p.ub[k] : p.bu[k - n_];
    const bool fl = finite_bound(l), fu = finite_bound(u);
    lo_[k] = l;
    up_[k] = u;
    Kind kind = none;
    if (fl && fu && l == u) {
      kind = equality;
      eq_k_[static_cast<std::size_t>(m_eq_++)] = k;
    } else if (fl && fu) {
      kind = both;
    } else if (fl) {
      kind = lower;
    } else if (fu) {
      kind = upper;
    }
    kind_[static_cast<std::size_t>(k)] = kind;
    n_sides_ += (kind == lower || kind == both) + (kind == upper || kind == both);
  }
}

void InteriorPointQp::constraint_values(const QpView& p, const Eigen::VectorXd& x) noexcept {
  cx_.head(n_) = x.head(n_);
  if (m_ > 0) cx_.segment(n_, m_).noalias() = p.A * x.head(n_);
}

// x = 0 clipped into the bounds; slacks max(value, 1), duals 1, lambda 0 (see the header).
void InteriorPointQp::start_point(const QpView& p) noexcept {
  for (int j = 0; j < n_; ++j) {
    double v = 0.0;
    if (finite_bound(p.lb[j])) v = std::max(v, p.lb[j]);
    if (finite_bound(p.ub[j])) v = std::min(v, p.ub[j]);
    x_[j] = v;
  }
  constraint_values(p, x_);
  for (int k = 0; k < n_ + m_; ++k) {
    const Kind kind = kind_[static_cast<std::size_t>(k)];
    const bool has_l = kind == lower || kind == both, has_u = kind == upper || kind == both;
    sl_[k] = has_l ? std::max(cx_[k] - lo_[k], 1.0) : 1.0;
    su_[k] = has_u ? std::max(up_[k] - cx_[k], 1.0) : 1.0;
    zl_[k] = has_l ? 1.0 : 0.0;
    zu_[k] = has_u ? 1.0 : 0.0;
    lam_[k] = 0.0;
  }
}

// v (net multipliers), r_d = H x + g - Cᵀ v, and the primal residuals of every side.
void InteriorPointQp::residuals(const QpView& p) noexcept {
  for (int k = 0; k < n_ + m_; ++k) {
    const Kind kind = kind_[static_cast<std::size_t>(k)];
    v_[k] = kind == equality ? lam_[k] : zl_[k] - zu_[k];
    rpl_[k] = (kind == lower || kind == both) ? (cx_[k] - lo_[k]) - sl_[k] : 0.0;
    rpu_[k] = (kind == upper || kind == both) ? (up_[k] - cx_[k]) - su_[k] : 0.0;
    re_[k] = kind == equality ? cx_[k] - lo_[k] : 0.0;
  }
  auto hx = tmp_n_.head(n_);
  auto rd = rd_.head(n_);
  hx.noalias() = p.H * x_.head(n_);
  rd = hx + p.g - v_.head(n_);
  if (m_ > 0) rd.noalias() -= p.A.transpose() * v_.segment(n_, m_);
}

// The stop test of the header; fills info_'s residuals.
bool InteriorPointQp::converged(const QpView& p) noexcept {
  double primal = 0.0;
  for (int k = 0; k < n_ + m_; ++k) {
    const double b = std::max(finite_bound(lo_[k]) ? std::abs(lo_[k]) : 0.0,
                              finite_bound(up_[k]) ? std::abs(up_[k]) : 0.0);
    const double r = std::max({std::abs(rpl_[k]), std::abs(rpu_[k]), std::abs(re_[k])});
    primal = std::max(primal, r / std::max(1.0, b));
  }
  // Cᵀ v into rho_ as scratch.
  auto ctv = rho_.head(n_);
  const auto hx = tmp_n_.head(n_);
  ctv = v_.head(n_);
  if (m_ > 0) ctv.noalias() += p.A.transpose() * v_.segment(n_, m_);
  const double scale = std::max({1.0, p.g.lpNorm<Eigen::Infinity>(),
                                 hx.lpNorm<Eigen::Infinity>(), ctv.lpNorm<Eigen::Infinity>()});
  const double sz = (n_sides_ > 0) ? sl_.head(n_ + m_).dot(zl_.head(n_ + m_)) +
                                         su_.head(n_ + m_).dot(zu_.head(n_ + m_))
                                   : 0.0;
  info_.objective = 0.5 * x_.head(n_).dot(hx) + p.g.dot(x_.head(n_));
  info_.primal_residual = primal;
  info_.dual_residual = rd_.head(n_).lpNorm<Eigen::Infinity>() / scale;
  info_.complementarity = sz / std::max(1.0, std::abs(info_.objective));
  info_.mu = n_sides_ > 0 ? sz / n_sides_ : 0.0;
  const double tol = settings_.tol;
  return primal <= tol && info_.dual_residual <= tol && info_.complementarity <= tol;
}

// The lower triangle of M += Aᵀ diag(w_rows) A, row by row in long double, skipping the zeros
// of each row (rows of the Maros-Meszaros kind are sparse: O(nnz_i n) per row).
void InteriorPointQp::add_row_weights(const QpView& p, Eigen::Ref<FactorMatrix> M) noexcept {
  auto row = fr_.head(n_);
  for (int i = 0; i < m_; ++i) {
    const double wi = w_[n_ + i];
    if (!(wi > 0.0)) continue;
    for (int j = 0; j < n_; ++j) row[j] = p.A(i, j);
    for (int j = 0; j < n_; ++j) {
      if (row[j] == 0) continue;
      const Real f = static_cast<Real>(wi) * row[j];
      for (int k = j; k < n_; ++k) {
        if (row[k] != 0) M(k, j) += f * row[k];
      }
    }
  }
}

// M = H + Cᵀ diag(w) C + delta I = L Lᵀ (lower triangle of M_) and, with equalities,
// G = L^{-1} Eᵀ and S = Gᵀ G + delta_e I = L_S L_Sᵀ. delta grows by 100 until both factor.
bool InteriorPointQp::factorize(const QpView& p) noexcept {
  for (int k = 0; k < n_ + m_; ++k) {
    const Kind kind = kind_[static_cast<std::size_t>(k)];
    double w = 0.0;
    if (kind == lower || kind == both) w += zl_[k] / sl_[k];
    if (kind == upper || kind == both) w += zu_[k] / su_[k];
    w_[k] = w;
  }

  const double h_scale = std::max(1.0, p.H.diagonal().cwiseAbs().maxCoeff());
  auto M = M_.topLeftCorner(n_, n_);
  for (double reg = settings_.reg; reg <= 1e-2; reg *= 100.0) {
    M.triangularView<Eigen::Lower>() = p.H.cast<Real>();
    add_row_weights(p, M);
    M.diagonal() += w_.head(n_).cast<Real>();
    delta_ = reg * h_scale;
    M.diagonal().array() += static_cast<Real>(delta_);
    if (!cholesky_in_place<FactorMatrix>(M)) continue;
    if (m_eq_ == 0) return true;
    auto G = G_.topLeftCorner(n_, m_eq_);
    for (int e = 0; e < m_eq_; ++e) {
      const int k = eq_k_[static_cast<std::size_t>(e)];
      if (k < n_) {
        G.col(e).setZero();
        G(k, e) = 1.0;
      } else {
        G.col(e) = p.A.row(k - n_).transpose().cast<Real>();
      }
    }
    M.triangularView<Eigen::Lower>().solveInPlace(G);
    auto S = S_.topLeftCorner(m_eq_, m_eq_);
    for (double reg_e = settings_.reg_eq; reg_e <= 1e-2; reg_e *= 100.0) {
      S.triangularView<Eigen::Lower>().setZero();
      S.selfadjointView<Eigen::Lower>().rankUpdate(G.transpose());
      S.diagonal().array() += static_cast<Real>(reg_e) * std::max(Real(1), S.diagonal().maxCoeff());
      if (cholesky_in_place<FactorMatrix>(S)) return true;
    }
  }
  return false;
}

// [dx; dlam_eq] from the factors: M dx - Eᵀ dlam = r1, E dx = r2 (regularised M and S).
void InteriorPointQp::apply_factors(Eigen::Ref<Eigen::VectorXd> r1, Eigen::Ref<Eigen::VectorXd> r2) noexcept {
  auto a = fa_.head(n_);
  auto b = fb_.head(m_eq_);
  a = r1.cast<Real>();
  const auto L = M_.topLeftCorner(n_, n_).triangularView<Eigen::Lower>();
  L.solveInPlace(a);
  if (m_eq_ > 0) {
    b = r2.cast<Real>();
    const auto G = G_.topLeftCorner(n_, m_eq_);
    b.noalias() -= G.transpose() * a;
    const auto LS = S_.topLeftCorner(m_eq_, m_eq_).triangularView<Eigen::Lower>();
    LS.solveInPlace(b);
    LS.transpose().solveInPlace(b);
    a.noalias() += G * b;
    r2 = b.cast<double>();
  }
  L.transpose().solveInPlace(a);
  r1 = a.cast<double>();
}

// E v (v: n) into out (m_eq) and out_n += Eᵀ l (l: m_eq).
void InteriorPointQp::equality_product(const QpView& p, const Eigen::Ref<const Eigen::VectorXd>& v,
                                       Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  for (int e = 0; e < m_eq_; ++e) {
    const int k = eq_k_[static_cast<std::size_t>(e)];
    out[e] = k < n_ ? v[k] : p.A.row(k - n_).dot(v);
  }
}

void InteriorPointQp::add_equality_transpose(const QpView& p, const Eigen::Ref<const Eigen::VectorXd>& l,
                                             Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  for (int e = 0; e < m_eq_; ++e) {
    const int k = eq_k_[static_cast<std::size_t>(e)];
    if (k < n_) {
      out[k] += l[e];
    } else {
      out.noalias() += l[e] * p.A.row(k - n_).transpose();
    }
  }
}

// The reduced system [M0 -Eᵀ; E 0] [dx; dlam] = [rho_; rhs_e_] of the unregularised
// M0 = H + Cᵀ diag(w) C, by the regularised factors and refinement_steps of iterative refinement
// (contracting: the error shrinks by delta / (lambda + delta) along each eigen-direction).
void InteriorPointQp::solve_reduced(const QpView& p) noexcept {
  auto le = lam_e_.head(m_eq_);
  auto dx = dx_.head(n_);
  auto t = t_.head(n_);
  dx = rho_.head(n_);
  le = rhs_e_.head(m_eq_);
  apply_factors(dx, le);
  for (int r = 0; r < kRefinementSteps; ++r) {
    // r1 = rho - (M0 dx - Eᵀ dlam), r2 = rhs_e - E dx.
    dcx_.head(n_) = dx;
    if (m_ > 0) dcx_.segment(n_, m_).noalias() = p.A * dx;
    t.noalias() = p.H * dx;
    t += w_.head(n_).cwiseProduct(dx);
    if (m_ > 0) {
      wcx_.head(m_) = w_.segment(n_, m_).cwiseProduct(dcx_.segment(n_, m_));
      t.noalias() += p.A.transpose() * wcx_.head(m_);
    }
    t = rho_.head(n_) - t;
    add_equality_transpose(p, le, t);
    equality_product(p, dx, rhs2_.head(m_eq_));
    rhs2_.head(m_eq_) = rhs_e_.head(m_eq_) - rhs2_.head(m_eq_);
    apply_factors(t, rhs2_.head(m_eq_));
    dx += t;
    le += rhs2_.head(m_eq_);
  }
}

// The Newton step (header) for complementarity residuals rcl, rcu into dx_, dsl_, ..., dlam_.
void InteriorPointQp::solve_newton(const QpView& p, const Eigen::VectorXd& rcl,
                                   const Eigen::VectorXd& rcu) noexcept {
  for (int k = 0; k < n_ + m_; ++k) {
    const Kind kind = kind_[static_cast<std::size_t>(k)];
    double h = 0.0;
    if (kind == lower || kind == both) h += (-rcl[k] - zl_[k] * rpl_[k]) / sl_[k];
    if (kind == upper || kind == both) h += (rcu[k] + zu_[k] * rpu_[k]) / su_[k];
    h_[k] = h;
  }
  // rho = -r_d + Cᵀ h; the equality right-hand side -r_e.
  rho_.head(n_) = -rd_.head(n_) + h_.head(n_);
  if (m_ > 0) rho_.head(n_).noalias() += p.A.transpose() * h_.segment(n_, m_);
  for (int e = 0; e < m_eq_; ++e) rhs_e_[e] = -re_[eq_k_[static_cast<std::size_t>(e)]];
  solve_reduced(p);
  dlam_.setZero();
  for (int e = 0; e < m_eq_; ++e) dlam_[eq_k_[static_cast<std::size_t>(e)]] = lam_e_[e];
  dcx_.head(n_) = dx_.head(n_);
  if (m_ > 0) dcx_.segment(n_, m_).noalias() = p.A * dx_.head(n_);
  for (int k = 0; k < n_ + m_; ++k) {
    const Kind kind = kind_[static_cast<std::size_t>(k)];
    dsl_[k] = dzl_[k] = dsu_[k] = dzu_[k] = 0.0;
    if (kind == lower || kind == both) {
      dsl_[k] = dcx_[k] + rpl_[k];
      dzl_[k] = (-rcl[k] - zl_[k] * dsl_[k]) / sl_[k];
    }
    if (kind == upper || kind == both) {
      dsu_[k] = rpu_[k] - dcx_[k];
      dzu_[k] = (-rcu[k] - zu_[k] * dsu_[k]) / su_[k];
    }
  }
}

// The largest alpha <= 1 keeping every slack and dual non-negative along the step.
double InteriorPointQp::max_step(bool primal, bool dual) const noexcept {
  double alpha = 1.0;
  for (int k = 0; k < n_ + m_; ++k) {
    const Kind kind = kind_[static_cast<std::size_t>(k)];
    if (kind == lower || kind == both) {
      if (primal) alpha = boundary_step(sl_, dsl_, k, alpha);
      if (dual) alpha = boundary_step(zl_, dzl_, k, alpha);
    }
    if (kind == upper || kind == both) {
      if (primal) alpha = boundary_step(su_, dsu_, k, alpha);
      if (dual) alpha = boundary_step(zu_, dzu_, k, alpha);
    }
  }
  return alpha;
}

double InteriorPointQp::complementarity_after(double alpha) const noexcept {
  double sz = 0.0;
  for (int k = 0; k < n_ + m_; ++k) {
    const Kind kind = kind_[static_cast<std::size_t>(k)];
    if (kind == lower || kind == both) sz += (sl_[k] + alpha * dsl_[k]) * (zl_[k] + alpha * dzl_[k]);
    if (kind == upper || kind == both) sz += (su_[k] + alpha * dsu_[k]) * (zu_[k] + alpha * dzu_[k]);
  }
  return sz;
}

void InteriorPointQp::take_step(double alpha_p, double alpha_d) noexcept {
  x_.head(n_) += alpha_p * dx_.head(n_);
  const int c = n_ + m_;
  sl_.head(c) += alpha_p * dsl_.head(c);
  su_.head(c) += alpha_p * dsu_.head(c);
  zl_.head(c) += alpha_d * dzl_.head(c);
  zu_.head(c) += alpha_d * dzu_.head(c);
  lam_.head(c) += alpha_d * dlam_.head(c);
}

// OSQP's convention: H x + g + y_b + Aᵀ y_r = 0, i.e. y = -v.
void InteriorPointQp::multipliers() noexcept {
  yb_.head(n_) = -v_.head(n_);
  yr_.head(m_) = -v_.segment(n_, m_);
}

// Mehrotra's start: from the clipped x with unit slacks and duals, one full affine Newton step
// (a regularised least-squares point), then slacks and duals shifted positive:
// v += max(-1.5 min v, 0), then s += 0.5 s'z / sum z, z += 0.5 s'z / sum s.
bool InteriorPointQp::mehrotra_start(const QpView& p) noexcept {
  start_point(p);
  constraint_values(p, x_);
  residuals(p);
  if (!factorize(p)) return false;
  const int c = n_ + m_;
  rcl_.head(c) = sl_.head(c).cwiseProduct(zl_.head(c));
  rcu_.head(c) = su_.head(c).cwiseProduct(zu_.head(c));
  solve_newton(p, rcl_, rcu_);
  take_step(1.0, 1.0);
  if (n_sides_ == 0) return true;
  double min_s = kInf, min_z = kInf;
  for_each_side([&](int, double& s, double& z, const double&, const double&) {
    min_s = std::min(min_s, s);
    min_z = std::min(min_z, z);
  });
  const double shift_s = std::max(-1.5 * min_s, 0.0), shift_z = std::max(-1.5 * min_z, 0.0);
  double sz = 0.0, sum_s = 0.0, sum_z = 0.0;
  for_each_side([&](int, double& s, double& z, const double&, const double&) {
    s += shift_s;
    z += shift_z;
    sz += s * z;
    sum_s += s;
    sum_z += z;
  });
  const double ds = sum_z > 0.0 ? 0.5 * sz / sum_z : 1.0, dz = sum_s > 0.0 ? 0.5 * sz / sum_s : 1.0;
  for_each_side([&](int, double& s, double& z, const double&, const double&) {
    s = std::max(s + ds, 1e-8);
    z = std::max(z + dz, 1e-8);
  });
  return true;
}

// Mehrotra's predictor-corrector direction (header) into dx_, ds, dz, dlam; sigma = 1 with
// centre_only (a pure centring step, no corrector term).
void InteriorPointQp::direction(const QpView& p, bool centre_only) noexcept {
  const int c = n_ + m_;
  const double mu = info_.mu;
  rcl_.head(c) = sl_.head(c).cwiseProduct(zl_.head(c));
  rcu_.head(c) = su_.head(c).cwiseProduct(zu_.head(c));
  if (centre_only) {
    rcl_.head(c).array() -= mu;
    rcu_.head(c).array() -= mu;
    solve_newton(p, rcl_, rcu_);
    return;
  }
  // 1. Predictor (affine scaling): complementarity target 0.
  solve_newton(p, rcl_, rcu_);
  const double alpha_aff = max_step(true, true);
  const double mu_aff = n_sides_ > 0 ? complementarity_after(alpha_aff) / n_sides_ : 0.0;
  const double sigma = mu > 0.0 ? std::clamp(std::pow(mu_aff / mu, 3.0), 0.0, 1.0) : 0.0;
  // 2. Corrector: centring sigma mu and the second-order term ds_aff dz_aff.
  rcl_.head(c).array() += dsl_.head(c).array() * dzl_.head(c).array() - sigma * mu;
  rcu_.head(c).array() += dsu_.head(c).array() * dzu_.head(c).array() - sigma * mu;
  solve_newton(p, rcl_, rcu_);
}

// Step lengths, a fraction step_fraction of the way to the boundary: one for primal and dual
// when H couples them (H x enters the stationarity), else (H = 0: an LP) one each.
void InteriorPointQp::step_lengths(double& alpha_p, double& alpha_d) const noexcept {
  if (separate_steps_) {
    alpha_p = std::min(1.0, settings_.step_fraction * max_step(true, false));
    alpha_d = std::min(1.0, settings_.step_fraction * max_step(false, true));
  } else {
    alpha_p = alpha_d = std::min(1.0, settings_.step_fraction * max_step(true, true));
  }
}

// The worst of the three relative residuals of the current point (after converged()).
double InteriorPointQp::merit() const noexcept {
  return std::max({info_.primal_residual, info_.dual_residual, info_.complementarity});
}

void InteriorPointQp::save_best() noexcept {
  best_merit_ = merit();
  best_x_.head(n_) = x_.head(n_);
  best_v_.head(n_ + m_) = v_.head(n_ + m_);
  best_info_ = info_;
}

// ---- Crossover: x onto its face, then multipliers by non-negative least squares ----------
// Near rows parallel to 1e-7 the interior point's multipliers drift along the dual's near-null
// direction (|y| 1e5 - 1e8 against O(1) at the optimum), and its x, right in the objective to
// 1e-9 - 1e-12, is off the face its active constraints define by about the same: the certified
// check then fails on round-off times |y|, or on a stationarity residual that no multiplier set
// removes. The crossover
//   1. takes the constraints active at the interior point's x (equalities, and inequality sides
//      whose slack is below slack_tol per unit row norm, relative to max(1, |b| / |a|)),
//   2. moves x onto their face, to the minimiser of f there, holding every side that blocks the
//      way (FaceRefinement::refine, long double; the crossover fails if that finds a descent
//      ray or runs out of steps),
//   3. takes the multipliers from non-negative least squares on the sides active at the new x
//      (slack below kFaceSlackTol; FaceRefinement::multipliers, long double),
//   4. while that least squares leaves a residual (above kReleaseTol relative: x is not optimal,
//      the interior point stopped off the optimum or the face was wrong), releases every side
//      without a positive multiplier and walks to the minimiser on the larger face
//      (FaceRefinement::release), at most kReleaseRounds times.
// Measured on near_parallel (n <= 100, seeds 1-9, 108 problems): with multipliers alone by NNLS
// in double at the interior point's x, 91 certified; with 2 and 3, 105; with 4, 107.

// Candidates: equalities, then the inequality sides active at x (see above).
void InteriorPointQp::crossover_candidates(const QpView& p, double slack_tol) noexcept {
  n_cand_ = 0;
  auto add = [this](int k, int side) {
    cand_k_[static_cast<std::size_t>(n_cand_)] = k;
    cand_side_[static_cast<std::size_t>(n_cand_++)] = side;
  };
  for (int e = 0; e < m_eq_; ++e) add(eq_k_[static_cast<std::size_t>(e)], 0);
  constraint_values(p, x_);
  for (int k = 0; k < n_ + m_; ++k) {
    const Kind kind = kind_[static_cast<std::size_t>(k)];
    const double norm = k < n_ ? 1.0 : p.A.row(k - n_).norm();
    if (!(norm > 0.0)) continue;
    auto active = [&](double slack, double b) {
      return slack / norm <= slack_tol * std::max(1.0, std::abs(b) / norm);
    };
    if ((kind == lower || kind == both) && active(cx_[k] - lo_[k], lo_[k])) add(k, 1);
    if ((kind == upper || kind == both) && active(up_[k] - cx_[k], up_[k])) add(k, -1);
  }
}

bool InteriorPointQp::crossover(const QpView& p, double slack_tol) noexcept {
  x_.head(n_) = ipm_x_.head(n_);  // every crossover starts from the interior point's x
  crossover_candidates(p, slack_tol);
  // The sets grow with slack_tol: the same count is the same set, and the same result.
  if (n_cand_ == last_cand_count_) {
    x_.head(n_) = last_x_.head(n_);
    return last_converged_;
  }
  last_cand_count_ = n_cand_;
  last_converged_ = false;
  last_x_.head(n_) = x_.head(n_);
  if (face_.refine(p, x_.head(n_), cand_k_.data(), cand_side_.data(), n_cand_) !=
      FaceRefinement::Result::minimiser) {
    return false;
  }
  last_converged_ = face_.multipliers(p, kFaceSlackTol, v_.head(n_ + m_));
  for (int round = 0; round < kReleaseRounds && face_.residual() > kReleaseTol; ++round) {
    if (face_.release(p, x_.head(n_)) != FaceRefinement::Result::minimiser) break;
    last_converged_ = face_.multipliers(p, kFaceSlackTol, v_.head(n_ + m_));
  }
  multipliers();
  last_x_.head(n_) = x_.head(n_);
  return last_converged_;
}

Status InteriorPointQp::solve(const QpView& p) noexcept {
  info_ = InteriorPointInfo{};
  n_ = static_cast<int>(p.H.rows());
  m_ = static_cast<int>(p.A.rows());
  if (n_ > n_cap_ || m_ > m_cap_ || n_ < 1) return info_.status = Status::invalid_input;
  classify(p);
  // More equalities than variables (necessarily redundant) are not handled: the factors are
  // sized for n (a (n + m)^2 Schur complement in long double took 40 MB per planner pipeline).
  if (m_eq_ > n_) return info_.status = Status::invalid_input;
  separate_steps_ = p.H.cwiseAbs().maxCoeff() == 0.0;
  Status status = mehrotra_start(p) ? Status::iteration_limit : Status::ill_conditioned;
  best_merit_ = kInf;
  for (int it = 0; status == Status::iteration_limit && it <= settings_.max_iter; ++it) {
    info_.iterations = it;
    constraint_values(p, x_);
    residuals(p);
    const bool done = converged(p);
    if (merit() < best_merit_) save_best();
    if (done) {
      status = Status::optimal;
    } else if (it == settings_.max_iter) {
      break;
    } else if (!factorize(p)) {
      status = Status::ill_conditioned;
    } else {
      // 3. Step: a fraction of the way to the boundary; a collapsed step retries as pure centring.
      direction(p, false);
      double alpha_p = 0.0, alpha_d = 0.0;
      step_lengths(alpha_p, alpha_d);
      if (!(std::min(alpha_p, alpha_d) > kMinStep)) {
        direction(p, true);
        step_lengths(alpha_p, alpha_d);
      }
      if (!(std::min(alpha_p, alpha_d) > kMinStep) || !dx_.head(n_).allFinite()) {
        status = Status::ill_conditioned;
      } else {
        take_step(alpha_p, alpha_d);
      }
    }
  }
  // The best point seen (the last one is not always: round-off can stall the final steps).
  if (status != Status::optimal && best_merit_ < kInf) {
    const int iterations = info_.iterations;
    info_ = best_info_;
    info_.iterations = iterations;
    x_.head(n_) = best_x_.head(n_);
    v_.head(n_ + m_) = best_v_.head(n_ + m_);
  }
  multipliers();
  ipm_x_.head(n_) = x_.head(n_);
  last_cand_count_ = -1;
  return info_.status = status;
}

}  // namespace imacatch::qp
