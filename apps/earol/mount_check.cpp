#include "mount_check.hpp"

#include <cmath>
#include <cstdio>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"

namespace earol::app {

namespace {

/// Where a level vehicle's specific force (+g along body z) points in the IMU frame.
Eigen::Vector3d up_in_imu(const VehicleConfig& vehicle, LidarMount mount) {
  LidarParams lidar = vehicle.lidar;
  lidar.mount = mount;
  return lidar.T_body_imu().linear().transpose() * Eigen::Vector3d::UnitZ();
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / kPi;
}

}  // namespace

MountCheck check_mount_at_rest(const std::vector<ImuSample>& samples, const VehicleConfig& vehicle) {
  MountCheck out;
  out.samples = static_cast<int>(samples.size());
  if (samples.size() < 20) {
    out.note = "too few IMU samples to check the mount";
    return out;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const ImuSample& s : samples) {
    if (!s.acc_imu.allFinite() || !s.gyro_imu.allFinite() || s.gyro_imu.norm() > 0.1 ||
        std::abs(s.acc_imu.norm() - kGravity) > 0.1 * kGravity) {
      out.note = "not at rest in the first second: mount not checked";
      return out;
    }
    mean += s.acc_imu;
  }
  out.angle_tilted_deg = angle_deg(mean, up_in_imu(vehicle, LidarMount::kTilted));
  out.angle_upright_deg = angle_deg(mean, up_in_imu(vehicle, LidarMount::kUpright));
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "gravity at rest is %.1f deg from a level tilted mount's and %.1f deg from an "
                "upright one's (%d samples)",
                out.angle_tilted_deg, out.angle_upright_deg, out.samples);
  out.note = buf;
  const bool tilted = out.angle_tilted_deg < 45.0, upright = out.angle_upright_deg < 45.0;
  if (tilted != upright) {
    out.conclusive = true;
    out.detected = tilted ? "tilted" : "upright";
  }
  return out;
}

void refuse_contradicting_mount(const MountCheck& check, LidarMount mount) {
  if (!check.conclusive) return;
  const std::string given = mount == LidarMount::kTilted ? "tilted" : "upright";
  if (given == check.detected) return;
  throw Error("the LiDAR mount '" + given + "' (--mount or the platform file) contradicts the IMU: " +
              check.note + "; pass --mount " + check.detected);
}

}  // namespace earol::app
