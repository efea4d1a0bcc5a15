#pragma once
/// \file
/// The honest status of an `earol lio` run: how many scans found too few matches, the longest
/// stretch without a LiDAR update, and whether the estimate left plausible bounds (then the run
/// is `diverged` and `earol lio` exits with kExitFailure while still writing its outputs).

#include <string>

#include "earol/core/odometry_state.hpp"
#include "earol/lio/odometry.hpp"

namespace earol::app {

/// Bounds past which a LIO estimate is no longer believed. Defaults fit a small UAV: a
/// position std (√trace of the position covariance) of 10 m, 50 m/s, 10 km from the start
/// and 5 s of IMU propagation without any LiDAR update.
struct RunStatusConfig {
  double max_position_std_m = 10.0;
  double max_speed_mps = 50.0;
  double max_distance_m = 1.0e4;
  double max_time_without_update_s = 5.0;
  /// Throws earol::Error unless every bound is finite and > 0.
  void validate() const;
};

/// Collects a run's status from the odometry's scan callback (call record() for every scan).
class RunStatus {
 public:
  explicit RunStatus(RunStatusConfig config = {});

  void record(const lio::ScanResult& result, const OdometryState& state);
  /// The end of the data (last IMU stamp [s]): a LiDAR that stopped sending scans altogether
  /// counts as time without an update up to there.
  void finish(double end_stamp_s);

  int scans() const { return scans_; }
  int scans_updated() const { return scans_updated_; }
  int scans_too_few_matches() const { return scans_too_few_matches_; }
  int scans_empty() const { return scans_empty_; }
  /// Longest time from the last update (or the first scan) to a scan without one [s].
  double longest_time_without_update_s() const { return longest_without_update_s_; }
  /// Whether the estimate or its covariance left the bounds (or became non-finite).
  bool diverged() const { return diverged_; }
  /// Scan end time at which the run first left the bounds [s] (NaN if it did not).
  double diverged_at_s() const { return diverged_at_s_; }
  /// What left the bounds first, with its value and the bound ("" if nothing did).
  const std::string& divergence() const { return divergence_; }

 private:
  void fail(double stamp_s, const std::string& what);

  RunStatusConfig config_;
  int scans_ = 0, scans_updated_ = 0, scans_too_few_matches_ = 0, scans_empty_ = 0;
  bool have_reference_ = false;
  double first_stamp_s_ = 0.0;
  double reference_stamp_s_ = 0.0;  ///< last update, or the first scan before any update
  Eigen::Vector3d p_start_world_ = Eigen::Vector3d::Zero();
  double longest_without_update_s_ = 0.0;
  bool diverged_ = false;
  double diverged_at_s_;
  std::string divergence_;
};

/// `stop_reason` of a run: the reader's reason for stopping early (truncated file), then the
/// divergence if any, or "end of recording" when neither applies.
std::string run_stop_reason(const std::string& reader_stop_reason, const RunStatus& status);

}  // namespace earol::app
