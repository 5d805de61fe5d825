#pragma once
// In-place pivoted Cholesky, shared by DenseQp's polish (double) and FaceRefinement (long
// double): P M Pᵀ = L Lᵀ with L in the lower triangle of M and P in perm (perm[i]: the original
// index of pivot i), stopping at the first pivot below rel_tol * r * max diag M (r = rows).
// Returns the rank. No allocation.
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace imacatch::qp::detail {

template <class Matrix>
int pivoted_cholesky(Eigen::Ref<Matrix> M, std::vector<int>& perm,
                     typename Matrix::Scalar rel_tol) noexcept {
  using Scalar = typename Matrix::Scalar;
  const auto r = static_cast<int>(M.rows());
  for (int i = 0; i < r; ++i) perm[static_cast<std::size_t>(i)] = i;
  const Scalar tol = rel_tol * r * std::max(M.diagonal().maxCoeff(), Scalar(0));
  for (int k = 0; k < r; ++k) {
    int piv = k;
    for (int i = k + 1; i < r; ++i) {
      if (M(i, i) > M(piv, piv)) piv = i;
    }
    if (!(M(piv, piv) > tol)) return k;
    if (piv != k) {
      M.row(k).swap(M.row(piv));
      M.col(k).swap(M.col(piv));
      std::swap(perm[static_cast<std::size_t>(k)], perm[static_cast<std::size_t>(piv)]);
    }
    const Scalar lkk = std::sqrt(M(k, k));
    M(k, k) = lkk;
    const int s = r - k - 1;
    if (s == 0) continue;
    M.col(k).tail(s) /= lkk;
    M.bottomRightCorner(s, s).noalias() -= M.col(k).tail(s) * M.col(k).tail(s).transpose();
  }
  return r;
}

}  // namespace imacatch::qp::detail
