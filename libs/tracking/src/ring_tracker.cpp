// RingTracker: constant-velocity Kalman filter with χ² gating, loss and re-acquisition.
#include "earol/tracking/ring_tracker.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "earol/core/error.hpp"

namespace earol::tracking {

void RingTrackerConfig::validate() const {
  EAROL_CHECK(accel_noise_psd > 0.0 && std::isfinite(accel_noise_psd),
              "ring_tracker.accel_noise_psd must be positive, got " << accel_noise_psd);
  EAROL_CHECK(measurement_sigma_m > 0.0, "ring_tracker.measurement_sigma_m must be positive, got " << measurement_sigma_m);
  EAROL_CHECK(initial_velocity_sigma_mps > 0.0, "ring_tracker.initial_velocity_sigma_mps must be positive");
  EAROL_CHECK(gate_chi2 > 0.0, "ring_tracker.gate_chi2 must be positive, got " << gate_chi2);
  EAROL_CHECK(lost_after_s > 0.0, "ring_tracker.lost_after_s must be positive, got " << lost_after_s);
  EAROL_CHECK(confirm_detections >= 1, "ring_tracker.confirm_detections must be >= 1");
  EAROL_CHECK(reacquire_max_jump_m > 0.0, "ring_tracker.reacquire_max_jump_m must be positive");
}

const char* to_string(TrackerUpdate::Status status) {
  switch (status) {
    case TrackerUpdate::Status::kNoTrack: return "no track";
    case TrackerUpdate::Status::kAcquired: return "acquired";
    case TrackerUpdate::Status::kUpdated: return "updated";
    case TrackerUpdate::Status::kGated: return "gated";
    case TrackerUpdate::Status::kCoasting: return "coasting";
    case TrackerUpdate::Status::kLost: return "lost";
  }
  return "unknown";
}

namespace {
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

/// Constant-velocity transition and white-acceleration process noise over dt.
void cv_model(double dt, double q, Mat6& F, Mat6& Q) {
  F.setIdentity();
  F.block<3, 3>(0, 3) = dt * Eigen::Matrix3d::Identity();
  Q.setZero();
  Q.block<3, 3>(0, 0) = q * dt * dt * dt / 3.0 * Eigen::Matrix3d::Identity();
  Q.block<3, 3>(0, 3) = q * dt * dt / 2.0 * Eigen::Matrix3d::Identity();
  Q.block<3, 3>(3, 0) = Q.block<3, 3>(0, 3);
  Q.block<3, 3>(3, 3) = q * dt * Eigen::Matrix3d::Identity();
}
}  // namespace

RingTracker::RingTracker(const RingTrackerConfig& config) : config_(config) { config_.validate(); }

void RingTracker::reset() {
  has_track_ = false;
  detections_ = 0;
  estimate_ = TargetEstimate();
  estimate_.stamp_s = last_stamp_s_;
}

void RingTracker::start_track(Seconds stamp_s, const Eigen::Vector3d& z) {
  has_track_ = true;
  x_.head<3>() = z;
  x_.tail<3>().setZero();
  P_.setZero();
  P_.block<3, 3>(0, 0) = std::pow(config_.measurement_sigma_m, 2) * Eigen::Matrix3d::Identity();
  P_.block<3, 3>(3, 3) = std::pow(config_.initial_velocity_sigma_mps, 2) * Eigen::Matrix3d::Identity();
  detections_ = 1;
  last_detection_s_ = stamp_s;
}

void RingTracker::predict_to(Seconds stamp_s) {
  const double dt = stamp_s - last_stamp_s_;
  if (!has_track_ || dt <= 0.0) return;
  Mat6 F, Q;
  cv_model(dt, config_.accel_noise_psd, F, Q);
  x_ = F * x_;
  P_ = F * P_ * F.transpose() + Q;
}

void RingTracker::publish() {
  estimate_.stamp_s = last_stamp_s_;
  estimate_.p_world = x_.head<3>();
  estimate_.v_world = x_.tail<3>();
  estimate_.covariance = P_;
  estimate_.detections = has_track_ ? detections_ : 0;
  estimate_.tracked = has_track_ && detections_ >= config_.confirm_detections;
}

TrackerUpdate RingTracker::update(Seconds stamp_s, const RingDetectionResult& detections) {
  EAROL_CHECK(std::isfinite(stamp_s), "RingTracker::update: stamp is not finite");
  EAROL_CHECK(!has_stamp_ || stamp_s >= last_stamp_s_,
              "RingTracker::update: stamps must not decrease (" << stamp_s << " after " << last_stamp_s_ << ")");
  predict_to(stamp_s);
  last_stamp_s_ = stamp_s;
  has_stamp_ = true;
  TrackerUpdate out;

  const std::vector<RingDetection>& rings = detections.rings;
  if (!has_track_) {
    if (rings.empty()) {
      out.status = TrackerUpdate::Status::kNoTrack;
      publish();
      return out;
    }
    start_track(stamp_s, rings.front().center_world);
    out.status = TrackerUpdate::Status::kAcquired;
    publish();
    return out;
  }

  // Gate: the detection with the smallest Mahalanobis distance of the innovation.
  const Eigen::Matrix3d R = std::pow(config_.measurement_sigma_m, 2) * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d S = P_.block<3, 3>(0, 0) + R;
  const Eigen::LLT<Eigen::Matrix3d> S_llt(S);
  double best_m2 = std::numeric_limits<double>::infinity();
  int best = -1;
  for (std::size_t i = 0; i < rings.size(); ++i) {
    const Eigen::Vector3d y = rings[i].center_world - x_.head<3>();
    const double m2 = y.dot(S_llt.solve(y));
    if (m2 < best_m2) {
      best_m2 = m2;
      best = static_cast<int>(i);
    }
  }
  out.mahalanobis2 = best >= 0 ? best_m2 : 0.0;

  if (best >= 0 && best_m2 <= config_.gate_chi2) {
    // Kalman update with H = [I 0].
    const Eigen::Vector3d y = rings[static_cast<std::size_t>(best)].center_world - x_.head<3>();
    const Eigen::Matrix<double, 6, 3> K = P_.leftCols<3>() * S_llt.solve(Eigen::Matrix3d::Identity());
    x_ += K * y;
    Mat6 I_KH = Mat6::Identity();
    I_KH.leftCols<3>() -= K;
    P_ = I_KH * P_ * I_KH.transpose() + K * R * K.transpose();  // Joseph form
    P_ = 0.5 * (P_ + P_.transpose());
    ++detections_;
    last_detection_s_ = stamp_s;
    out.status = TrackerUpdate::Status::kUpdated;
    publish();
    return out;
  }

  // A tentative track that a far detection contradicts was a false start: restart on it.
  if (best >= 0 && detections_ < config_.confirm_detections &&
      (rings[static_cast<std::size_t>(best)].center_world - x_.head<3>()).norm() > config_.reacquire_max_jump_m) {
    start_track(stamp_s, rings[static_cast<std::size_t>(best)].center_world);
    out.status = TrackerUpdate::Status::kAcquired;
    publish();
    return out;
  }

  if (stamp_s - last_detection_s_ > config_.lost_after_s) {
    reset();
    out.status = TrackerUpdate::Status::kLost;
    // Re-acquire at once when this frame has a detection.
    if (!rings.empty()) {
      start_track(stamp_s, rings.front().center_world);
      out.status = TrackerUpdate::Status::kAcquired;
    }
    publish();
    return out;
  }
  out.status = best >= 0 ? TrackerUpdate::Status::kGated : TrackerUpdate::Status::kCoasting;
  publish();
  return out;
}

TrackerUpdate RingTracker::update(Seconds stamp_s, const std::optional<Eigen::Vector3d>& center_world) {
  RingDetectionResult r;
  if (center_world) {
    EAROL_CHECK(center_world->allFinite(), "RingTracker::update: detection is not finite");
    RingDetection d;
    d.center_world = *center_world;
    r.rings.push_back(d);
    r.status = RingDetectionResult::Status::kDetected;
  }
  return update(stamp_s, r);
}

TargetEstimate RingTracker::predict(Seconds stamp_s) const {
  TargetEstimate e = estimate_;
  if (!has_track_ || stamp_s <= last_stamp_s_) return e;
  Mat6 F, Q;
  cv_model(stamp_s - last_stamp_s_, config_.accel_noise_psd, F, Q);
  const Vec6 x = F * x_;
  e.stamp_s = stamp_s;
  e.p_world = x.head<3>();
  e.v_world = x.tail<3>();
  e.covariance = F * P_ * F.transpose() + Q;
  return e;
}

std::optional<RegionOfInterest> RingTracker::region_of_interest(Seconds stamp_s, double radius_m) const {
  if (!has_track_) return std::nullopt;
  RegionOfInterest roi;
  const TargetEstimate e = predict(stamp_s);
  roi.center_world = e.p_world;
  // Widen with the predicted position uncertainty (3σ of the largest axis).
  const double sigma = std::sqrt(e.covariance.block<3, 3>(0, 0).diagonal().maxCoeff());
  roi.radius_m = radius_m + 3.0 * sigma;
  return roi;
}

}  // namespace earol::tracking
