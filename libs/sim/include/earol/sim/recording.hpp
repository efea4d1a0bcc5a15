#pragma once
/// \file
/// `record_flight`: the in-memory sensor recording of a kinematic flight, what the LIO
/// benchmarks and `earol record` use. Like a real flight it starts with the vehicle at rest
/// on level ground (the tilt auto-calibration needs it), then flies the path; the IMU runs
/// at its rate from the exact kinematics, the LiDAR casts every point from the pose at its
/// own time, and ground truth is the body pose.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "earol/core/platform.hpp"
#include "earol/core/sensor_data.hpp"
#include "earol/sim/flight_path.hpp"
#include "earol/sim/imu_sim.hpp"
#include "earol/sim/mid360.hpp"
#include "earol/sim/world.hpp"

namespace earol::sim {

struct GroundTruthPose {
  double stamp_s = 0.0;
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
};

struct Recording {
  std::vector<ImuSample> imu;                 ///< IMU frame, acceleration in m/s²
  std::vector<LidarScan> scans;               ///< LiDAR frame, per-point time offsets
  std::vector<GroundTruthPose> ground_truth;  ///< body frame in the world
  VehicleConfig vehicle;                      ///< what recorded it (mount, extrinsics, noise)
  double start_stamp_s = 0.0;                 ///< stamp of the first sample [s]
  double rest_s = 0.0;                        ///< initial rest on the ground [s]
  /// The true mount's tilt beyond `vehicle`'s nominal one (RecordConfig::mount_error_deg);
  /// `vehicle` itself stays nominal, as the config a user would hand the odometry [deg].
  double mount_error_deg = 0.0;
};

struct RecordConfig {
  double rest_s = 2.0;             ///< at rest on level ground before the path [s]
  double tail_rest_s = 0.5;        ///< at rest after landing [s]
  double start_stamp_s = 1000.0;   ///< stamp of t = 0 (ROS bags need stamps > 0) [s]
  double ground_truth_rate_hz = 100.0;  ///< [Hz]
  /// Returns above this world z are removed (paper: 1.5 m in the maze). NaN = the world's
  /// own WorldInfo::crop_above_m; 0 = off.
  double crop_above_m = std::numeric_limits<double>::quiet_NaN();
  bool imu_noise = true;           ///< false: the ideal IMU (tests)
  bool lidar_noise = true;         ///< false: no range noise
  std::uint64_t seed = 0;          ///< IMU noise and biases, scan pattern phase, range noise
  double max_duration_s = 0.0;     ///< stop after this much time (0 = whole path) [s]
  /// The LiDAR (and the IMU inside it) is mounted this much further tilted about the body y
  /// axis than `vehicle.lidar` says; positive tilts the sensor further (20° → 20° + X).
  /// The recording's `vehicle` stays nominal. Finite, |X| <= 10 [deg].
  double mount_error_deg = 0.0;
  ImuSimConfig imu;                ///< turn-on biases (its seed is derived from `seed`)
  Mid360Config lidar;              ///< pattern (its seed is derived from `seed`)
  /// Called with the fraction done (0…1) after each frame; may be empty.
  std::function<void(double)> progress;

  void validate() const;
};

/// Record the flight: rest → path → rest. Timestamps are start_stamp_s + t.
Recording record_flight(const World& world, const FlightPath& path, const VehicleConfig& vehicle,
                        const RecordConfig& config = {});

/// Receives a flight while it is recorded, sample by sample in time order, as a driver
/// publishes it: ground truth and IMU at their stamps, each scan once its last point is
/// taken (before the first IMU sample after its end stamp). Empty members are skipped.
struct RecordingSink {
  std::function<void(const ImuSample&)> imu;
  std::function<void(LidarScan&&)> scan;
  std::function<void(const GroundTruthPose&)> ground_truth;
};

/// record_flight without holding the recording: the same samples (bit for bit, same seed and
/// config), streamed to `sink` in time order, so a long flight needs memory for one scan only.
void stream_flight(const World& world, const FlightPath& path, const VehicleConfig& vehicle,
                   const RecordConfig& config, const RecordingSink& sink);

/// The state of the recorded flight at t (0 = start of the rest phase), as record_flight sees it.
KinematicState recorded_kinematics(const FlightPath& path, const RecordConfig& config, double t_s);

}  // namespace earol::sim
