// Livox MID360 simulation: earol's non-repetitive scan pattern (see mid360.hpp), per-shot
// poses, airframe returns, range noise and intensity.
#include "earol/sim/mid360.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "rng.hpp"

namespace earol::sim {

namespace {

// The airframe in the body frame (FLU): four arms in X configuration with motor pods, and a
// landing gear of four legs and two skids whose bottom is at −gear_height.
std::vector<Shape> airframe_body(const PlatformParams& platform) {
  std::vector<Shape> s;
  const double l = 0.5 * platform.wheelbase_m;
  for (int i = 0; i < 4; ++i) {
    const double yaw = kPi / 4.0 + i * kPi / 2.0;
    const Eigen::Vector3d dir(std::cos(yaw), std::sin(yaw), 0.0);
    s.push_back(Shape::box(0.5 * l * dir, Eigen::Vector3d(l, 0.02, 0.02), 0.1, yaw));
    s.push_back(Shape::cylinder(l * dir - Eigen::Vector3d(0, 0, 0.015), 0.02, 0.03, 0.1));
  }
  const double gear = 0.15;
  for (double x : {-0.07, 0.06}) {
    for (double y : {-0.1, 0.1}) {
      s.push_back(Shape::box(Eigen::Vector3d(x, y, -0.5 * gear), Eigen::Vector3d(0.012, 0.012, gear - 0.02), 0.15));
    }
  }
  for (double y : {-0.1, 0.1}) {
    s.push_back(Shape::cylinder(Eigen::Vector3d(0, y, -gear), 0.008, 0.016, 0.15));
    Shape skid = Shape::box(Eigen::Vector3d(-0.02, y, -gear + 0.008), Eigen::Vector3d(0.2, 0.016, 0.016), 0.15);
    s.push_back(skid);
  }
  return s;
}

inline double triangle01(double u) {
  const double f = u - std::floor(u);
  return 1.0 - std::abs(2.0 * f - 1.0);
}

}  // namespace

void Mid360Config::validate() const {
  EAROL_CHECK(lines >= 1 && lines <= 64, "mid360 lines must be in 1…64, got " << lines);
  EAROL_CHECK(cycles_per_turn > 0.0 && std::isfinite(cycles_per_turn),
              "mid360 cycles_per_turn must be positive, got " << cycles_per_turn);
  EAROL_CHECK(pose_interval_s >= 0.0 && pose_interval_s <= 0.01,
              "mid360 pose_interval_s must be in [0, 0.01] s, got " << pose_interval_s);
  EAROL_CHECK(std::isfinite(mount_error_deg) && std::abs(mount_error_deg) <= 10.0,
              "mid360 mount_error_deg must be finite and within [-10, 10] deg, got " << mount_error_deg);
}

Eigen::Matrix3d mount_error_rotation(double mount_error_deg) {
  // The nominal tilt is R_y(−20°): tilting further is a further negative turn about body y.
  return so3::rot_y(-deg_to_rad(mount_error_deg));
}

Mid360::Mid360(const LidarParams& lidar, const Mid360Config& config, const PlatformParams& platform)
    : lidar_(lidar), config_(config) {
  lidar_.validate();
  config_.validate();
  shots_per_frame_ = static_cast<std::int64_t>(std::llround(lidar_.points_per_frame()));
  EAROL_CHECK(shots_per_frame_ >= 1, "mid360 needs at least one point per frame");
  std::uint64_t rng = detail::mix_seed(config_.seed, 0x6d6964333630ULL);
  phase_ = detail::uniform01(rng);
  if (config_.airframe_returns) {
    Eigen::Isometry3d T_body_lidar = lidar_.T_body_lidar();
    T_body_lidar.linear() = mount_error_rotation(config_.mount_error_deg) * T_body_lidar.linear();
    const Eigen::Isometry3d T_lidar_body = T_body_lidar.inverse();
    for (Shape s : airframe_body(platform)) {
      s.T_world_shape = T_lidar_body * s.T_world_shape;
      // Never place the sensor inside a part (it would see only that part).
      if (shape_distance(s, Eigen::Vector3d::Zero()) > 0.01) {
        airframe_lidar_.push_back(s);
        // Bounding sphere (|dims| bounds every shape type) → cone (axis, cos half-angle).
        const double radius = s.dims.norm() + 1e-6;
        const Eigen::Vector3d c = s.T_world_shape.translation();
        const double dist = c.norm();
        Eigen::Vector4d cone;
        if (dist > radius) {
          cone << c / dist, std::cos(std::asin(radius / dist));
        } else {
          cone << 1.0, 0.0, 0.0, -2.0;  // sensor inside the sphere: always test
        }
        airframe_cone_.push_back(cone);
      }
    }
  }
}

Eigen::Vector3d Mid360::direction(std::int64_t shot_index, int* line_out) const {
  const int lines = config_.lines;
  const int line = static_cast<int>(((shot_index % lines) + lines) % lines);
  const double t = static_cast<double>(shot_index) / lidar_.points_per_second;
  const double turns = lidar_.frame_rate_hz * t;
  // Azimuth: one turn per frame, lines evenly staggered.
  const double az = 2.0 * kPi * (turns + static_cast<double>(line) / lines + phase_);
  // Elevation: each line zig-zags over its own slice of the band at an irrational number of
  // cycles per turn (the non-repetitive part).
  const double u = triangle01(config_.cycles_per_turn * turns + 0.25 * line + phase_);
  const double el_min = deg_to_rad(lidar_.min_elevation_deg);
  const double el_max = deg_to_rad(lidar_.max_elevation_deg);
  const double el = el_min + (el_max - el_min) * (line + u) / lines;
  if (line_out) *line_out = line;
  const double ce = std::cos(el);
  return Eigen::Vector3d(ce * std::cos(az), ce * std::sin(az), std::sin(el));
}

LidarScan Mid360::scan(const World& world, const PoseFunction& T_world_lidar, double t_start_s,
                       double crop_above_m, ScanTruth* truth) const {
  EAROL_CHECK(std::isfinite(t_start_s), "scan start time must be finite");
  EAROL_CHECK(static_cast<bool>(T_world_lidar), "scan needs a pose function");
  const double pps = lidar_.points_per_second;
  const std::int64_t first = static_cast<std::int64_t>(std::llround(t_start_s * pps));
  const double frame_s = frame_duration_s();
  LidarScan scan;
  scan.stamp_s = t_start_s;
  scan.duration_s = frame_s;
  scan.points.reserve(static_cast<std::size_t>(shots_per_frame_));
  if (truth) {
    truth->object_id.clear();
    truth->hit_z_world.clear();
  }

  // Poses on a fine grid, interpolated per shot (linear in translation and rotation).
  const double dt_pose = config_.pose_interval_s > 0.0 ? config_.pose_interval_s : 1.0 / pps;
  const int n_pose = static_cast<int>(std::ceil(frame_s / dt_pose)) + 1;
  std::vector<Eigen::Vector3d> pos(n_pose);
  std::vector<Eigen::Matrix3d> rot(n_pose);
  for (int j = 0; j < n_pose; ++j) {
    const Eigen::Isometry3d T = T_world_lidar(t_start_s + j * dt_pose);
    EAROL_CHECK(T.matrix().allFinite(), "sensor pose at t = " << t_start_s + j * dt_pose
                                                              << " s is not finite");
    pos[j] = T.translation();
    rot[j] = T.linear();
  }

  std::uint64_t rng = detail::mix_seed(config_.seed, 0x72616e6765ULL,
                                       static_cast<std::uint64_t>(std::llround(t_start_s * lidar_.frame_rate_hz)));
  const double sigma = lidar_.range_noise_std_m;
  const bool crop = crop_above_m > 0.0;
  detail::NormalPairs normal;
  RayHit hit;
  int cached_j = -1;
  int placed_j = -1;
  std::vector<Shape> placed;
  Eigen::Matrix3d R_seg0 = Eigen::Matrix3d::Identity(), R_seg1 = Eigen::Matrix3d::Identity();
  for (std::int64_t i = 0; i < shots_per_frame_; ++i) {
    int line = 0;
    const Eigen::Vector3d d_lidar = direction(first + i, &line);
    const double offset_s = static_cast<double>(i) / pps;
    const double noise = sigma > 0.0 ? sigma * normal(rng) : 0.0;

    // Own airframe first: it is in the way of some shots whatever the world holds.
    double s_air = std::numeric_limits<double>::infinity();
    Eigen::Vector3d n_air = Eigen::Vector3d::UnitZ();
    double refl_air = 0.0;
    for (std::size_t pi = 0; pi < airframe_lidar_.size(); ++pi) {
      // Cheap cull: outside the cone of the part's bounding sphere seen from the sensor.
      if (airframe_cone_[pi].head<3>().dot(d_lidar) < airframe_cone_[pi][3]) continue;
      const Shape& part = airframe_lidar_[pi];
      double s = 0.0;
      Eigen::Vector3d n;
      if (intersect_shape(part, Eigen::Vector3d::Zero(), d_lidar, std::min(s_air, lidar_.max_range_m), &s, &n)) {
        s_air = s;
        n_air = n;
        refl_air = part.reflectivity;
      }
    }

    double range = 0.0, refl = 0.0, cos_inc = 1.0;
    int object_id = kAirframeId;
    const bool airframe_hit = s_air < std::numeric_limits<double>::infinity();
    // Sensor pose at this shot's own time.
    const double x = offset_s / dt_pose;
    const int j = std::min(static_cast<int>(x), n_pose - 2);
    const double a = x - j;
    Eigen::Vector3d o = Eigen::Vector3d::Zero(), d_world = Eigen::Vector3d::UnitZ();
    if (!airframe_hit || truth) {
      if (j != cached_j) {
        cached_j = j;
        R_seg0 = rot[j];
        R_seg1 = rot[j + 1];
      }
      o = (1.0 - a) * pos[j] + a * pos[j + 1];
      // Rotation interpolated linearly over pose_interval_s (≤ 0.1 ms, where it equals the
      // geodesic to far below 1e-6 rad), direction renormalised.
      d_world = ((1.0 - a) * (R_seg0 * d_lidar) + a * (R_seg1 * d_lidar)).normalized();
    }
    if (airframe_hit) {
      range = s_air;
      refl = refl_air;
      cos_inc = std::abs(n_air.dot(d_lidar));
    } else {
      if (j != placed_j) {
        // Dynamic objects placed once per pose interval (they move < 0.2 mm in 0.1 ms).
        placed_j = j;
        world.place_dynamics(t_start_s + j * dt_pose, &placed);
      }
      if (!world.raycast_placed(o, d_world, lidar_.max_range_m + 3.0 * sigma, placed, &hit)) {
        continue;
      }
      range = hit.range_m;
      refl = hit.reflectivity;
      cos_inc = std::abs(hit.normal_world.dot(d_world));
      object_id = hit.object_id;
    }
    const double r = range + noise;
    // The crop compares the same float z that ScanTruth stores, so crop_scan() reproduces it.
    const float z_world = static_cast<float>(o.z() + r * d_world.z());
    if (!airframe_hit && crop && z_world > crop_above_m) continue;
    if (r < lidar_.min_range_m || r > lidar_.max_range_m) continue;
    LidarPoint p;
    const Eigen::Vector3f v = (r * d_lidar).cast<float>();
    p.x = v.x();
    p.y = v.y();
    p.z = v.z();
    // Intensity: reflectivity scaled to the MID360's 0–255 with a Lambertian falloff.
    p.intensity = static_cast<float>(std::round(std::clamp(255.0 * refl * (0.35 + 0.65 * cos_inc), 0.0, 255.0)));
    p.time_offset_s = static_cast<float>(offset_s);
    p.line = static_cast<std::uint8_t>(line);
    p.tag = 0;
    scan.points.push_back(p);
    if (truth) {
      truth->object_id.push_back(object_id);
      truth->hit_z_world.push_back(z_world);
    }
  }
  return scan;
}

LidarScan crop_scan(const LidarScan& scan, const ScanTruth& truth, double crop_above_m,
                    ScanTruth* kept) {
  EAROL_CHECK(truth.object_id.size() == scan.points.size() &&
                  truth.hit_z_world.size() == scan.points.size(),
              "crop_scan: the truth holds " << truth.object_id.size() << " ids and "
                                            << truth.hit_z_world.size() << " heights for "
                                            << scan.points.size() << " points");
  LidarScan out;
  out.stamp_s = scan.stamp_s;
  out.duration_s = scan.duration_s;
  out.points.reserve(scan.points.size());
  ScanTruth labels;
  const bool crop = crop_above_m > 0.0;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    if (crop && truth.object_id[i] != kAirframeId && truth.hit_z_world[i] > crop_above_m) continue;
    out.points.push_back(scan.points[i]);
    if (kept) {
      labels.object_id.push_back(truth.object_id[i]);
      labels.hit_z_world.push_back(truth.hit_z_world[i]);
    }
  }
  if (kept) *kept = std::move(labels);
  return out;
}

}  // namespace earol::sim
