#pragma once
/// \file
/// `Mid360`: the Livox MID360 as a ray caster.
///
/// Scan-pattern model (earol's, documented here; Livox does not publish theirs). The MID360
/// fires `points_per_second` shots at a fixed rate over `lines` (4) laser channels. Shot k at
/// time t_k = k / points_per_second has
///   azimuth   φ_k = 2π·f_rot·t_k + 2π·line/lines              (f_rot = frame_rate: one turn a frame)
///   elevation θ_k = θ_min + (θ_max − θ_min)·(line + tri(f_el·t_k + line·0.25 + phase)) / lines
/// with tri the unit triangle wave (uniform in elevation) and f_el = f_rot·cycles_per_turn
/// where cycles_per_turn is irrational (default 61.8034 = 100/φ): every turn the zig-zag of a
/// line lands between the previous ones, so a frame is a sparse zig-zag over the whole
/// 360° × [−7°, 52°] band and the covered fraction of the FOV grows with integration time,
/// as the real sensor's non-repetitive rosette does. The pattern is a function of absolute
/// time and the seed (its phase), so frames are reproducible and independent of call order.
///
/// Each shot is cast from the sensor pose at its own time (motion distortion), hits the
/// airframe first where the airframe is in the way (returns inside the blind radius, as a real
/// MID360 under a drone reports), gets Gaussian range noise, an intensity from the surface
/// reflectivity and the incidence angle, and is dropped outside [min_range, max_range].

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <vector>

#include "earol/core/platform.hpp"
#include "earol/core/sensor_data.hpp"
#include "earol/sim/world.hpp"

namespace earol::sim {

struct Mid360Config {
  int lines = 4;                               ///< laser channels
  double cycles_per_turn = 61.803398874989;    ///< elevation zig-zags per azimuth turn (irrational)
  double pose_interval_s = 1e-4;  ///< pose sampled this often and interpolated (0 = every shot) [s]
  bool airframe_returns = true;   ///< rays hit the vehicle's own arms and landing gear
  /// The true mount tilted this much further about body y than LidarParams says (placing
  /// the airframe in the sensor frame; the caller poses the sensor) [deg].
  double mount_error_deg = 0.0;
  std::uint64_t seed = 0;         ///< range noise and pattern phase

  void validate() const;
};

/// Rotation taking the nominal mount to one tilted `mount_error_deg` further about the body
/// y axis, the axis of the nominal 20° tilt: R_body_lidar_true = this · R_body_lidar_nominal.
Eigen::Matrix3d mount_error_rotation(double mount_error_deg);

/// Ground truth of a scan, one entry per returned point in the order of `LidarScan::points`:
/// the object the ray hit (`RayHit::object_id`: World::kGroundId, World::kPointCloudId, a
/// static shape index, World::kDynamicIdBase + k, or kAirframeId for the vehicle's own
/// arms and landing gear) and the world z of the return (range noise included), which is
/// what the crop tests.
struct ScanTruth {
  std::vector<int> object_id;
  std::vector<float> hit_z_world;
};

/// Object id of returns from the vehicle's own airframe (distinct from every World id).
inline constexpr int kAirframeId = -3;

class Mid360 {
 public:
  using PoseFunction = std::function<Eigen::Isometry3d(double t_s)>;

  /// `platform` sizes the airframe (arms, landing gear) that the sensor sees.
  Mid360(const LidarParams& lidar, const Mid360Config& config = {},
         const PlatformParams& platform = {});

  /// One frame of duration 1/frame_rate starting at t_start_s. T_world_lidar(t) is the true
  /// sensor pose. Points are in the LiDAR frame at their own time, stamped relative to
  /// t_start_s. crop_above_m > 0 drops returns whose world z exceeds it (the paper's maze
  /// setting); airframe returns are never cropped. `truth` (optional) receives the label of
  /// every returned point. The range noise of shot k is drawn whether or not the shot returns
  /// or is cropped, so the noise of a point does not depend on the crop (see crop_scan).
  LidarScan scan(const World& world, const PoseFunction& T_world_lidar, double t_start_s,
                 double crop_above_m = 0.0, ScanTruth* truth = nullptr) const;

  /// Direction (sensor frame, unit) and line of shot k (k = round(t·points_per_second)).
  Eigen::Vector3d direction(std::int64_t shot_index, int* line = nullptr) const;

  /// Shots per frame (points_per_second / frame_rate_hz).
  std::int64_t shots_per_frame() const { return shots_per_frame_; }
  double frame_duration_s() const { return 1.0 / lidar_.frame_rate_hz; }
  const LidarParams& lidar() const { return lidar_; }
  /// The airframe as the sensor sees it (shapes in the LiDAR frame).
  const std::vector<Shape>& airframe_lidar() const { return airframe_lidar_; }

 private:
  LidarParams lidar_;
  Mid360Config config_;
  std::int64_t shots_per_frame_ = 0;
  double phase_ = 0.0;
  std::vector<Shape> airframe_lidar_;
  std::vector<Eigen::Vector4d> airframe_cone_;  ///< per part: cone axis, cos half-angle
};

/// The crop of `Mid360::scan` applied afterwards: keeps the points whose truth z does not
/// exceed crop_above_m (all of them when crop_above_m <= 0) and every airframe return, in
/// order; `kept` (optional) receives their labels. Bit for bit,
/// crop_scan(scan(…, 0, &truth), truth, c) == scan(…, c). Throws when truth and scan sizes
/// differ.
LidarScan crop_scan(const LidarScan& scan, const ScanTruth& truth, double crop_above_m,
                    ScanTruth* kept = nullptr);

}  // namespace earol::sim
