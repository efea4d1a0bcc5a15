// Recordings: rest phase, crop, determinism, the moving target in the scans.
#include <gtest/gtest.h>

#include <cstring>

#include "earol/core/math.hpp"
#include "earol/sim/recording.hpp"
#include "earol/sim/target.hpp"

namespace earol::sim {
namespace {

RecordConfig short_config(std::uint64_t seed) {
  RecordConfig cfg;
  cfg.seed = seed;
  cfg.max_duration_s = 4.0;
  return cfg;
}

TEST(Recording, LayoutRestPhaseAndCrop) {
  const World world = World::builtin("maze");
  const FlightPath path = FlightPath::builtin("maze", 1);
  const VehicleConfig vehicle;
  const Recording rec = record_flight(world, path, vehicle, short_config(1));
  EXPECT_EQ(rec.imu.size(), 801u);
  EXPECT_EQ(rec.scans.size(), 40u);
  EXPECT_EQ(rec.ground_truth.size(), 401u);
  EXPECT_DOUBLE_EQ(rec.imu.front().stamp_s, rec.start_stamp_s);
  EXPECT_DOUBLE_EQ(rec.scans[3].stamp_s, rec.start_stamp_s + 0.3);
  // At rest for 2 s: the ground truth does not move, the IMU's gyro reads bias + noise only.
  for (const GroundTruthPose& g : rec.ground_truth) {
    if (g.stamp_s - rec.start_stamp_s > 2.0) break;
    EXPECT_LT((g.T_world_body.translation() - rec.ground_truth.front().T_world_body.translation()).norm(), 1e-12);
  }
  // The maze crops returns above 1.5 m in the world (paper); airframe returns stay.
  const Eigen::Isometry3d T_body_lidar = vehicle.lidar.T_body_lidar();
  std::size_t points = 0;
  for (const LidarScan& s : rec.scans) {
    points += s.points.size();
    const std::size_t gi = static_cast<std::size_t>(std::round((s.stamp_s - rec.start_stamp_s) * 100.0));
    const Eigen::Isometry3d T = rec.ground_truth[gi].T_world_body * T_body_lidar;
    for (const LidarPoint& p : s.points) {
      if (p.position().norm() < vehicle.lidar.blind_radius_m) continue;
      ASSERT_LT((T * p.position()).z(), 1.5 + 0.05);
    }
  }
  EXPECT_GT(points, 40u * 8000u);
}

TEST(Recording, SameSeedSameBytesOtherSeedOtherData) {
  const World world = World::builtin("maze");
  const FlightPath path = FlightPath::builtin("maze", 4);
  const VehicleConfig vehicle;
  const Recording a = record_flight(world, path, vehicle, short_config(4));
  const Recording b = record_flight(world, path, vehicle, short_config(4));
  const Recording c = record_flight(world, path, vehicle, short_config(5));
  ASSERT_EQ(a.imu.size(), b.imu.size());
  for (std::size_t i = 0; i < a.imu.size(); ++i) {
    ASSERT_EQ(std::memcmp(a.imu[i].acc_imu.data(), b.imu[i].acc_imu.data(), 3 * sizeof(double)), 0);
    ASSERT_EQ(std::memcmp(a.imu[i].gyro_imu.data(), b.imu[i].gyro_imu.data(), 3 * sizeof(double)), 0);
  }
  ASSERT_EQ(a.scans.size(), b.scans.size());
  for (std::size_t i = 0; i < a.scans.size(); ++i) {
    ASSERT_EQ(a.scans[i].points.size(), b.scans[i].points.size());
    for (std::size_t j = 0; j < a.scans[i].points.size(); ++j) {
      const LidarPoint& p = a.scans[i].points[j];
      const LidarPoint& q = b.scans[i].points[j];
      ASSERT_TRUE(p.x == q.x && p.y == q.y && p.z == q.z && p.intensity == q.intensity &&
                  p.time_offset_s == q.time_offset_s);
    }
  }
  EXPECT_NE(a.imu[10].acc_imu.x(), c.imu[10].acc_imu.x());
}

TEST(Recording, BadConfigIsAnError) {
  RecordConfig cfg;
  cfg.start_stamp_s = 0.0;
  EXPECT_THROW(cfg.validate(), Error);
  cfg = RecordConfig{};
  cfg.crop_above_m = -1.0;
  EXPECT_THROW(cfg.validate(), Error);
  EXPECT_THROW(record_flight(World{}, FlightPath{}, VehicleConfig{}, RecordConfig{}), Error);
}

TEST(Target, DrivesItsLoopAndIsSeenByTheLidar) {
  TargetConfig tc;
  tc.speed_mps = 1.5;
  const GroundTarget target = GroundTarget::random_loop(Eigen::Vector2d(6, 0), 3.0, 9, tc);
  double max_speed = 0.0;
  for (double t = 0.0; t < 30.0; t += 0.01) {
    const Eigen::Vector3d v_fd = (target.ring_center_world(t + 1e-4) - target.ring_center_world(t - 1e-4)) / 2e-4;
    max_speed = std::max(max_speed, v_fd.norm());
    if (t > 0.01) {
      EXPECT_NEAR(v_fd.norm(), target.velocity_world(t).norm(), 0.05);
    }
    EXPECT_NEAR(target.ring_center_world(t).z(), tc.ring_center_height_m, 1e-12);
  }
  EXPECT_LT(max_speed, 1.5 + 0.02);
  EXPECT_GT(max_speed, 1.4);
  TargetConfig fast = tc;
  fast.speed_mps = 2.0;
  EXPECT_THROW(GroundTarget({Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1)}, fast), Error);
  EXPECT_THROW(GroundTarget({Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0)}, tc), Error);

  // A LiDAR hovering at the loop's centre sees the ring and the chassis.
  World world;
  target.add_to(world);
  ASSERT_EQ(world.dynamic_count(), 3u);
  LidarParams lp;
  lp.mount = LidarMount::kUpright;
  Mid360Config mc;
  mc.airframe_returns = false;
  const Mid360 lidar(lp, mc);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(6, 0, 1.0);
  int ring_points = 0;
  for (int k = 0; k < 10; ++k) {
    const double t0 = 5.0 + 0.1 * k;
    const LidarScan s = lidar.scan(world, [&](double) { return T; }, t0);
    for (const LidarPoint& p : s.points) {
      const Eigen::Vector3d pw = T * p.position();
      const double t = t0 + p.time_offset_s;
      const Shape ring = world.dynamic_shape_at(2, t);
      if (std::abs(shape_distance(ring, pw)) < 0.08) ++ring_points;
    }
  }
  EXPECT_GT(ring_points, 20);
}

}  // namespace
}  // namespace earol::sim
