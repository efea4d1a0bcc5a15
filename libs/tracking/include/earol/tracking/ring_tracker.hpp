#pragma once
/// \file
/// `RingTracker`: constant-velocity Kalman filter on ring detections, with χ² gating, track
/// loss after a timeout and re-acquisition, producing core's `TargetEstimate` (what the yaw
/// planner's tracking term T(ψ) and the state machine read; EAROL section V-B).
///
/// State x = [p; v] in the world frame; white-acceleration (jerk-free) process noise with
/// spectral density q [m²/s³]: Q = q [dt³/3 I, dt²/2 I; dt²/2 I, dt I].

#include <Eigen/Core>
#include <optional>
#include <string>

#include "earol/core/target_estimate.hpp"
#include "earol/core/time.hpp"
#include "earol/tracking/ring_detector.hpp"

namespace earol::tracking {

/// Parameters of `RingTracker`.
struct RingTrackerConfig {
  double accel_noise_psd = 1.0;        ///< q of the white-acceleration model [m²/s³]
  double measurement_sigma_m = 0.04;   ///< detection centre noise, per axis [m]
  double initial_velocity_sigma_mps = 1.5;  ///< prior on v at acquisition (UGV max 1.5 m/s) [m/s]
  double gate_chi2 = 16.27;            ///< Mahalanobis² gate, 3 dof (99.9 %)
  double lost_after_s = 1.0;           ///< no accepted detection for this long → track lost [s]
  int confirm_detections = 2;          ///< detections before the track is reported as tracked
  double reacquire_max_jump_m = 3.0;   ///< while tentative, a new detection farther than this restarts [m]

  void validate() const;
};

/// Outcome of one tracker step.
struct TrackerUpdate {
  enum class Status {
    kNoTrack,       ///< nothing tracked and nothing detected
    kAcquired,      ///< a new (tentative) track started from a detection
    kUpdated,       ///< a detection was fused
    kGated,         ///< detections were rejected by the gate; prediction only
    kCoasting,      ///< no detection; prediction only
    kLost,          ///< the track timed out and was dropped
  };
  Status status = Status::kNoTrack;
  double mahalanobis2 = 0.0;  ///< of the fused (or best rejected) detection
};

const char* to_string(TrackerUpdate::Status status);

class RingTracker {
 public:
  explicit RingTracker(const RingTrackerConfig& config = RingTrackerConfig());

  const RingTrackerConfig& config() const { return config_; }

  /// One step at stamp_s with the detector's output (empty result = no detection). Picks
  /// the detection with the smallest Mahalanobis distance inside the gate. Stamps must not
  /// decrease (throws earol::Error otherwise).
  TrackerUpdate update(Seconds stamp_s, const RingDetectionResult& detections);
  /// Same with one measured centre.
  TrackerUpdate update(Seconds stamp_s, const std::optional<Eigen::Vector3d>& center_world);

  /// The current estimate predicted to stamp_s (does not change the filter).
  TargetEstimate predict(Seconds stamp_s) const;
  /// The estimate at the last update.
  const TargetEstimate& estimate() const { return estimate_; }
  bool has_track() const { return has_track_; }
  /// Region of interest for the detector around the prediction at stamp_s (nullopt without a track).
  std::optional<RegionOfInterest> region_of_interest(Seconds stamp_s, double radius_m = 2.0) const;

  void reset();

 private:
  void start_track(Seconds stamp_s, const Eigen::Vector3d& z);
  void predict_to(Seconds stamp_s);
  void publish();

  RingTrackerConfig config_;
  bool has_track_ = false;
  Seconds last_stamp_s_ = 0.0;
  bool has_stamp_ = false;
  Seconds last_detection_s_ = 0.0;
  Eigen::Matrix<double, 6, 1> x_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> P_ = Eigen::Matrix<double, 6, 6>::Identity();
  int detections_ = 0;
  TargetEstimate estimate_;
};

}  // namespace earol::tracking
