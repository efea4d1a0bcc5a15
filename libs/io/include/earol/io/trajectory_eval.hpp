#pragma once
/// \file
/// Trajectory accuracy as `earol eval` reports it (docs/design.md, "Command-line and file
/// contracts"): timestamp association, ATE after SE(3) Umeyama alignment, z drift after a
/// first-pose position+yaw alignment, the same levelled by the estimator's own gravity
/// estimate after the resting start, RPE over travelled-distance segments. Eigen only.

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "earol/io/tum.hpp"

namespace earol::io {

/// Parameters of the evaluation.
struct EvalConfig {
  double max_dt_s = 0.01;   ///< association tolerance between est and ref stamps [s]
  double segment_m = 10.0;  ///< RPE segment length in travelled reference distance [m]
  /// The levelled z drift aligns at the first matched pose at least this long after the
  /// reference's start: the resting start of a recording (sim::RecordConfig::rest_s) [s].
  double rest_s = 2.0;
  /// Stamp the rest is counted from [s]; NaN: the first reference stamp. A caller that passes
  /// only part of the reference (io::ReferenceSelector) sets the stream's first stamp here.
  double reference_start_s = std::numeric_limits<double>::quiet_NaN();
  void validate() const;
};

/// Metrics of one estimated trajectory against a reference.
struct EvalResult {
  std::size_t matched_poses = 0;  ///< associated (est, ref) pairs
  double ate_rmse_m = 0.0;        ///< RMS position error after SE(3) Umeyama alignment [m]
  double ate_max_m = 0.0;         ///< max position error after the same alignment [m]
  double ate_mean_m = 0.0;        ///< mean position error after the same alignment [m]
  double z_drift_max_m = 0.0;  ///< max |z_est − z_ref| after first-pose position+yaw alignment [m]
  /// max |Δz| with every estimated pose levelled by the estimator's own gravity estimate at
  /// that pose (the rotation about a horizontal axis that takes it to −z), aligned in
  /// position and yaw at the first matched pose after the rest, over that pose and the later
  /// ones [m]. The vertical drift of an estimator whose output frame is not levelled (FAST-LIO2
  /// keeps the first IMU frame) measured the same way as one whose output is.
  double z_drift_max_m_levelled = 0.0;
  /// The same with every pose levelled by the estimator's last gravity estimate (the one
  /// nearest the last matched pose) [m]: the vertical consistency of the estimator's map frame
  /// once it knows its vertical, without the causal estimate of gravity before that (before
  /// the first yaw turn the accelerometer bias and the tilt of the map frame cannot be told
  /// apart).
  double z_drift_max_m_levelled_final = 0.0;
  double levelled_alignment_stamp_s = 0.0;  ///< stamp of that alignment pose [s]
  double rpe_trans_pct = 0.0;      ///< mean segment translation error / segment length [%]
  double rpe_rot_deg_per_m = 0.0;  ///< mean segment rotation error / segment length [deg/m]
  std::size_t rpe_segments = 0;    ///< segments that entered the RPE (0: path shorter than one)
  double ref_length_m = 0.0;       ///< travelled distance of the matched reference [m]
  double duration_s = 0.0;         ///< time span of the matched poses [s]
  Eigen::Isometry3d T_ref_est = Eigen::Isometry3d::Identity();  ///< the Umeyama alignment
};

/// The gravity vector an estimator holds in its own output frame at a stamp [m/s²].
struct StampedGravity {
  double stamp_s = 0.0;
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
};

/// Reads a gravity file: one `t gx gy gz` line per stamp (the frame of the TUM file it goes
/// with), `#` comments and blank lines allowed, stamps increasing. Throws earol::Error naming
/// the file and line for a missing file, a malformed line, a non-finite or zero vector, or
/// stamps that do not increase.
std::vector<StampedGravity> read_gravity(const std::string& path);
/// Parses gravity text; `origin` names the source in error messages.
std::vector<StampedGravity> parse_gravity(const std::string& text, const std::string& origin);
/// The text read_gravity() reads, full double precision.
std::string format_gravity(const std::vector<StampedGravity>& gravity);
/// Writes format_gravity() to `path`. Throws earol::Error when the file cannot be written.
void write_gravity(const std::string& path, const std::vector<StampedGravity>& gravity);

/// The rotation about a horizontal axis that takes the direction of `gravity` to −z (the
/// smallest one; it leaves the heading of a vector in the plane of gravity and z unchanged).
/// Throws earol::Error for a zero or non-finite vector and for gravity pointing up.
Eigen::Matrix3d levelling_rotation(const Eigen::Vector3d& gravity);

/// Index pairs (est, ref): each estimated pose with the reference pose nearest in time, when
/// within `max_dt_s`; each reference pose used at most once. Both inputs must be sorted.
std::vector<std::pair<std::size_t, std::size_t>> associate_poses(const std::vector<TumPose>& est,
                                                                 const std::vector<TumPose>& ref,
                                                                 double max_dt_s);

/// For a long streamed run: keeps, of a reference trajectory arriving in time order, only the
/// poses that associate_poses() would pair with the estimate stamps (also arriving in time
/// order), so memory grows with the estimates (10 Hz) instead of the reference (100 Hz or
/// more). associate_poses(est, kept()) pairs every estimate with the same reference pose as
/// associate_poses(est, full reference) does, so evaluate_trajectory() gives the same result.
/// A stamp is resolved once the first reference pose after it has arrived (or at finish()).
class ReferenceSelector {
 public:
  explicit ReferenceSelector(double max_dt_s = EvalConfig{}.max_dt_s);

