#include "run_status.hpp"

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <limits>

#include "earol/core/error.hpp"

namespace earol::app {

namespace {

bool positive_finite(double v) { return std::isfinite(v) && v > 0.0; }

std::string format_exceeds(const char* what, double value, double bound, const char* unit) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s %.4g %s > %g %s", what, value, unit, bound, unit);
  return buf;
}

}  // namespace

void RunStatusConfig::validate() const {
  EAROL_CHECK(positive_finite(max_position_std_m),
              "run status: max_position_std_m must be > 0, got " << max_position_std_m);
  EAROL_CHECK(positive_finite(max_speed_mps),
              "run status: max_speed_mps must be > 0, got " << max_speed_mps);
  EAROL_CHECK(positive_finite(max_distance_m),
              "run status: max_distance_m must be > 0, got " << max_distance_m);
  EAROL_CHECK(positive_finite(max_time_without_update_s),
              "run status: max_time_without_update_s must be > 0, got "
                  << max_time_without_update_s);
}

RunStatus::RunStatus(RunStatusConfig config)
    : config_(config), diverged_at_s_(std::numeric_limits<double>::quiet_NaN()) {
  config_.validate();
}

void RunStatus::fail(double stamp_s, const std::string& what) {
  if (diverged_) return;
  diverged_ = true;
  diverged_at_s_ = stamp_s;
  divergence_ = what;
}

void RunStatus::record(const lio::ScanResult& result, const OdometryState& state) {
  using Status = lio::ScanResult::Status;
  ++scans_;
  const double t = result.stamp_s;
  const bool updated = result.status == Status::kUpdated || result.status == Status::kMapInitialised;
  if (result.status == Status::kTooFewMatches) ++scans_too_few_matches_;
  if (result.status == Status::kEmpty) ++scans_empty_;
  if (!have_reference_) {
    have_reference_ = true;
    reference_stamp_s_ = t;
    first_stamp_s_ = t;
    p_start_world_ = state.T_world_body.translation();
  }
  if (std::isfinite(t) && t > reference_stamp_s_) {
    longest_without_update_s_ = std::max(longest_without_update_s_, t - reference_stamp_s_);
  }
  if (updated) {
    ++scans_updated_;
    reference_stamp_s_ = t;
  }

  char at[80];
  std::snprintf(at, sizeof at, "%.2f s after the first scan (t=%.2f s): ", t - first_stamp_s_, t);
  if (!state.T_world_body.matrix().allFinite() || !state.v_world.allFinite()) {
    fail(t, std::string(at) + "the estimate is not finite");
    return;
  }
  if (!state.covariance.allFinite()) {
    fail(t, std::string(at) + "the covariance is not finite");
    return;
  }
  const double position_std_m = std::sqrt(std::max(0.0, state.covariance.block<3, 3>(0, 0).trace()));
  if (position_std_m > config_.max_position_std_m) {
    fail(t, at + format_exceeds("position std", position_std_m, config_.max_position_std_m, "m"));
  } else if (state.v_world.norm() > config_.max_speed_mps) {
    fail(t, at + format_exceeds("speed", state.v_world.norm(), config_.max_speed_mps, "m/s"));
  } else if ((state.T_world_body.translation() - p_start_world_).norm() > config_.max_distance_m) {
    fail(t, at + format_exceeds("distance from the start",
                                (state.T_world_body.translation() - p_start_world_).norm(),
                                config_.max_distance_m, "m"));
  } else if (!updated && t - reference_stamp_s_ > config_.max_time_without_update_s) {
    fail(t, at + format_exceeds("time without a LiDAR update", t - reference_stamp_s_,
                                config_.max_time_without_update_s, "s") +
                " (lost track)");
  }
}

void RunStatus::finish(double end_stamp_s) {
  if (scans_updated_ == 0 && std::isfinite(end_stamp_s) && end_stamp_s >= 0.0) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "no LiDAR update in the whole recording (%d scans)", scans_);
    fail(end_stamp_s, buf);
    return;
  }
  if (!have_reference_ || !std::isfinite(end_stamp_s) || end_stamp_s <= reference_stamp_s_) return;
  const double gap_s = end_stamp_s - reference_stamp_s_;
  longest_without_update_s_ = std::max(longest_without_update_s_, gap_s);
  if (gap_s > config_.max_time_without_update_s) {
    char at[80];
    std::snprintf(at, sizeof at, "%.2f s after the first scan (t=%.2f s): ",
                  end_stamp_s - first_stamp_s_, end_stamp_s);
    fail(end_stamp_s, at + format_exceeds("time without a LiDAR update", gap_s,
                                          config_.max_time_without_update_s, "s") +
                          " (lost track: no scans after the last update)");
  }
}

std::string run_stop_reason(const std::string& reader_stop_reason, const RunStatus& status) {
  std::string reason = reader_stop_reason;
  if (status.diverged()) {
    reason += (reason.empty() ? "" : "; ") + std::string("diverged ") + status.divergence();
  }
  return reason.empty() ? "end of recording" : reason;
}

}  // namespace earol::app
