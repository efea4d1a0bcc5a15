#include "earol/traj/banded.hpp"

#include <algorithm>
#include <cmath>

#include "earol/core/error.hpp"

namespace earol::traj {

void BandedLu::resize(int n, int lower, int upper) {
  EAROL_CHECK(n >= 0 && lower >= 0 && upper >= 0,
              "BandedLu::resize: negative size or bandwidth (" << n << ", " << lower << ", "
                                                               << upper << ")");
  n_ = n;
  lower_ = lower;
  upper_ = upper;
  band_.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(lower + upper + 1), 0.0);
}

void BandedLu::set_zero() { std::fill(band_.begin(), band_.end(), 0.0); }

bool BandedLu::factorize() {
  for (int k = 0; k < n_; ++k) {
    const double pivot = (*this)(k, k);
    if (!(std::abs(pivot) > 1e-300) || !std::isfinite(pivot)) return false;
    const int i_end = std::min(k + lower_, n_ - 1);
    const int j_end = std::min(k + upper_, n_ - 1);
    for (int i = k + 1; i <= i_end; ++i) {
      double& l = (*this)(i, k);
      if (l == 0.0) continue;
      l /= pivot;
      for (int j = k + 1; j <= j_end; ++j) (*this)(i, j) -= l * (*this)(k, j);
    }
  }
  return true;
}

}  // namespace earol::traj
