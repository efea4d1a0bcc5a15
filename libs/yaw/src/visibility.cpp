#include "earol/yaw/visibility.hpp"

#include <cmath>

#include "earol/core/so3.hpp"
#include "earol/yaw/angles.hpp"

namespace earol::yaw {

MountVisibility::MountVisibility(const LidarParams& lidar)
    : lidar_(lidar),
      T_body_lidar_(lidar.T_body_lidar()),
      min_el_rad_(deg_to_rad(lidar.min_elevation_deg)),
      max_el_rad_(deg_to_rad(lidar.max_elevation_deg)),
      min_range_m_(std::max(lidar.min_range_m, lidar.blind_radius_m)),
      max_range_m_(lidar.max_range_m) {
  lidar_.validate();
}

Eigen::Vector3d MountVisibility::p_lidar(const Eigen::Vector3d& p_rel_world, double yaw_rad) const {
  // Level flight: R_world_body = R_z(ψ).
  const Eigen::Vector3d p_body = so3::rot_z(yaw_rad).transpose() * p_rel_world;
  return T_body_lidar_.inverse() * p_body;
}

double MountVisibility::sensor_elevation_rad(const Eigen::Vector3d& p_rel_world,
                                             double yaw_rad) const {
  const Eigen::Vector3d p = p_lidar(p_rel_world, yaw_rad);
  return std::atan2(p.z(), std::hypot(p.x(), p.y()));
}

bool MountVisibility::is_visible(const Eigen::Vector3d& p_rel_world, double yaw_rad) const {
  const Eigen::Vector3d p = p_lidar(p_rel_world, yaw_rad);
  const double r = p.norm();
  if (!(r >= min_range_m_ && r <= max_range_m_)) return false;
  const double el = std::atan2(p.z(), std::hypot(p.x(), p.y()));
  return el >= min_el_rad_ && el <= max_el_rad_;
}

double MountVisibility::fov_offset_rad(const Eigen::Vector3d& p_rel_world, double yaw_rad) {
  return angle_diff(heading_of(p_rel_world.x(), p_rel_world.y()), yaw_rad);
}

std::vector<double> MountVisibility::visible_yaws(const Eigen::Vector3d& p_rel_world,
                                                  double resolution_rad) const {
  EAROL_CHECK(resolution_rad > 0.0, "visible_yaws resolution must be positive");
  std::vector<double> out;
  const int n = static_cast<int>(std::ceil(2.0 * kPi / resolution_rad));
  for (int k = 0; k < n; ++k) {
    const double yaw = -kPi + k * resolution_rad;
    if (is_visible(p_rel_world, yaw)) out.push_back(yaw);
  }
  return out;
}

bool MountVisibility::body_elevation_band(double azimuth_body_rad, double& lo_rad,
                                          double& hi_rad) const {
  // The band's edges in the body frame at this azimuth: scan elevation finely, then refine each
  // edge by bisection on the sensor elevation (a continuous function of body elevation).
  const Eigen::Matrix3d R_lidar_body = T_body_lidar_.linear().transpose();
  auto inside = [&](double el) {
    const Eigen::Vector3d d_body(std::cos(el) * std::cos(azimuth_body_rad),
                                 std::cos(el) * std::sin(azimuth_body_rad), std::sin(el));
    const Eigen::Vector3d d = R_lidar_body * d_body;
    const double e = std::atan2(d.z(), std::hypot(d.x(), d.y()));
    return e >= min_el_rad_ && e <= max_el_rad_;
  };
  constexpr int kSteps = 720;
  bool found = false;
  double first = 0.0, last = 0.0;
  for (int k = 0; k <= kSteps; ++k) {
    const double el = -0.5 * kPi + kPi * k / kSteps;
    if (inside(el)) {
      if (!found) first = el;
      found = true;
      last = el;
    }
  }
  if (!found) return false;
  auto refine = [&](double in, double out) {
    for (int it = 0; it < 50; ++it) {
      const double mid = 0.5 * (in + out);
      (inside(mid) ? in : out) = mid;
    }
    return in;
  };
  const double step = kPi / kSteps;
  lo_rad = first > -0.5 * kPi ? refine(first, first - step) : first;
  hi_rad = last < 0.5 * kPi ? refine(last, last + step) : last;
  return true;
}

}  // namespace earol::yaw
