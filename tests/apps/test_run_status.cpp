// RunStatus (apps/earol/run_status.*): when an `earol lio` run counts as diverged or lost, and
// the counters it reports, on scan sequences whose answer is worked out here independently.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "earol/core/error.hpp"
#include "run_status.hpp"

namespace earol::app {
namespace {

using Status = lio::ScanResult::Status;

lio::ScanResult scan(double t, Status status) {
  lio::ScanResult r;
  r.stamp_s = t;
  r.status = status;
  return r;
}

OdometryState state(double position_std_m = 0.01, double speed_mps = 1.0,
                    double x_m = 0.0) {
  OdometryState s;
  s.covariance.setIdentity();
  s.covariance *= 1e-6;
  // Equal variances on x, y, z: √trace = position_std_m.
  for (int i = 0; i < 3; ++i) s.covariance(i, i) = position_std_m * position_std_m / 3.0;
  s.v_world = Eigen::Vector3d(speed_mps, 0.0, 0.0);
  s.T_world_body.translation() = Eigen::Vector3d(x_m, 2.0, 1.0);
  return s;
}

TEST(RunStatus, HealthyRunKeepsTrack) {
  RunStatus st;
  for (int k = 0; k < 100; ++k) st.record(scan(100.0 + 0.1 * k, Status::kUpdated), state());
  st.finish(100.0 + 0.1 * 99 + 0.05);
  EXPECT_FALSE(st.diverged());
  EXPECT_EQ(st.scans(), 100);
  EXPECT_EQ(st.scans_updated(), 100);
  EXPECT_EQ(st.scans_too_few_matches(), 0);
  EXPECT_NEAR(st.longest_time_without_update_s(), 0.1, 1e-9);
  EXPECT_TRUE(std::isnan(st.diverged_at_s()));
  EXPECT_EQ(run_stop_reason("", st), "end of recording");
}

TEST(RunStatus, GrowingCovarianceDivergesAtTheFirstScanPastTheBound) {
  RunStatusConfig cfg;
  cfg.max_time_without_update_s = 1e9;  // only the covariance bound can trigger
  RunStatus st(cfg);
  double expected_at = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 60; ++k) {
    const double t = 0.1 * k;
    const double std_m = 0.01 * std::exp(0.2 * k);  // IMU-only growth
    if (std::isnan(expected_at) && std_m > cfg.max_position_std_m) expected_at = t;
    st.record(scan(t, k < 5 ? Status::kUpdated : Status::kTooFewMatches), state(std_m));
  }
  ASSERT_FALSE(std::isnan(expected_at));
  EXPECT_TRUE(st.diverged());
  EXPECT_DOUBLE_EQ(st.diverged_at_s(), expected_at);
  EXPECT_NE(st.divergence().find("position std"), std::string::npos) << st.divergence();
  EXPECT_EQ(st.scans_too_few_matches(), 55);
  EXPECT_NEAR(st.longest_time_without_update_s(), 0.1 * 59 - 0.1 * 4, 1e-9);
  EXPECT_NE(run_stop_reason("", st).find("diverged"), std::string::npos);
}

TEST(RunStatus, SpeedAndDistanceBounds) {
  RunStatus fast;
  fast.record(scan(0.0, Status::kUpdated), state(0.01, 10.0));
  EXPECT_FALSE(fast.diverged());
  fast.record(scan(0.1, Status::kUpdated), state(0.01, 50.5));
  EXPECT_TRUE(fast.diverged());
  EXPECT_NE(fast.divergence().find("speed 50.5 m/s > 50 m/s"), std::string::npos)
      << fast.divergence();

  RunStatus far;
  far.record(scan(0.0, Status::kUpdated), state(0.01, 1.0, 3.0));
  far.record(scan(0.1, Status::kUpdated), state(0.01, 1.0, 3.0 + 9999.0));
  EXPECT_FALSE(far.diverged());
  far.record(scan(0.2, Status::kUpdated), state(0.01, 1.0, 3.0 + 10001.0));
  EXPECT_TRUE(far.diverged());
  EXPECT_NE(far.divergence().find("distance from the start"), std::string::npos);
}

TEST(RunStatus, LostTrackAfterTooLongWithoutAnUpdate) {
  RunStatus st;  // 5 s bound
  for (int k = 0; k <= 20; ++k) st.record(scan(0.1 * k, Status::kUpdated), state());
  // From 2.0 s on the scans match nothing; the first scan more than 5 s after 2.0 s trips it.
  double expected_at = std::numeric_limits<double>::quiet_NaN();
  for (int k = 21; k <= 100; ++k) {
    const double t = 0.1 * k;
    if (std::isnan(expected_at) && t - 2.0 > 5.0) expected_at = t;
    st.record(scan(t, k % 2 ? Status::kTooFewMatches : Status::kEmpty), state());
  }
  EXPECT_TRUE(st.diverged());
  EXPECT_DOUBLE_EQ(st.diverged_at_s(), expected_at);
  EXPECT_NE(st.divergence().find("lost track"), std::string::npos) << st.divergence();
  EXPECT_EQ(st.scans_too_few_matches() + st.scans_empty(), 80);
  EXPECT_NEAR(st.longest_time_without_update_s(), 10.0 - 2.0, 1e-9);
  // The reader's reason comes first.
  const std::string reason = run_stop_reason("bag.bag: truncated after chunk 3", st);
  EXPECT_EQ(reason.rfind("bag.bag: truncated after chunk 3; diverged", 0), 0u) << reason;
}

TEST(RunStatus, ScansThatStopArriveCountUpToTheEndOfTheData) {
  RunStatus st;
  for (int k = 0; k < 10; ++k) st.record(scan(0.1 * k, Status::kUpdated), state());
  st.finish(3.0);
  EXPECT_FALSE(st.diverged());
  EXPECT_NEAR(st.longest_time_without_update_s(), 3.0 - 0.9, 1e-9);
  st.finish(6.0);
  EXPECT_TRUE(st.diverged());
  EXPECT_NEAR(st.longest_time_without_update_s(), 6.0 - 0.9, 1e-9);
}

TEST(RunStatus, NoUpdateAtAllIsLost) {
  RunStatus st;
  for (int k = 0; k < 10; ++k) st.record(scan(0.1 * k, Status::kEmpty), state());
  EXPECT_FALSE(st.diverged());
  st.finish(1.0);
  EXPECT_TRUE(st.diverged());
  EXPECT_NE(st.divergence().find("no LiDAR update"), std::string::npos);
}

TEST(RunStatus, NonFiniteEstimateOrCovariance) {
  RunStatus a;
  OdometryState s = state();
  s.T_world_body.translation().x() = std::numeric_limits<double>::quiet_NaN();
  a.record(scan(0.0, Status::kUpdated), s);
  EXPECT_TRUE(a.diverged());
  EXPECT_NE(a.divergence().find("estimate is not finite"), std::string::npos);

  RunStatus b;
  s = state();
  s.covariance(4, 4) = std::numeric_limits<double>::infinity();
  b.record(scan(0.0, Status::kUpdated), s);
  EXPECT_TRUE(b.diverged());
  EXPECT_NE(b.divergence().find("covariance is not finite"), std::string::npos);
}

TEST(RunStatusConfig, ValidateNamesTheBadBound) {
  RunStatusConfig c;
  EXPECT_NO_THROW(c.validate());
  c.max_speed_mps = 0.0;
  EXPECT_THROW(c.validate(), Error);
  c = RunStatusConfig{};
  c.max_position_std_m = std::numeric_limits<double>::quiet_NaN();
  try {
    c.validate();
    FAIL() << "NaN bound accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("max_position_std_m"), std::string::npos);
  }
  EXPECT_THROW(RunStatus{c}, Error);
}

}  // namespace
}  // namespace earol::app
