#pragma once
/// \file
/// Trajectory accuracy as `earol eval` reports it (DESIGN.md, "Command-line and file
/// contracts"): timestamp association, ATE after SE(3) Umeyama alignment, z drift after a
/// first-pose position+yaw alignment, RPE over travelled-distance segments. Eigen only.

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <utility>
#include <vector>

#include "earol/io/tum.hpp"

namespace earol::io {

/// Parameters of the evaluation.
struct EvalConfig {
  double max_dt_s = 0.01;   ///< association tolerance between est and ref stamps [s]
  double segment_m = 10.0;  ///< RPE segment length in travelled reference distance [m]
  void validate() const;
};

/// Metrics of one estimated trajectory against a reference.
struct EvalResult {
  std::size_t matched_poses = 0;  ///< associated (est, ref) pairs
  double ate_rmse_m = 0.0;        ///< RMS position error after SE(3) Umeyama alignment [m]
  double ate_max_m = 0.0;         ///< max position error after the same alignment [m]
  double ate_mean_m = 0.0;        ///< mean position error after the same alignment [m]
  double z_drift_max_m = 0.0;  ///< max |z_est − z_ref| after first-pose position+yaw alignment [m]
  double rpe_trans_pct = 0.0;      ///< mean segment translation error / segment length [%]
  double rpe_rot_deg_per_m = 0.0;  ///< mean segment rotation error / segment length [deg/m]
  std::size_t rpe_segments = 0;    ///< segments that entered the RPE (0: path shorter than one)
  double ref_length_m = 0.0;       ///< travelled distance of the matched reference [m]
  double duration_s = 0.0;         ///< time span of the matched poses [s]
  Eigen::Isometry3d T_ref_est = Eigen::Isometry3d::Identity();  ///< the Umeyama alignment
};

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

/// All metrics. Throws earol::Error when fewer than 2 poses match or an input is empty,
/// unsorted or not finite.
EvalResult evaluate_trajectory(const std::vector<TumPose>& est, const std::vector<TumPose>& ref,
                               const EvalConfig& config = {});

}  // namespace earol::io
