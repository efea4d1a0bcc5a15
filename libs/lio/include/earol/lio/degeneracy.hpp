#pragma once
/// \file
/// Degeneracy detection of EAROL Eq. (10)–(11) on the scan's information matrix JᵀR⁻¹J
/// (PAPER-NOTES "Degeneracy"): per 3×3 block (translation, rotation) the entropy
/// H = −Σγ_i ln γ_i of the normalised eigenvalues γ_i = λ_i/Σλ; a block with H < H_th is
/// degenerate along its eigenvectors with γ_i < θ_th, and P_degen = Σ v_i v_iᵀ over those
/// (embedded in the 6-D pose [δp, δθ]).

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
  Mat6 P_degen = Mat6::Zero();       ///< projector onto the degenerate pose directions
  Mat6 damping = Mat6::Zero();       ///< λ·P_degen, scaled per block
  std::vector<Vec6> directions;      ///< unit degenerate directions [δp; δθ]
  bool degenerate() const { return !directions.empty(); }
};

/// Entropy of normalised non-negative values (0·ln 0 = 0).
double eigenvalue_entropy(const Vec3& gamma);

/// Thresholds of the detection. The normalised eigenvalues only measure anisotropy: in a
/// long corridor the roll information is 100× below pitch and yaw (short lever arms) yet
/// roll is well constrained, so a direction is degenerate only when it is also weak in
/// absolute terms (its σ = 1/√λ above a floor).
struct DegeneracyOptions {
  double entropy_threshold = 0.9;     ///< H_th per block
  double gamma_threshold = 0.05;      ///< θ_th on γ_i
  double lambda = 10.0;               ///< damping relative to the block's largest eigenvalue
  double max_std_translation_m = 0.01;  ///< weaker than this is degenerate [m]
  double max_std_rotation_rad = 0.002;  ///< weaker than this is degenerate [rad]
};

inline DegeneracyOptions degeneracy_options(const Config& c) {
  DegeneracyOptions o;
  o.entropy_threshold = c.degeneracy_entropy_threshold;
  o.gamma_threshold = c.degeneracy_gamma_threshold;
  o.lambda = c.degeneracy_lambda;
  o.max_std_translation_m = c.degeneracy_max_std_translation_m;
  o.max_std_rotation_rad = c.degeneracy_max_std_rotation_rad;
  return o;
}

/// Analyses the pose block of the information matrix.
DegeneracyResult detect_degeneracy(const Mat6& information, const DegeneracyOptions& options);

/// DegenerateAxis bit flags of `directions` (pose frame given by R_body_pose, which maps the
/// translation and rotation parts into the body frame): each direction names the axis of
/// its largest component.
unsigned degenerate_axes(const std::vector<Vec6>& directions, const Mat3& R_body_translation,
                         const Mat3& R_body_rotation);

}  // namespace earol::lio
