#pragma once
/// \file
/// Degeneracy detection of EAROL Eq. (10)–(11) on the scan's information matrix JᵀR⁻¹J
/// (docs/paper-notes.md "Degeneracy"). The information is divided by the sum of the residual
/// weights, so that the verdict is the geometry's and not the point count's (duplicating every
/// point changes nothing), and each 3×3 block is taken as its Schur complement (translation with
/// the rotation free, and back), so that translation–rotation coupling counts. Per block the
/// entropy H = −Σγ_i ln γ_i of the normalised eigenvalues γ_i = λ_i/Σλ; a block with
/// H < H_th is degenerate along its eigenvectors with γ_i < θ_th whose normalised
/// information is also below a floor, and P_degen = Σ v_i v_iᵀ over those (embedded in the
/// 6-D pose [δp, δθ]).

#include <Eigen/Core>
#include <vector>

#include "earol/lio/config.hpp"
#include "earol/lio/point_to_plane.hpp"

namespace earol::lio {

struct DegeneracyResult {
  double entropy_translation = 0.0;  ///< H of the translation block
  double entropy_rotation = 0.0;     ///< H of the rotation block
  Vec3 gamma_translation = Vec3::Zero();  ///< normalised eigenvalues, ascending
  Vec3 gamma_rotation = Vec3::Zero();
  Vec3 info_translation = Vec3::Zero();  ///< eigenvalues of the normalised Schur block, ascending
  Vec3 info_rotation = Vec3::Zero();     ///< the same for rotation [m²]
  Mat6 P_degen = Mat6::Zero();       ///< projector onto the degenerate pose directions
  Mat6 damping = Mat6::Zero();       ///< λ·P_degen, scaled per block
  std::vector<Vec6> directions;      ///< unit degenerate directions [δp; δθ]
  bool degenerate() const { return !directions.empty(); }
};

/// Entropy of normalised non-negative values (0·ln 0 = 0).
double eigenvalue_entropy(const Vec3& gamma);

/// Thresholds of the detection. The normalised eigenvalues γ only measure anisotropy: in a
/// long corridor the roll information is 100× below pitch and yaw (short lever arms) yet
/// roll is well constrained, so a direction is degenerate only when its information per unit
/// weight is also below a floor.
struct DegeneracyOptions {
  double entropy_threshold = 0.9;     ///< H_th per block
  double gamma_threshold = 0.05;      ///< θ_th on γ_i
  double lambda = 10.0;               ///< damping relative to the block's largest eigenvalue
  /// Translation: Σw(nᵀd)²/Σw below this, the share of the weight whose normals see along d.
  double min_info_translation = 0.0005;
  /// Rotation: Σw((p × Rᵀn)ᵀd)²/Σw below this, a mean squared lever arm about d [m²].
  double min_info_rotation_m2 = 0.05;
};

inline DegeneracyOptions degeneracy_options(const Config& c) {
  DegeneracyOptions o;
  o.entropy_threshold = c.degeneracy_entropy_threshold;
  o.gamma_threshold = c.degeneracy_gamma_threshold;
  o.lambda = c.degeneracy_lambda;
  o.min_info_translation = c.degeneracy_min_info_translation;
  o.min_info_rotation_m2 = c.degeneracy_min_info_rotation_m2;
  return o;
}

/// Analyses the pose block of the information matrix Σ w JJᵀ, `weight_sum` = Σ w over the
/// same residuals (0: nothing matched, every direction degenerate).
DegeneracyResult detect_degeneracy(const Mat6& information, double weight_sum,
                                   const DegeneracyOptions& options);

/// DegenerateAxis bit flags of `directions` (pose frame given by R_body_pose, which maps the
/// translation and rotation parts into the body frame): each direction names the axis of
/// its largest component.
unsigned degenerate_axes(const std::vector<Vec6>& directions, const Mat3& R_body_translation,
                         const Mat3& R_body_rotation);

}  // namespace earol::lio
