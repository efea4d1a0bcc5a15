// RingTracker: convergence on a constant-velocity target, gating, loss and re-acquisition,
// covariance consistency against the Kalman closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "earol/core/error.hpp"
#include "earol/tracking/ring_tracker.hpp"

namespace et = earol::tracking;
using Eigen::Vector3d;

TEST(RingTracker, ConvergesOnAConstantVelocityTarget) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.03);
  et::RingTracker tracker;
  const Vector3d p0(2.0, -1.0, 1.3), v(1.0, 0.4, 0.0);
  for (int k = 0; k <= 20; ++k) {
    const double t = 0.1 * k;
    const Vector3d z = p0 + v * t + Vector3d(noise(rng), noise(rng), noise(rng));
    const et::TrackerUpdate u = tracker.update(t, std::optional<Vector3d>(z));
    if (k == 0) EXPECT_EQ(u.status, et::TrackerUpdate::Status::kAcquired);
    else EXPECT_EQ(u.status, et::TrackerUpdate::Status::kUpdated) << k;
  }
  const earol::TargetEstimate& e = tracker.estimate();
  EXPECT_TRUE(e.tracked);
  EXPECT_EQ(e.detections, 21);
  EXPECT_LT((e.v_world - v).norm(), 0.2);  // 1 s after acquisition (10 Hz detections)
  EXPECT_LT((e.p_world - (p0 + 2.0 * v)).norm(), 0.05);
  EXPECT_NEAR(tracker.predict(2.5).p_world.x(), e.p_world.x() + 0.5 * e.v_world.x(), 1e-12);
}

TEST(RingTracker, OneStepMatchesTheKalmanClosedForm) {
  et::RingTrackerConfig cfg;
  et::RingTracker tracker(cfg);
  tracker.update(0.0, std::optional<Vector3d>(Vector3d(1, 2, 3)));
  tracker.update(0.1, std::optional<Vector3d>(Vector3d(1.1, 2, 3)));
  // Per axis (x): prior P0 = diag(σm², σv²); predict over dt then update with H = [1 0].
  const double dt = 0.1, q = cfg.accel_noise_psd, sm2 = std::pow(cfg.measurement_sigma_m, 2);
  const double sv2 = std::pow(cfg.initial_velocity_sigma_mps, 2);
  const double Ppp = sm2 + dt * dt * sv2 + q * dt * dt * dt / 3.0;
  const double Ppv = dt * sv2 + q * dt * dt / 2.0;
  const double Pvv = sv2 + q * dt;
  const double S = Ppp + sm2;
  const double kp = Ppp / S, kv = Ppv / S;
  const double y = 1.1 - 1.0;
  const earol::TargetEstimate& e = tracker.estimate();
  EXPECT_NEAR(e.p_world.x(), 1.0 + kp * y, 1e-12);
  EXPECT_NEAR(e.v_world.x(), kv * y, 1e-12);
  EXPECT_NEAR(e.covariance(0, 0), (1 - kp) * Ppp, 1e-12);
  EXPECT_NEAR(e.covariance(3, 3), Pvv - kv * Ppv, 1e-12);
  EXPECT_NEAR(e.covariance(0, 3), (1 - kp) * Ppv, 1e-12);
}

TEST(RingTracker, GatesOutliersLosesAndReacquires) {
  et::RingTrackerConfig cfg;
  et::RingTracker tracker(cfg);
  const Vector3d v(0.5, 0.0, 0.0);
  double t = 0.0;
  for (int k = 0; k < 15; ++k, t += 0.1) tracker.update(t, std::optional<Vector3d>(Vector3d(0, 0, 1) + v * t));
  ASSERT_TRUE(tracker.estimate().tracked);
  // A far outlier (another object) is gated out; the closest of several detections is fused.
  EXPECT_EQ(tracker.update(t, std::optional<Vector3d>(Vector3d(5, 5, 1))).status, et::TrackerUpdate::Status::kGated);
  t += 0.1;
  et::RingDetectionResult two;
  et::RingDetection far, near;
  far.center_world = Vector3d(-4, 2, 1);
  near.center_world = Vector3d(0, 0, 1) + v * t;
  two.rings = {far, near};
  EXPECT_EQ(tracker.update(t, two).status, et::TrackerUpdate::Status::kUpdated);
  EXPECT_LT((tracker.estimate().p_world - near.center_world).norm(), 0.05);
  // No detections: coasting, then lost after lost_after_s.
  int coasting = 0;
  et::TrackerUpdate u;
  do {
    t += 0.1;
    u = tracker.update(t, std::optional<Vector3d>());
    coasting += u.status == et::TrackerUpdate::Status::kCoasting;
  } while (u.status == et::TrackerUpdate::Status::kCoasting && coasting < 100);
  EXPECT_EQ(u.status, et::TrackerUpdate::Status::kLost);
  EXPECT_NEAR(coasting, cfg.lost_after_s / 0.1, 1.0);  // ±1 for the rounding of t
  EXPECT_FALSE(tracker.estimate().tracked);
  EXPECT_FALSE(tracker.has_track());
  EXPECT_FALSE(tracker.region_of_interest(t).has_value());
  // Re-acquisition elsewhere.
  t += 0.1;
  EXPECT_EQ(tracker.update(t, std::optional<Vector3d>(Vector3d(3, 3, 1))).status, et::TrackerUpdate::Status::kAcquired);
  EXPECT_FALSE(tracker.estimate().tracked);  // tentative until confirm_detections
  t += 0.1;
  EXPECT_EQ(tracker.update(t, std::optional<Vector3d>(Vector3d(3.01, 3, 1))).status, et::TrackerUpdate::Status::kUpdated);
  EXPECT_TRUE(tracker.estimate().tracked);
  ASSERT_TRUE(tracker.region_of_interest(t).has_value());
  EXPECT_LT((tracker.region_of_interest(t)->center_world - Vector3d(3.01, 3, 1)).norm(), 0.05);
}

TEST(RingTracker, TentativeFalseStartIsReplaced) {
  et::RingTracker tracker;
  tracker.update(0.0, std::optional<Vector3d>(Vector3d(10, 0, 1)));  // clutter
  EXPECT_EQ(tracker.update(0.1, std::optional<Vector3d>(Vector3d(0, 0, 1))).status, et::TrackerUpdate::Status::kAcquired);
  EXPECT_LT((tracker.estimate().p_world - Vector3d(0, 0, 1)).norm(), 1e-12);
}

TEST(RingTracker, BadInput) {
  et::RingTracker tracker;
  tracker.update(1.0, std::optional<Vector3d>(Vector3d(0, 0, 1)));
  EXPECT_THROW(tracker.update(0.5, std::optional<Vector3d>()), earol::Error);
  EXPECT_THROW(tracker.update(std::nan(""), std::optional<Vector3d>()), earol::Error);
  EXPECT_THROW(tracker.update(2.0, std::optional<Vector3d>(Vector3d(std::nan(""), 0, 0))), earol::Error);
  et::RingTrackerConfig bad;
  bad.gate_chi2 = -1.0;
  EXPECT_THROW(et::RingTracker{bad}, earol::Error);
}
