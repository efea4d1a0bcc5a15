// The moving target: a ground vehicle with a ring on a mast, driving a closed smooth path.
#include "earol/sim/target.hpp"

#include <algorithm>
#include <cmath>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"
#include "rng.hpp"

namespace earol::sim {

void TargetConfig::validate() const {
  EAROL_CHECK(speed_mps > 0.0 && speed_mps <= 1.5,
              "target speed_mps must be in (0, 1.5] (the paper's target), got " << speed_mps);
  EAROL_CHECK(accel_time_s >= 0.0, "target accel_time_s must be >= 0, got " << accel_time_s);
  EAROL_CHECK(ring_diameter_m > 0.0, "target ring_diameter_m must be positive");
  EAROL_CHECK(ring_band_m > 0.0 && ring_thickness_m > 0.0 &&
                  ring_thickness_m < 0.5 * ring_diameter_m,
              "target ring band and thickness must be positive and thinner than the radius");
  EAROL_CHECK(ring_center_height_m > 0.5 * ring_diameter_m + body_size_m.z() * 0.5,
              "target ring_center_height_m must keep the ring above the chassis");
  EAROL_CHECK((body_size_m.array() > 0.0).all(), "target body_size_m must be positive");
  EAROL_CHECK(start_delay_s >= 0.0 && std::isfinite(start_delay_s),
              "target start_delay_s must be finite and >= 0, got " << start_delay_s);
  EAROL_CHECK(std::isfinite(ring_yaw_rad), "target ring_yaw_rad must be finite");
}

GroundTarget::GroundTarget(const std::vector<Eigen::Vector2d>& waypoints_xy,
                           const TargetConfig& config)
    : config_(config) {
  config_.validate();
  EAROL_CHECK(waypoints_xy.size() >= 3, "target path needs at least 3 waypoints, got "
                                            << waypoints_xy.size());
  for (std::size_t i = 0; i < waypoints_xy.size(); ++i) {
    EAROL_CHECK(waypoints_xy[i].allFinite(), "target waypoint " << i << " is not finite");
    EAROL_CHECK((waypoints_xy[i] - waypoints_xy[(i + 1) % waypoints_xy.size()]).norm() > 1e-6,
                "target waypoints " << i << " and " << (i + 1) % waypoints_xy.size()
                                    << " coincide");
  }
  // Closed centripetal Catmull–Rom (Barry–Goldman form), densely sampled.
  const std::size_t n = waypoints_xy.size();
  constexpr int kSamplesPerSegment = 64;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& p0 = waypoints_xy[(i + n - 1) % n];
    const Eigen::Vector2d& p1 = waypoints_xy[i];
    const Eigen::Vector2d& p2 = waypoints_xy[(i + 1) % n];
    const Eigen::Vector2d& p3 = waypoints_xy[(i + 2) % n];
    const double t0 = 0.0;
    const double t1 = t0 + std::sqrt((p1 - p0).norm());
    const double t2 = t1 + std::sqrt((p2 - p1).norm());
    const double t3 = t2 + std::sqrt((p3 - p2).norm());
    for (int k = 0; k < kSamplesPerSegment; ++k) {
      const double t = t1 + (t2 - t1) * k / kSamplesPerSegment;
      const Eigen::Vector2d a1 = (t1 - t) / (t1 - t0) * p0 + (t - t0) / (t1 - t0) * p1;
      const Eigen::Vector2d a2 = (t2 - t) / (t2 - t1) * p1 + (t - t1) / (t2 - t1) * p2;
      const Eigen::Vector2d a3 = (t3 - t) / (t3 - t2) * p2 + (t - t2) / (t3 - t2) * p3;
      const Eigen::Vector2d b1 = (t2 - t) / (t2 - t0) * a1 + (t - t0) / (t2 - t0) * a2;
      const Eigen::Vector2d b2 = (t3 - t) / (t3 - t1) * a2 + (t - t1) / (t3 - t1) * a3;
      samples_.push_back((t2 - t) / (t2 - t1) * b1 + (t - t1) / (t2 - t1) * b2);
    }
  }
  samples_.push_back(samples_.front());  // close the loop
  arc_.assign(samples_.size(), 0.0);
  for (std::size_t i = 1; i < samples_.size(); ++i) {
    arc_[i] = arc_[i - 1] + (samples_[i] - samples_[i - 1]).norm();
  }
}

