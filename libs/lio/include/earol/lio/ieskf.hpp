#pragma once
/// \file
/// The iterated error-state Kalman update of FAST-LIO2 (Xu et al., T-RO 2022, Eq. 18), with
/// the prior term the EAROL paper's Eq. (13) leaves out (docs/paper-notes.md "IESKF update").
///
/// At iterate x^κ with δ = x^κ ⊟ x̂ (x̂, P̂ the propagated prior), J^κ = ∂((x^κ ⊞ Δ) ⊟ x̂)/∂Δ
/// and P^κ = (J^κ)⁻¹ P̂ (J^κ)⁻ᵀ, the step minimises ‖z + HΔ‖²_{R⁻¹} + ‖(J^κ)⁻¹δ + Δ‖²_{(P^κ)⁻¹}:
///   (HᵀR⁻¹H + (P^κ)⁻¹ + D) Δ = −(HᵀR⁻¹z + (P^κ)⁻¹ (J^κ)⁻¹ δ),
/// the information form FAST-LIO2 uses (18 × 18, never n × n). H touches only the six pose
/// columns, so the measurement enters as the 6 × 6 block HᵀR⁻¹H and the 6-vector HᵀR⁻¹z.
/// D is the optional degeneracy damping λ·P_degen of EAROL Eq. (11), applied to the step
/// only; the posterior (HᵀR⁻¹H + (P^κ)⁻¹)⁻¹ is undamped, so the covariance stays honest.
/// Along the degenerate directions the measurement is removed from both (UpdateDamping::
/// keep): a step held back by D while the covariance shrank by the scan's weak information
/// along it would claim a certainty the mean never got.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <type_traits>

#include "earol/lio/nav_state.hpp"
#include "earol/lio/point_to_plane.hpp"

namespace earol::lio {

/// The linearised measurement at one iterate: Σ HᵀWH and Σ HᵀWz over the matched points.
struct LinearizedMeasurement {
  Mat6 HtWH = Mat6::Zero();
  Vec6 HtWz = Vec6::Zero();
  int num_matches = 0;
  double sum_sq_weighted = 0.0;  ///< Σ w r² (for diagnostics)
  double weight_sum = 0.0;       ///< Σ w (the scale of HᵀWH, for the degeneracy test)
};

/// What the degeneracy test does to the update (EAROL Eq. (11), solution remapping).
struct UpdateDamping {
  Mat6 damping = Mat6::Zero();     ///< D = λ·P_degen, added to the step's system only
  /// Q = I − P_degen: the measurement enters as Q HᵀWH Q and Q HᵀWz, in the step AND in the
  /// posterior, so that along a direction the scan did not constrain neither the mean moves
  /// nor the covariance shrinks (the identity keeps the full measurement).
  Mat6 keep = Mat6::Identity();
};

struct IeskfResult {
  enum class Status { kConverged, kMaxIterations, kTooFewMatches };
  Status status = Status::kTooFewMatches;
  int iterations = 0;
  int num_matches = 0;
  Mat6 information = Mat6::Zero();  ///< HᵀR⁻¹H at the final iterate (pose block)
};

/// The block of J^κ's inverse: identity except Jr(δθ) on the attitude (exact for ⊞ = ·Exp).
inline Mat18 boxminus_jacobian_inverse(const Vec18& delta) {
  Mat18 Jinv = Mat18::Identity();
  Jinv.block<3, 3>(kR, kR) = so3::right_jacobian(delta.segment<3>(kR));
  return Jinv;
}

/// Runs the iteration. `measure(x, lin)` fills the linearisation at x and returns false to
/// abort (no usable matches); `damping(lin)` returns the UpdateDamping for the first
/// linearisation (or just the 6 × 6 step damping D, zero disables it), held fixed over the
/// iterations.
template <class Measure, class Damping>
IeskfResult iterated_update(NavState& x, Mat18& P, int max_iterations, double eps,
                            int min_matches, Measure&& measure, Damping&& damping) {
  IeskfResult result;
  const NavState x_prior = x;
  const Mat18 P_prior = P;
  UpdateDamping damp;
  LinearizedMeasurement lin;
  Mat18 A;
  for (int it = 0; it < max_iterations; ++it) {
    lin = LinearizedMeasurement{};
    if (!measure(x, lin) || lin.num_matches < min_matches) {
      if (it == 0) {
        result.status = IeskfResult::Status::kTooFewMatches;
        result.num_matches = lin.num_matches;
        return result;
      }
      break;
    }
    if (it == 0) {
      using Returned = std::decay_t<decltype(damping(lin))>;
      if constexpr (std::is_same_v<Returned, UpdateDamping>) {
        damp = damping(lin);
      } else {
        damp.damping = damping(lin);
      }
    }
    // With keep = I the products are exact: the undamped update is unchanged bit for bit.
    const Mat6 HtWH = damp.keep * lin.HtWH * damp.keep;
    const Vec6 HtWz = damp.keep * lin.HtWz;
    const Vec18 delta = x.boxminus(x_prior);
    const Mat18 Jinv = boxminus_jacobian_inverse(delta);
    const Mat18 P_k = Jinv * P_prior * Jinv.transpose();
    const Mat18 P_k_inv = P_k.ldlt().solve(Mat18::Identity());
    A = P_k_inv;
    A.topLeftCorner<6, 6>() += HtWH;
    Vec18 b = P_k_inv * (Jinv * delta);
    b.head<6>() += HtWz;
    Mat18 A_step = A;
    A_step.topLeftCorner<6, 6>() += damp.damping;
    const Vec18 step = -A_step.ldlt().solve(b);
    x = x.boxplus(step);
    result.iterations = it + 1;
    result.num_matches = lin.num_matches;
    result.information = lin.HtWH;
    P = A.ldlt().solve(Mat18::Identity());  // posterior at this iterate, undamped
    if (step.segment<6>(0).cwiseAbs().maxCoeff() < eps) {
      result.status = IeskfResult::Status::kConverged;
      break;
    }
    result.status = IeskfResult::Status::kMaxIterations;
  }
  P = 0.5 * (P + P.transpose());
  return result;
}

}  // namespace earol::lio
