#pragma once
/// \file
/// `BandedLu`: an n×n matrix with `lower` sub- and `upper` super-diagonals, factorised in
/// place as A = L·U (unit-diagonal L, no pivoting) in O(n·lower·upper), with solves for
/// A x = b and Aᵀ x = b. MINCO's system (EAROL §V-A, after GCOPTER) has leading principal
/// minors that stay non-singular for positive durations, which is why pivoting is not needed;
/// `factorize()` still checks every pivot and reports a singular matrix.

#include <Eigen/Core>
#include <vector>

namespace earol::traj {

class BandedLu {
 public:
  BandedLu() = default;

  /// Allocate an n×n zero matrix with the given bandwidths.
  void resize(int n, int lower, int upper);
  /// Reset every stored entry to zero (keeps the size).
  void set_zero();

  int size() const { return n_; }
  int lower() const { return lower_; }
  int upper() const { return upper_; }

  /// Entry (i, j); requires −lower ≤ j − i ≤ upper. Before factorize() this is A, after it
  /// the packed L (strictly below the diagonal) and U.
  double& operator()(int i, int j) { return band_[index(i, j)]; }
  double operator()(int i, int j) const { return band_[index(i, j)]; }

  /// In-place LU without pivoting. Returns false when a pivot is (numerically) zero.
  bool factorize();

  /// Solve A X = B in place (B has n rows, any number of columns). Requires factorize().
  template <typename Derived>
  void solve_in_place(Eigen::MatrixBase<Derived>& b) const;
  /// Solve Aᵀ X = B in place. Requires factorize(). This is the adjoint solve of MINCO's
  /// backward pass.
  template <typename Derived>
  void solve_transposed_in_place(Eigen::MatrixBase<Derived>& b) const;

 private:
  int index(int i, int j) const { return (j - i + lower_) * n_ + i; }

  int n_ = 0;
  int lower_ = 0;
  int upper_ = 0;
  std::vector<double> band_;  // (lower + upper + 1) diagonals of length n, diagonal-major
};

template <typename Derived>
void BandedLu::solve_in_place(Eigen::MatrixBase<Derived>& b) const {
  // Forward substitution with unit-diagonal L.
  for (int j = 0; j < n_; ++j) {
    const int i_end = std::min(j + lower_, n_ - 1);
    for (int i = j + 1; i <= i_end; ++i) {
      const double l = (*this)(i, j);
      if (l != 0.0) b.row(i) -= l * b.row(j);
    }
  }
  // Back substitution with U.
  for (int j = n_ - 1; j >= 0; --j) {
    b.row(j) /= (*this)(j, j);
    const int i_begin = std::max(0, j - upper_);
    for (int i = i_begin; i < j; ++i) {
      const double u = (*this)(i, j);
      if (u != 0.0) b.row(i) -= u * b.row(j);
    }
  }
}

template <typename Derived>
void BandedLu::solve_transposed_in_place(Eigen::MatrixBase<Derived>& b) const {
  // Aᵀ = Uᵀ Lᵀ: first Uᵀ y = b (forward), then Lᵀ x = y (backward).
  for (int j = 0; j < n_; ++j) {
    const int i_begin = std::max(0, j - upper_);
    for (int i = i_begin; i < j; ++i) {
      const double u = (*this)(i, j);
      if (u != 0.0) b.row(j) -= u * b.row(i);
    }
    b.row(j) /= (*this)(j, j);
  }
  for (int j = n_ - 1; j >= 0; --j) {
    const int i_end = std::min(j + lower_, n_ - 1);
    for (int i = j + 1; i <= i_end; ++i) {
      const double l = (*this)(i, j);
      if (l != 0.0) b.row(j) -= l * b.row(i);
    }
  }
}

}  // namespace earol::traj