  /// Next reference pose; stamps must increase. Throws earol::Error otherwise.
  void add_reference(const TumPose& pose);
  /// Next estimate stamp [s]; stamps must not decrease. Throws earol::Error otherwise.
  void add_estimate_stamp(double stamp_s);
  /// Resolves the stamps still waiting for a later reference pose; returns kept().
  const std::vector<TumPose>& finish();

  /// The reference poses selected so far, in time order.
  const std::vector<TumPose>& kept() const { return kept_; }
  /// Bytes held: the kept poses and the window of recent ones (capacities).
  std::size_t memory_bytes() const;

 private:
  struct Sample {
    std::uint64_t index;  ///< position in the full reference stream
    TumPose pose;
  };
  void resolve(bool final);
  /// Index in window_ of the last reference at or before t (0 if none is).
  std::size_t last_at_or_before(double t_s) const;

  double max_dt_s_;
  std::deque<Sample> window_;    ///< recent reference poses still needed
  std::deque<double> pending_;   ///< estimate stamps not yet resolved
  std::vector<TumPose> kept_;
  std::uint64_t next_index_ = 0;
  std::uint64_t last_kept_index_ = UINT64_MAX;  ///< "used" of associate_poses
  double last_estimate_s_ = -1e300;
};

/// Closed-form rigid alignment (Umeyama 1991, no scale): T minimising Σ|ref_i − T est_i|².
/// Needs ≥ 2 points; collinear points leave the rotation about their line at the SVD's choice.
Eigen::Isometry3d umeyama_se3(const std::vector<Eigen::Vector3d>& est,
                              const std::vector<Eigen::Vector3d>& ref);

/// All metrics. `est_gravity` is the estimator's gravity in the frame of `est`, each matched
/// pose takes the one nearest in time (within config.max_dt_s); empty: the estimate is
/// already levelled (gravity along −z, as earol's outputs are). Throws earol::Error when
/// fewer than 2 poses match, an input is empty, unsorted or not finite, or a matched pose has
/// no gravity stamp near it.
EvalResult evaluate_trajectory(const std::vector<TumPose>& est, const std::vector<TumPose>& ref,
                               const EvalConfig& config = {},
                               const std::vector<StampedGravity>& est_gravity = {});

/// An estimator's covariance of its pose error at a stamp: [δp (its output frame) [m],
/// δθ (body frame, right perturbation: R_true = R_est Exp(δθ)) [rad]].
struct StampedPoseCovariance {
  double stamp_s = 0.0;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
};

/// Consistency of an estimator's covariance: the normalised estimation error squared
/// ε = eᵀ Σ⁻¹ e of position (3 dof) and attitude (3 dof) per matched pose, with the estimate
/// aligned in position and yaw at the first matched pose after the rest (as the levelled z
/// drift; the error there is zero by construction, so what is measured is how the covariance
/// grows against how the error does). A consistent estimator has mean ε ≈ 3 and about 1 % of
/// the poses above the χ²₃ 99 % bound (11.34); over-confidence shows as larger figures.
struct NeesResult {
  std::size_t poses = 0;             ///< matched poses after the alignment pose
  double position_mean = 0.0;        ///< mean ε_p [1] (3 for a consistent estimator)
  double rotation_mean = 0.0;        ///< mean ε_θ [1]
  double position_median = 0.0;      ///< median ε_p [1] (2.37 for χ²₃)
  double rotation_median = 0.0;      ///< median ε_θ [1]
  double position_over_chi2_99_pct = 0.0;  ///< poses with ε_p > 11.34 [%] (1 % expected)
  double rotation_over_chi2_99_pct = 0.0;  ///< poses with ε_θ > 11.34 [%]
};

/// χ²₃ 99 % quantile.
inline constexpr double kChi2Dof3Quantile99 = 11.344866730144373;

/// NEES of `est` against `ref` with the covariance of every estimated pose (`est_cov`, the
/// same stamps as `est`). Throws earol::Error when a matched pose has no covariance within
/// max_dt_s, a covariance is not symmetric positive definite, or fewer than 2 poses match.
NeesResult evaluate_nees(const std::vector<TumPose>& est,
                         const std::vector<StampedPoseCovariance>& est_cov,
                         const std::vector<TumPose>& ref, const EvalConfig& config = {});

}  // namespace earol::io
