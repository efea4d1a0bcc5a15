// RecordConfig::mount_error_deg: the recorded sensor is mounted X° further tilted than the
// vehicle config says. Checked against the closed-form mount on the data itself: the ground
// plane fitted to a resting scan in the LiDAR frame, and the resting specific force in the IMU
// frame, both against the up direction the tilted mount predicts.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/sim/recording.hpp"

namespace earol::sim {
namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / kPi;
}

/// Unit normal (towards the sensor) of the plane fitted to the points near the plane through
/// `n0`, `d0` (n·p + d = 0), refitted on a shrinking band: the data decide the normal, the
/// guess only picks which points are ground.
Eigen::Vector3d fit_ground_normal(const LidarScan& scan, Eigen::Vector3d n, double d) {
  for (const double band_m : {1.0, 0.3, 0.1, 0.05}) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> inliers;
    for (const LidarPoint& p : scan.points) {
      const Eigen::Vector3d x = p.position();
      if (x.norm() < 1.0 || x.norm() > 15.0) continue;  // airframe; grazing far returns
      if (std::abs(n.dot(x) + d) < band_m) inliers.push_back(x);
    }
    EXPECT_GT(inliers.size(), 500u) << "band " << band_m;
    if (inliers.size() < 3) return n;
    for (const Eigen::Vector3d& x : inliers) mean += x;
    mean /= static_cast<double>(inliers.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d& x : inliers) C += (x - mean) * (x - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    Eigen::Vector3d m = es.eigenvectors().col(0);
    if (m.dot(n) < 0.0) m = -m;
    n = m;
    d = -n.dot(mean);
  }
  return n;
}

struct RestView {
  Eigen::Vector3d ground_normal_lidar;  ///< fitted from the last resting scan
  Eigen::Vector3d f_imu;                ///< mean resting specific force, IMU frame
  Eigen::Vector3d up_lidar_nominal;     ///< world up in the LiDAR frame by the config's mount
  Eigen::Vector3d up_lidar_true;        ///< ... by the mount as recorded
};

RestView record_rest(double mount_error_deg) {
  World world;  // flat ground at z = 0 and nothing else
  const FlightPath path = FlightPath::builtin("open_field", 1);
  const VehicleConfig vehicle;
  RecordConfig cfg;
  cfg.seed = 3;
  cfg.max_duration_s = 1.0;  // inside the 2 s rest
  cfg.imu_noise = false;
  cfg.mount_error_deg = mount_error_deg;
  const Recording rec = record_flight(world, path, vehicle, cfg);
  EXPECT_DOUBLE_EQ(rec.mount_error_deg, mount_error_deg);
  // The recording's config stays the nominal mount.
  EXPECT_TRUE(rec.vehicle.lidar.T_body_lidar().isApprox(vehicle.lidar.T_body_lidar(), 1e-12));

  RestView v;
  const Eigen::Matrix3d R_world_body = rec.ground_truth.front().T_world_body.linear();
  const Eigen::Matrix3d R_nominal = vehicle.lidar.R_body_lidar();
  // The closed form, written out: the nominal R_y(−20°)·R_x(π) turned X° further about body y.
  const Eigen::Matrix3d R_true =
      Eigen::AngleAxisd(deg_to_rad(-20.0 - mount_error_deg), Eigen::Vector3d::UnitY()).toRotationMatrix() *
      Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d up_body = R_world_body.transpose() * Eigen::Vector3d::UnitZ();
  v.up_lidar_nominal = R_nominal.transpose() * up_body;
  v.up_lidar_true = R_true.transpose() * up_body;

  // Start from the nominal guess of where the ground is: n·p + d = 0 with d = the sensor's
  // height above the ground.
  const Eigen::Vector3d p_world_lidar =
      rec.ground_truth.front().T_world_body * vehicle.lidar.t_body_lidar;
  v.ground_normal_lidar = fit_ground_normal(rec.scans.back(), v.up_lidar_nominal, p_world_lidar.z());

  v.f_imu.setZero();
  for (const ImuSample& s : rec.imu) v.f_imu += s.acc_imu;
  v.f_imu /= static_cast<double>(rec.imu.size());
  return v;
}

TEST(MountError, NominalMountMatchesTheConfig) {
  const RestView v = record_rest(0.0);
  EXPECT_LT(angle_deg(v.ground_normal_lidar, v.up_lidar_nominal), 0.05);
  EXPECT_LT(angle_deg(v.f_imu, v.up_lidar_nominal), 0.02);
}

TEST(MountError, ScanAndImuSeeTheMountTiltedFurther) {
  for (const double x : {3.0, -5.0}) {
    SCOPED_TRACE(x);
    const RestView v = record_rest(x);
    // The closed form differs from the config by |X| ...
    ASSERT_NEAR(angle_deg(v.up_lidar_true, v.up_lidar_nominal), std::abs(x), 1e-9);
    // ... and the data follow the closed form, not the config.
    EXPECT_LT(angle_deg(v.ground_normal_lidar, v.up_lidar_true), 0.05);
    EXPECT_NEAR(angle_deg(v.ground_normal_lidar, v.up_lidar_nominal), std::abs(x), 0.05);
    EXPECT_LT(angle_deg(v.f_imu, v.up_lidar_true), 0.02);
    EXPECT_NEAR(angle_deg(v.f_imu, v.up_lidar_nominal), std::abs(x), 0.02);
  }
}

TEST(MountError, BadValuesAreRefused) {
  const World world;
  const FlightPath path = FlightPath::builtin("open_field", 1);
  const VehicleConfig vehicle;
  for (const double x : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                         10.5, -11.0}) {
    RecordConfig cfg;
    cfg.max_duration_s = 0.2;
    cfg.mount_error_deg = x;
    try {
      (void)record_flight(world, path, vehicle, cfg);
      ADD_FAILURE() << "mount_error_deg " << x << " accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("mount_error_deg"), std::string::npos) << e.what();
    }
  }
  RecordConfig edge;
  edge.mount_error_deg = -10.0;
  EXPECT_NO_THROW(edge.validate());
}

}  // namespace
}  // namespace earol::sim
