// stream_flight against record_flight (the in-memory reference), and FlightPath::repeated:
// continuity of the laps and their transfer, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "earol/core/error.hpp"
#include "earol/sim/recording.hpp"

namespace earol::sim {
namespace {

TEST(StreamFlight, SameSamplesAsRecordFlightInTimeOrder) {
  const World world = World::builtin("maze");
  const FlightPath path = FlightPath::builtin("maze", 3);
  const VehicleConfig vehicle;
  RecordConfig cfg;
  cfg.seed = 3;
  cfg.max_duration_s = 3.0;
  const Recording ref = record_flight(world, path, vehicle, cfg);
  std::vector<ImuSample> imu;
  std::vector<LidarScan> scans;
  std::vector<GroundTruthPose> gt;
  double last_imu_stamp = -1.0;
  bool order_ok = true;
  RecordingSink sink;
  sink.imu = [&](const ImuSample& s) {
    last_imu_stamp = s.stamp_s;
    imu.push_back(s);
  };
  sink.scan = [&](LidarScan&& s) {
    // Published after its end: no IMU sample after the end stamp has been delivered yet.
    if (last_imu_stamp >= s.end_stamp_s()) order_ok = false;
    scans.push_back(std::move(s));
  };
  sink.ground_truth = [&](const GroundTruthPose& g) { gt.push_back(g); };
  stream_flight(world, path, vehicle, cfg, sink);
  EXPECT_TRUE(order_ok);
  ASSERT_EQ(imu.size(), ref.imu.size());
  ASSERT_EQ(scans.size(), ref.scans.size());
  ASSERT_EQ(gt.size(), ref.ground_truth.size());
  for (std::size_t i = 0; i < imu.size(); ++i) {
    ASSERT_EQ(imu[i].stamp_s, ref.imu[i].stamp_s);
    ASSERT_EQ(std::memcmp(imu[i].acc_imu.data(), ref.imu[i].acc_imu.data(), 3 * sizeof(double)), 0);
    ASSERT_EQ(std::memcmp(imu[i].gyro_imu.data(), ref.imu[i].gyro_imu.data(), 3 * sizeof(double)), 0);
  }
  for (std::size_t j = 0; j < scans.size(); ++j) {
    ASSERT_EQ(scans[j].stamp_s, ref.scans[j].stamp_s);
    ASSERT_EQ(scans[j].points.size(), ref.scans[j].points.size());
    for (std::size_t k = 0; k < scans[j].points.size(); ++k) {
      ASSERT_EQ(scans[j].points[k].position(), ref.scans[j].points[k].position());
    }
  }
  for (std::size_t i = 0; i < gt.size(); ++i) {
    ASSERT_EQ(gt[i].stamp_s, ref.ground_truth[i].stamp_s);
    ASSERT_TRUE(gt[i].T_world_body.isApprox(ref.ground_truth[i].T_world_body, 0.0));
  }
}

TEST(RepeatedPath, LapsAreContinuousAndRepeatTheLap) {
  const FlightPath lap = FlightPath::builtin("outdoor", 1);
  const double T = lap.duration_s();
  const double transfer_s = 6.0;
  const FlightPath three = FlightPath::repeated(lap, 3, transfer_s);
  EXPECT_NEAR(three.duration_s(), 3.0 * T + 2.0 * transfer_s, 1e-9);
  // Lap k replays the lap at an offset (yaw up to multiples of 2π).
  for (int k = 0; k < 3; ++k) {
    const double t0 = k * (T + transfer_s);
    for (double u : {0.0, 0.3 * T, 0.71 * T, T}) {
      const KinematicState a = lap.evaluate(u);
      const KinematicState b = three.evaluate(t0 + u);
      EXPECT_LT((a.p_world - b.p_world).norm(), 1e-9) << "lap " << k << " at " << u;
      EXPECT_LT((a.v_world - b.v_world).norm(), 1e-9);
      EXPECT_LT((a.R_world_body.transpose() * b.R_world_body - Eigen::Matrix3d::Identity()).norm(), 1e-9);
    }
  }
  // Continuity: position, velocity, acceleration and attitude do not jump anywhere (a C³
  // path sampled at 1 ms moves by at most v_max·dt, its attitude by at most ω_max·dt).
  KinematicState prev = three.evaluate(0.0);
  double max_dp = 0.0, max_dv = 0.0, max_dR = 0.0;
  for (double t = 1e-3; t <= three.duration_s(); t += 1e-3) {
    const KinematicState k = three.evaluate(t);
    max_dp = std::max(max_dp, (k.p_world - prev.p_world).norm());
    max_dv = std::max(max_dv, (k.v_world - prev.v_world).norm());
    max_dR = std::max(max_dR, Eigen::AngleAxisd(prev.R_world_body.transpose() * k.R_world_body).angle());
    prev = k;
  }
  EXPECT_LT(max_dp, 5e-3);   // < 5 m/s
  EXPECT_LT(max_dv, 5e-3);   // < 5 m/s²
  EXPECT_LT(max_dR, 3e-3);   // < 3 rad/s
  // In the transfer the vehicle stays on the ground (z of the landing).
  const double z_ground = lap.evaluate(T).p_world.z();
  for (double u = 0.0; u <= transfer_s; u += 0.5) {
    EXPECT_NEAR(three.evaluate(T + u).p_world.z(), z_ground, 1e-9);
  }
  // laps = 1 is the lap itself.
  EXPECT_DOUBLE_EQ(FlightPath::repeated(lap, 1).duration_s(), T);
}

TEST(RepeatedPath, BadInputThrows) {
  const FlightPath lap = FlightPath::builtin("maze", 0);
  EXPECT_THROW(FlightPath::repeated(lap, 0), Error);
  EXPECT_THROW(FlightPath::repeated(lap, 2, 0.0), Error);
  EXPECT_THROW(FlightPath::repeated(lap, 2, std::nan("")), Error);
  EXPECT_THROW(FlightPath::repeated(FlightPath(), 2), Error);
  // A path that does not end at rest cannot be repeated continuously.
  std::vector<Eigen::Matrix<double, 3, 4>> p(2, Eigen::Matrix<double, 3, 4>::Zero());
  p[1](0, 0) = 1.0;
  p[1](0, 1) = 0.5;  // still moving at the end
  const FlightPath moving = FlightPath::from_knots({0.0, 2.0}, p, {Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero()});
  EXPECT_THROW(FlightPath::repeated(moving, 2), Error);
}

}  // namespace
}  // namespace earol::sim
