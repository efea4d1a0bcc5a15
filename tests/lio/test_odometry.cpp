// The odometry facade end to end on a short simulated maze flight (earol::sim), the
// streaming API at IMU rate, and bad input: NaN points, empty scans, out-of-order IMU,
// IMU gaps — counted, never a crash.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "earol/lio/odometry.hpp"
#include "earol/lio/run_recorder.hpp"
#ifdef EAROL_TEST_HAVE_SIM
#include "earol/sim/recording.hpp"
#endif

namespace earol::lio {
namespace {

Config config_for(const VehicleConfig& v, bool earol_mode) {
  Config c = earol_mode ? Config::earol() : Config::baseline();
  c.apply_vehicle(v);
  return c;
}

/// A level vehicle at rest: IMU samples of the mount `R_body_imu`.
ImuSample rest_sample(double t, const Mat3& R_body_imu) {
  ImuSample s;
  s.stamp_s = t;
  s.acc_imu = R_body_imu.transpose() * Vec3(0, 0, 9.81);
  s.gyro_imu = Vec3::Zero();
  return s;
}

TEST(Odometry, BadInputIsCountedNotFatal) {
  VehicleConfig v;
  Config c = config_for(v, true);
  Odometry odom(c);
  const Mat3 R_bi = c.T_body_imu.linear();
  double t = 100.0;
  for (int k = 0; k < 300; ++k, t += 0.005) odom.push_imu(rest_sample(t, R_bi));
  ASSERT_TRUE(odom.initialized());
  EXPECT_TRUE(odom.stats().rest_detected);
  // Out of order and duplicate IMU samples are rejected and counted.
  odom.push_imu(rest_sample(t - 0.5, R_bi));
  odom.push_imu(rest_sample(t - 0.005, R_bi));
  EXPECT_EQ(odom.stats().imu_out_of_order, 2);
  // NaN IMU values are rejected.
  ImuSample bad = rest_sample(t, R_bi);
  bad.acc_imu.x() = std::numeric_limits<double>::quiet_NaN();
  odom.push_imu(bad);
  EXPECT_EQ(odom.stats().imu_nonfinite, 1);
  // An empty scan only propagates.
  LidarScan empty;
  empty.stamp_s = t;
  empty.duration_s = 0.1;
  odom.push_scan(empty);
  // A scan of NaN points is empty after preprocessing; its NaNs are counted.
  LidarScan nan_scan;
  nan_scan.stamp_s = t + 0.1;
  nan_scan.duration_s = 0.1;
  for (int i = 0; i < 50; ++i) {
    LidarPoint p;
    p.x = std::numeric_limits<float>::quiet_NaN();
    p.y = 1.0f;
    nan_scan.points.push_back(p);
  }
  odom.push_scan(nan_scan);
  for (int k = 0; k < 60; ++k, t += 0.005) odom.push_imu(rest_sample(t, R_bi));
  EXPECT_EQ(odom.stats().scans_processed, 2);
  EXPECT_EQ(odom.stats().empty_scans, 2);
  EXPECT_EQ(odom.stats().nonfinite_points, 50);
  // A gap longer than max_imu_gap_s is reported and propagated across.
  t += 0.3;
  odom.push_imu(rest_sample(t, R_bi));
  EXPECT_EQ(odom.stats().imu_gaps, 1);
  EXPECT_NEAR(odom.stats().imu_max_gap_s, 0.305, 1e-9);
  {
    // One unknown acceleration over the gap moves position and velocity together: the
    // inflated covariance correlates them per axis (½·a·dt² and a·dt, correlation ≈ 1).
    const Eigen::Matrix<double, 18, 18>& P = odom.state().covariance;
    for (int i = 0; i < 3; ++i) {
      const double rho = P(kP + i, kV + i) / std::sqrt(P(kP + i, kP + i) * P(kV + i, kV + i));
      EXPECT_GT(rho, 0.95) << "axis " << i;
    }
  }
  // A clock jump re-anchors without propagating across it.
  t += 50.0;
  odom.push_imu(rest_sample(t, R_bi));
  EXPECT_EQ(odom.stats().clock_jumps, 1);
  const OdometryState s = odom.state();
  EXPECT_TRUE(s.T_world_body.matrix().allFinite());
  EXPECT_NEAR(s.stamp_s, t, 1e-9);
  // At rest the body stays where it started, level.
  EXPECT_LT(s.T_world_body.translation().norm(), 0.05);
  EXPECT_LT(std::abs(so3::roll_pitch_yaw(s.T_world_body.linear())(1)), 1e-3);
}

TEST(Odometry, ScanVoxelsAreTheCentroidsOfTheirReturns) {
  // A level sensor at rest over a floor 1 m below it, 2 cm range noise. With voxel_centroids
  // each 0.3 m voxel is the mean of its returns (brute force below), which averages the noise
  // down; with the first return the noise stays.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uxy(-1.5, 1.5), ut(0.0, 0.1);
  std::normal_distribution<double> noise(0.0, 0.02);
  LidarScan scan;
  scan.stamp_s = 101.5;
  scan.duration_s = 0.1;
  for (int i = 0; i < 6000; ++i) {
    LidarPoint p;
    p.x = static_cast<float>(uxy(rng));
    p.y = static_cast<float>(uxy(rng));
    p.z = static_cast<float>(-1.0 + noise(rng));
    p.time_offset_s = static_cast<float>(ut(rng));
    scan.points.push_back(p);
  }
  double rms[2] = {0.0, 0.0};
  for (const bool centroids : {false, true}) {
    Config c = Config::earol();
    c.T_body_imu = Eigen::Isometry3d::Identity();
    c.T_imu_lidar = Eigen::Isometry3d::Identity();
    c.adaptive_voxel = false;  // the voxel stays at filter_size_surf
    c.voxel_centroids = centroids;
    Odometry odom(c);
    double t = 100.0;
    for (; t < 101.4; t += 0.005) odom.push_imu(rest_sample(t, Mat3::Identity()));
    ASSERT_TRUE(odom.initialized());
    odom.push_scan(scan);
    for (; t < 101.8; t += 0.005) odom.push_imu(rest_sample(t, Mat3::Identity()));
    ASSERT_EQ(odom.stats().scans_processed, 1);
    // Brute force: the voxels of the returns and their means.
    std::map<std::array<long, 3>, std::pair<Vec3, int>> voxels;
    for (const LidarPoint& lp : scan.points) {
      const Vec3 q = lp.position();
      const std::array<long, 3> key = {std::lround(std::floor(q.x() / c.filter_size_surf)),
                                       std::lround(std::floor(q.y() / c.filter_size_surf)),
                                       std::lround(std::floor(q.z() / c.filter_size_surf))};
      auto& [sum, n] = voxels[key];
      if (n == 0) sum.setZero();
      sum += q;
      ++n;
    }
    const std::vector<Vec3>& kept = odom.last_scan_world();
    ASSERT_EQ(kept.size(), voxels.size()) << "one point per occupied voxel";
    double sq = 0.0;
    for (const Vec3& q : kept) {
      sq += square(q.z() + 1.0);
      if (!centroids) continue;
      const std::array<long, 3> key = {std::lround(std::floor(q.x() / c.filter_size_surf)),
                                       std::lround(std::floor(q.y() / c.filter_size_surf)),
                                       std::lround(std::floor(q.z() / c.filter_size_surf))};
      const auto it = voxels.find(key);
      ASSERT_NE(it, voxels.end());
      EXPECT_LT((q - it->second.first / it->second.second).norm(), 1e-4);  // float input
    }
    rms[centroids] = std::sqrt(sq / kept.size());
  }
  EXPECT_GT(rms[0], 0.015);  // the first return keeps the 2 cm noise
  EXPECT_LT(rms[0], 0.025);
  EXPECT_LT(rms[1], 0.3 * rms[0]) << "first return " << rms[0] << " m, centroid " << rms[1] << " m";
}

TEST(Odometry, ScansBeforeInitialisationAreSkipped) {
  VehicleConfig v;
  Odometry odom(config_for(v, false));
  LidarScan scan;
  scan.stamp_s = 1.0;
  scan.duration_s = 0.1;
  odom.push_scan(scan);
  EXPECT_EQ(odom.stats().scans_skipped_uninitialised, 1);
  EXPECT_EQ(odom.state().health, OdometryHealth::kInitializing);
}

#ifdef EAROL_TEST_HAVE_SIM
/// Runs a short maze flight and returns the final position error against ground truth.
double run_maze(bool earol_mode, int* scans, double* max_dt_state) {
  const sim::World world = sim::World::builtin("maze");
  const sim::FlightPath path = sim::FlightPath::builtin("maze", 1);
  VehicleConfig vehicle;
  sim::RecordConfig rc;
  rc.seed = 1;
  rc.max_duration_s = 6.0;
  const sim::Recording rec = sim::record_flight(world, path, vehicle, rc);
  Config c = config_for(rec.vehicle, earol_mode);
  const Eigen::Isometry3d& T0 = rec.ground_truth.front().T_world_body;
  c.initial_p_world_body = T0.translation();
  c.initial_yaw_rad = so3::roll_pitch_yaw(T0.linear())(2);
  Odometry odom(c);
  RunRecorder rr;
  rr.attach(odom);
  std::size_t next = 0;
  *max_dt_state = 0.0;
  for (const ImuSample& s : rec.imu) {
    while (next < rec.scans.size() && rec.scans[next].end_stamp_s() <= s.stamp_s) {
      odom.push_scan(rec.scans[next++]);
    }
    odom.push_imu(s);
    if (odom.initialized()) {
      *max_dt_state = std::max(*max_dt_state, std::abs(odom.state().stamp_s - s.stamp_s));
    }
  }
  *scans = odom.stats().scans_processed;
  EXPECT_FALSE(rr.diverged());
  // Compare the last pose with the ground truth nearest in time.
  const StampedBodyPose& last = rr.trajectory().back();
  double best = 1e9;
  Vec3 p_ref = Vec3::Zero();
  for (const sim::GroundTruthPose& g : rec.ground_truth) {
    if (std::abs(g.stamp_s - last.stamp_s) < best) {
      best = std::abs(g.stamp_s - last.stamp_s);
      p_ref = g.T_world_body.translation();
    }
  }
  EXPECT_LT(best, 0.01);
  return (last.T_world_body.translation() - p_ref).norm();
}

TEST(Odometry, ShortMazeFlightTracksGroundTruth) {
  for (const bool earol_mode : {false, true}) {
    int scans = 0;
    double max_dt = 0.0;
    const double err = run_maze(earol_mode, &scans, &max_dt);
    std::cout << (earol_mode ? "earol" : "baseline") << ": " << scans
              << " scans, final position error " << err << " m\n";
    EXPECT_GT(scans, 30);
    EXPECT_LT(err, 0.10);
    EXPECT_LT(max_dt, 1e-9);  // the state is always at the newest IMU stamp
  }
}
#endif

}  // namespace
}  // namespace earol::lio
