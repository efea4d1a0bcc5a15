#pragma once
/// \file
/// Raw sensor samples that cross module boundaries: IMU samples and LiDAR scans.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "earol/core/time.hpp"

namespace earol {

/// One IMU sample in the IMU frame, acceleration already in m/s² (convert g at the edge).
struct ImuSample {
  Seconds stamp_s = 0.0;                               ///< sample time [s]
  Eigen::Vector3d gyro_imu = Eigen::Vector3d::Zero();  ///< angular rate [rad/s]
  Eigen::Vector3d acc_imu = Eigen::Vector3d::Zero();   ///< specific force [m/s²]
};

/// One LiDAR return in the sensor frame. Float storage keeps a 20,000-point scan at 400 kB.
struct LidarPoint {
  float x = 0.0f;               ///< [m], sensor frame
  float y = 0.0f;               ///< [m]
  float z = 0.0f;               ///< [m]
  float intensity = 0.0f;       ///< reflectivity, 0–255 as the MID360 reports it
  float time_offset_s = 0.0f;   ///< time after the scan's start stamp [s]
  std::uint8_t line = 0;        ///< laser line (MID360: 0–3)
  std::uint8_t tag = 0;         ///< Livox tag byte, passed through

  Eigen::Vector3d position() const { return Eigen::Vector3d(x, y, z); }
};

/// A LiDAR frame: points with per-point time offsets after `stamp_s`.
struct LidarScan {
  Seconds stamp_s = 0.0;           ///< time of the first point [s]
  Seconds duration_s = 0.0;        ///< span of the frame (0.1 s for a 10 Hz MID360)
  std::vector<LidarPoint> points;  ///< in the LiDAR frame

  Seconds end_stamp_s() const { return stamp_s + duration_s; }
  bool empty() const { return points.empty(); }
};

}  // namespace earol
