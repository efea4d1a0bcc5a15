// record_flight: rest → path → rest, IMU at its rate, LiDAR frames, ground truth.
#include "earol/sim/recording.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "earol/core/error.hpp"
#include "rng.hpp"

namespace earol::sim {

void RecordConfig::validate() const {
  EAROL_CHECK(rest_s >= 0.0 && std::isfinite(rest_s), "record rest_s must be >= 0, got " << rest_s);
  EAROL_CHECK(tail_rest_s >= 0.0 && std::isfinite(tail_rest_s), "record tail_rest_s must be >= 0");
  EAROL_CHECK(start_stamp_s > 0.0 && std::isfinite(start_stamp_s),
              "record start_stamp_s must be positive (ROS bags reject stamp 0), got " << start_stamp_s);
  EAROL_CHECK(ground_truth_rate_hz > 0.0, "record ground_truth_rate_hz must be positive");
  EAROL_CHECK(std::isnan(crop_above_m) || crop_above_m >= 0.0,
              "record crop_above_m must be >= 0 (0 = off), got " << crop_above_m);
  EAROL_CHECK(max_duration_s >= 0.0, "record max_duration_s must be >= 0");
  EAROL_CHECK(std::isfinite(mount_error_deg) && std::abs(mount_error_deg) <= 10.0,
              "record mount_error_deg must be finite and within [-10, 10] deg, got " << mount_error_deg);
  imu.validate();
  lidar.validate();
}

KinematicState recorded_kinematics(const FlightPath& path, const RecordConfig& config, double t_s) {
  KinematicState k = path.evaluate(t_s - config.rest_s);
  k.t_s = t_s;
  return k;
}

Recording record_flight(const World& world, const FlightPath& path, const VehicleConfig& vehicle,
                        const RecordConfig& config) {
  // The stream, collected: one generator for both (test_stream_laps checks them bit for bit).
  Recording rec;
  rec.vehicle = vehicle;
  rec.start_stamp_s = config.start_stamp_s;
  rec.rest_s = config.rest_s;
  rec.mount_error_deg = config.mount_error_deg;
  RecordingSink sink;
  sink.imu = [&rec](const ImuSample& s) { rec.imu.push_back(s); };
  sink.scan = [&rec](LidarScan&& scan) { rec.scans.push_back(std::move(scan)); };
  sink.ground_truth = [&rec](const GroundTruthPose& g) { rec.ground_truth.push_back(g); };
  stream_flight(world, path, vehicle, config, sink);
  return rec;
}

void stream_flight(const World& world, const FlightPath& path, const VehicleConfig& vehicle,
                   const RecordConfig& config, const RecordingSink& sink) {
  vehicle.validate();
  config.validate();
  EAROL_CHECK(path.duration_s() > 0.0, "flight path is empty");
  double total_s = config.rest_s + path.duration_s() + config.tail_rest_s;
  if (config.max_duration_s > 0.0) total_s = std::min(total_s, config.max_duration_s);
  const double crop =
      std::isnan(config.crop_above_m) ? world.info().crop_above_m : config.crop_above_m;

  // The same generators, seeds and call order per stream as record_flight.
  ImuSimConfig imu_cfg = config.imu;
  imu_cfg.noise = config.imu_noise;
  imu_cfg.seed = detail::mix_seed(config.seed, 1);
  // The sensor as actually mounted (mount_error_deg); the IMU sits in the LiDAR housing.
  Eigen::Isometry3d T_body_lidar = vehicle.lidar.T_body_lidar();
  T_body_lidar.linear() = mount_error_rotation(config.mount_error_deg) * T_body_lidar.linear();
  ImuSimulator imu(vehicle.imu, T_body_lidar * vehicle.lidar.T_lidar_imu(), imu_cfg);
  const double imu_dt = 1.0 / vehicle.imu.rate_hz;
  const std::int64_t n_imu = static_cast<std::int64_t>(std::floor(total_s / imu_dt + 1e-9)) + 1;
  const double gt_dt = 1.0 / config.ground_truth_rate_hz;
  const std::int64_t n_gt = static_cast<std::int64_t>(std::floor(total_s / gt_dt + 1e-9)) + 1;

  LidarParams lidar = vehicle.lidar;
  if (!config.lidar_noise) lidar.range_noise_std_m = 0.0;
  Mid360Config mid_cfg = config.lidar;
  mid_cfg.seed = detail::mix_seed(config.seed, 2);
  mid_cfg.mount_error_deg = config.mount_error_deg;
  const Mid360 sensor(lidar, mid_cfg, vehicle.platform);
  const auto pose = [&](double t) {
    return Eigen::Isometry3d(recorded_kinematics(path, config, t).T_world_body() * T_body_lidar);
  };
  const double frame_s = sensor.frame_duration_s();
  const std::int64_t n_frames = static_cast<std::int64_t>(std::floor(total_s / frame_s + 1e-9));

  std::int64_t next_gt = 0, next_frame = 0;
  const auto emit_ground_truth_until = [&](double t_s) {
    for (; next_gt < n_gt && static_cast<double>(next_gt) * gt_dt <= t_s; ++next_gt) {
      const double t = static_cast<double>(next_gt) * gt_dt;
      const KinematicState k = recorded_kinematics(path, config, t);
      if (sink.ground_truth) {
        sink.ground_truth(GroundTruthPose{config.start_stamp_s + t, k.T_world_body(), k.v_world});
      }
    }
  };
  const auto emit_scans_ending_by = [&](double stamp_s) {
    for (; next_frame < n_frames; ++next_frame) {
      const double t0 = static_cast<double>(next_frame) * frame_s;
      // Stamps as a driver sees them: the scan is published once its end stamp has passed.
      if (config.start_stamp_s + t0 + frame_s > stamp_s) break;
      LidarScan scan = sensor.scan(world, pose, t0, crop);
      scan.stamp_s = config.start_stamp_s + t0;
      if (sink.scan) sink.scan(std::move(scan));
      if (config.progress) {
        config.progress(static_cast<double>(next_frame + 1) / static_cast<double>(n_frames));
      }
    }
  };
  for (std::int64_t i = 0; i < n_imu; ++i) {
    const double t = static_cast<double>(i) * imu_dt;
    ImuSample s = imu.measure(recorded_kinematics(path, config, t));
    s.stamp_s = config.start_stamp_s + t;
    emit_ground_truth_until(t);
    emit_scans_ending_by(s.stamp_s);
    if (sink.imu) sink.imu(s);
  }
  emit_ground_truth_until(std::numeric_limits<double>::infinity());
  emit_scans_ending_by(std::numeric_limits<double>::infinity());
}

}  // namespace earol::sim
