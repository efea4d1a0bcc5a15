#include "earol/nmpc/box_qp.hpp"

namespace earol::nmpc {

void solve_box_qp(const BoxQpMatrix& H, const Input& g, const Input& lo, const Input& hi,
                  Input& delta, std::array<bool, kInputDim>& free,
                  Eigen::LLT<BoxQpMatrix>& H_free_llt) {
  const auto objective = [&](const Input& d) { return 0.5 * d.dot(H * d) + g.dot(d); };
  delta = delta.cwiseMax(lo).cwiseMin(hi);
  for (int it = 0; it < 10; ++it) {
    const Input grad = g + H * delta;
    for (int i = 0; i < kInputDim; ++i) {
      const bool at_lo = delta(i) <= lo(i) + 1e-12 && grad(i) > 0.0;
      const bool at_hi = delta(i) >= hi(i) - 1e-12 && grad(i) < 0.0;
      free[i] = !(at_lo || at_hi);
    }
    BoxQpMatrix Hf = H;
    Input gf = grad;
    for (int i = 0; i < kInputDim; ++i) {
      if (free[i]) continue;
      Hf.row(i).setZero();
      Hf.col(i).setZero();
      Hf(i, i) = 1.0;
      gf(i) = 0.0;
    }
    H_free_llt.compute(Hf);
    if (gf.squaredNorm() < 1e-16) break;
    const Input step = -H_free_llt.solve(gf);
    // Armijo search along the projected arc.
    const double f0 = objective(delta);
    double alpha = 1.0;
    Input candidate = delta;
    bool accepted = false;
    for (int ls = 0; ls < 10; ++ls) {
      candidate = (delta + alpha * step).cwiseMax(lo).cwiseMin(hi);
      if (objective(candidate) <= f0 + 0.1 * grad.dot(candidate - delta)) {
        accepted = true;
        break;
      }
      alpha *= 0.5;
    }
    if (!accepted) break;
    const double change = (candidate - delta).cwiseAbs().maxCoeff();
    delta = candidate;
    if (change < 1e-10) break;
  }
}

}  // namespace earol::nmpc