GroundTarget GroundTarget::random_loop(const Eigen::Vector2d& center_xy, double radius_m,
                                       std::uint64_t seed, const TargetConfig& config) {
  EAROL_CHECK(radius_m > 0.5, "target loop radius must exceed 0.5 m, got " << radius_m);
  std::uint64_t rng = detail::mix_seed(seed, 0x746172676574ULL);
  std::vector<Eigen::Vector2d> wps;
  const int n = 6;
  const double phase = 2.0 * kPi * detail::uniform01(rng);
  for (int i = 0; i < n; ++i) {
    const double a = phase + 2.0 * kPi * i / n;
    const double r = radius_m * detail::uniform(rng, 0.7, 1.2);
    wps.push_back(center_xy + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return GroundTarget(wps, config);
}

double GroundTarget::arc_at(double t_s) const {
  // Parked until start_delay_s; then a smooth start: speed v·(3x² − 2x³) over the first
  // accel_time_s, then constant.
  t_s -= config_.start_delay_s;
  const double v = config_.speed_mps;
  const double Ta = config_.accel_time_s;
  if (t_s <= 0.0) return 0.0;
  if (Ta <= 0.0) return v * t_s;
  if (t_s < Ta) {
    const double x = t_s / Ta;
    return v * Ta * (x * x * x - 0.5 * x * x * x * x);
  }
  return v * Ta * 0.5 + v * (t_s - Ta);
}

Eigen::Vector2d GroundTarget::point_at_arc(double s, Eigen::Vector2d* tangent) const {
  const double L = arc_.back();
  s = std::fmod(s, L);
  if (s < 0.0) s += L;
  auto it = std::upper_bound(arc_.begin(), arc_.end(), s);
  std::size_t i = static_cast<std::size_t>(std::distance(arc_.begin(), it));
  i = std::clamp<std::size_t>(i, 1, arc_.size() - 1);
  const double seg = arc_[i] - arc_[i - 1];
  const double u = seg > 0.0 ? (s - arc_[i - 1]) / seg : 0.0;
  if (tangent) {
    // Blend the neighbouring segment directions for a continuous heading.
    const std::size_t n = samples_.size() - 1;
    const std::size_t a = i - 1;
    const Eigen::Vector2d d_here = (samples_[i] - samples_[a]).normalized();
    const Eigen::Vector2d d_next = (samples_[(i % n) + 1] - samples_[i % n]).normalized();
    const Eigen::Vector2d d_prev = (samples_[a == 0 ? n : a] - samples_[a == 0 ? n - 1 : a - 1]).normalized();
    const Eigen::Vector2d t = u < 0.5 ? ((0.5 - u) * d_prev + (0.5 + u) * d_here)
                                      : ((1.5 - u) * d_here + (u - 0.5) * d_next);
    *tangent = t.normalized();
  }
  return (1.0 - u) * samples_[i - 1] + u * samples_[i];
}

Eigen::Isometry3d GroundTarget::T_world_vehicle(double t_s) const {
  Eigen::Vector2d tangent;
  const Eigen::Vector2d xy = point_at_arc(arc_at(t_s), &tangent);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(std::atan2(tangent.y(), tangent.x()), Eigen::Vector3d::UnitZ())
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(xy.x(), xy.y(), config_.ground_height_m);
  return T;
}

Eigen::Vector3d GroundTarget::ring_center_world(double t_s) const {
  return T_world_vehicle(t_s) * Eigen::Vector3d(0, 0, config_.ring_center_height_m);
}

Eigen::Vector3d GroundTarget::velocity_world(double t_s) const {
  Eigen::Vector2d tangent;
  point_at_arc(arc_at(t_s), &tangent);
  double speed = config_.speed_mps;
  t_s -= config_.start_delay_s;
  if (t_s <= 0.0) speed = 0.0;
  else if (t_s < config_.accel_time_s) {
    const double x = t_s / config_.accel_time_s;
    speed *= 3 * x * x - 2 * x * x * x;
  }
  return Eigen::Vector3d(tangent.x(), tangent.y(), 0.0) * speed;
}

TargetObjectIds GroundTarget::add_to(World& world) const {
  const TargetConfig& c = config_;
  auto pose = [copy = *this](double t) { return copy.T_world_vehicle(t); };
  TargetObjectIds ids;
  ids.body_ids.push_back(world.add_dynamic(Shape::box(Eigen::Vector3d(0, 0, 0.08 + 0.5 * c.body_size_m.z()),
                               c.body_size_m, c.body_reflectivity),
                    pose));
  const double chassis_top = 0.08 + c.body_size_m.z();
  const double ring_bottom = c.ring_center_height_m - 0.5 * c.ring_diameter_m;
  if (ring_bottom > chassis_top + 0.01) {
    ids.body_ids.push_back(
        world.add_dynamic(Shape::cylinder(Eigen::Vector3d(0, 0, chassis_top), 0.02,
                                          ring_bottom - chassis_top + 0.01, c.body_reflectivity),
                          pose));
  }
  // Ring plane contains the heading: axis across it (vehicle y), turned by ring_yaw_rad.
  ids.ring_ids.push_back(
      world.add_dynamic(Shape::ring(Eigen::Vector3d(0, 0, c.ring_center_height_m),
                                    so3::rot_z(c.ring_yaw_rad) * Eigen::Vector3d::UnitY(),
                                    c.ring_diameter_m, c.ring_band_m,
                                    c.ring_thickness_m, c.ring_reflectivity),
                        pose));
  return ids;
}

}  // namespace earol::sim
