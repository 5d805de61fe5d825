// Strict-priority hierarchical QP with frozen higher-level residuals; see hqp.hpp.
#include "imacatch/qp/hqp.hpp"

#include <chrono>
#include <limits>

namespace imacatch::qp {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

template <class M>
void append_rows(M& dst, const Eigen::Ref<const M>& src) {
  const auto r = dst.rows();
  M tmp(r + src.rows(), src.cols());
  tmp.topRows(r) = dst;
  tmp.bottomRows(src.rows()) = src;
  dst = std::move(tmp);
}
void append(Eigen::VectorXd& dst, const Eigen::Ref<const Eigen::VectorXd>& src) {
  Eigen::VectorXd tmp(dst.size() + src.size());
  tmp << dst, src;
  dst = std::move(tmp);
}
}  // namespace

HqpLevel& HqpLevel::task(const Eigen::Ref<const Eigen::MatrixXd>& A,
                         const Eigen::Ref<const Eigen::VectorXd>& b) {
  append_rows<Eigen::MatrixXd>(A_, A);
  append(b_, b);
  return *this;
}

HqpLevel& HqpLevel::inequality(const Eigen::Ref<const Eigen::MatrixXd>& C,
                               const Eigen::Ref<const Eigen::VectorXd>& lo,
                               const Eigen::Ref<const Eigen::VectorXd>& hi) {
  append_rows<Eigen::MatrixXd>(C_, C);
  append(lo_, lo);
  append(hi_, hi);
  return *this;
}

HqpLevel& HqpLevel::regularisation(double weight) {
  return task(weight * Eigen::MatrixXd::Identity(n_, n_), Eigen::VectorXd::Zero(n_));
}

HqpLevel& HqpLevel::regularisation(const Eigen::Ref<const Eigen::VectorXd>& weights) {
  return task(Eigen::MatrixXd(weights.asDiagonal()), Eigen::VectorXd::Zero(n_));
}

HierarchicalQp::HierarchicalQp(int n, int m_shared, const DenseQpSettings& settings)
    : n_(n), m_(m_shared), settings_(settings) {
  lb_.setConstant(n, -kInf);
  ub_.setConstant(n, kInf);
  C_.setZero(m_shared, n);
  cl_.setConstant(m_shared, -kInf);
  cu_.setConstant(m_shared, kInf);
  x_.setZero(n);
  levels_.reserve(8);
}

HqpLevel& HierarchicalQp::add_level(std::string name) {
  ready_ = false;
  levels_.emplace_back(std::move(name), n_);
  return levels_.back();
}

HqpLevel* HierarchicalQp::level(std::string_view name) {
  for (auto& l : levels_) {
    if (l.name_ == name) return &l;
  }
  return nullptr;
}

void HierarchicalQp::setup() {
  int frozen = 0;
  for (auto& l : levels_) {
    const int e = l.equality_rows();
    const int r = l.inequality_rows();
    l.frozen_rows_ = frozen;
    l.qp_ = DenseQp(n_ + r, m_ + frozen + r, settings_);
    l.residual_.setZero(e);
    l.slack_.setZero(r);
    l.frozen_.setZero(e);
    // Constant parts of the level QP: slack block of H and of the own inequality rows.
    DenseQp& qp = l.qp_;
    qp.H().setZero();
    qp.H().bottomRightCorner(r, r).setIdentity();
    qp.A().setZero();
    qp.A().bottomRightCorner(r, r) = -Eigen::MatrixXd::Identity(r, r);
    frozen += e + r;
  }
  ready_ = true;
}

void HierarchicalQp::reset_warm_start() noexcept {
  for (auto& l : levels_) l.qp_.reset_warm_start();
}

// Level k's QP: variables [x; w_k], H = [A_kᵀA_k 0; 0 I], g = [-A_kᵀ b_k; 0];
// rows [C 0] (shared), the frozen rows of levels j < k, and [C_k -I] in [lo_k, hi_k].
void HierarchicalQp::fill_level(int k) noexcept {
  HqpLevel& l = levels_[static_cast<std::size_t>(k)];
  DenseQp& qp = l.qp_;
  const int n = n_;
  const int r = l.inequality_rows();
  qp.H().topLeftCorner(n, n).noalias() = l.A_.transpose().lazyProduct(l.A_);
  qp.g().head(n).noalias() = -(l.A_.transpose().lazyProduct(l.b_));
  qp.g().tail(r).setZero();
  qp.lb().head(n) = lb_;
  qp.ub().head(n) = ub_;
  qp.lb().tail(r).setConstant(-kInf);
  qp.ub().tail(r).setConstant(kInf);
  auto& A = qp.A();
  A.topLeftCorner(m_, n) = C_;
  qp.bl().head(m_) = cl_;
  qp.bu().head(m_) = cu_;
  int row = m_;
  for (int j = 0; j < k; ++j) {
    const HqpLevel& h = levels_[static_cast<std::size_t>(j)];
    const int e = h.equality_rows();
    const int rj = h.inequality_rows();
    A.block(row, 0, e, n) = h.A_;
    qp.bl().segment(row, e) = h.frozen_;
    qp.bu().segment(row, e) = h.frozen_;
    row += e;
    A.block(row, 0, rj, n) = h.C_;
    qp.bl().segment(row, rj) = h.lo_ + h.slack_;
    qp.bu().segment(row, rj) = h.hi_ + h.slack_;
    row += rj;
  }
  A.block(row, 0, r, n) = l.C_;
  qp.bl().segment(row, r) = l.lo_;
  qp.bu().segment(row, r) = l.hi_;
}

Status HierarchicalQp::solve() noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  info_ = HqpInfo{};
  if (!ready_ || levels_.empty()) {
    info_.status = Status::invalid_input;
    return info_.status;
  }
  Status status = Status::optimal;
  for (int k = 0; k < levels(); ++k) {
    HqpLevel& l = levels_[static_cast<std::size_t>(k)];
    fill_level(k);
    const Status s = l.qp_.solve();
    info_.iterations += l.qp_.info().iterations;
    if (s != Status::optimal) {
      status = s;
      info_.failed_level = k;
      break;
    }
    const auto xk = l.qp_.x();
    const int r = l.inequality_rows();
    l.frozen_.noalias() = l.A_ * xk.head(n_);
    l.residual_ = l.frozen_ - l.b_;
    l.slack_ = xk.tail(r);
    x_ = xk.head(n_);
  }
  info_.status = status;
  info_.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return status;
}

}  // namespace imacatch::qp
