#pragma once
/// \file
/// `FlightPath`: a kinematic flight that starts and ends at rest on the ground. Position is a
/// C³ piecewise degree-7 (Hermite) polynomial (an earol::Trajectory), yaw a C³ 1-D spline; the
/// attitude follows from differential flatness (body z along a + g·ẑ, heading = yaw), so
/// p, v, a, R, ω and ω̇ are exactly consistent (ω and ω̇ are exact derivatives of R, computed
/// by forward-mode differentiation) and a simulated IMU agrees with the motion.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "earol/core/trajectory.hpp"
#include "earol/sim/kinematics.hpp"
#include "earol/sim/world.hpp"

namespace earol::sim {

struct StampedPose {
  double stamp_s = 0.0;
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
};

struct FlightPathConfig {
  double cruise_speed_mps = 1.0;  ///< waypoint paths: speed between waypoints [m/s]
  double takeoff_s = 3.0;         ///< time from the ground to the first waypoint / pose [s]
  double landing_s = 3.0;         ///< time from the last waypoint / pose to the ground [s]
  double ground_height_m = 0.0;   ///< ground under the take-off and landing points [m]
  double gear_height_m = 0.15;    ///< body origin above ground at rest [m]
  double knot_interval_s = 0.25;  ///< poses: spline knot spacing after smoothing [s]
  double smoothing_window_s = 0.5;  ///< poses: half-width of the local polynomial fit [s]
  double min_altitude_m = 0.5;    ///< poses: lift the path so it stays this far above ground [m]
  /// poses: fly them where they are (no shift, no lift; the ground is ground_height_m under
  /// the first and last pose) instead of moving the first above `start_world`.
  bool keep_poses_in_place = false;

  void validate() const;
};

/// Seeded perturbation of a built-in path (docs/design.md `--seed`).
struct PathPerturbation {
  Eigen::Vector2d start_offset_m = Eigen::Vector2d::Zero();
  double speed_scale = 1.0;
  double altitude_offset_m = 0.0;

  /// seed 0 = no perturbation; otherwise ±0.2 m start, ±5 % speed, ±0.1 m altitude.
  static PathPerturbation from_seed(std::uint64_t seed);
};

/// What a platform can fly: body rate and the specific force its thrust can produce.
struct FlightLimits {
  double max_body_rate_rads = 6.0;  ///< |ω| [rad/s]
  double max_specific_force_mps2 = 26.7;  ///< |a + g·ẑ| = thrust / mass at full throttle [m/s²]
};

class FlightPath;

/// Peak figures of a path, sampled every 10 ms.
struct FlightPathPeaks {
  double max_body_rate_rads = 0.0, max_body_rate_at_s = 0.0;
  double max_specific_force_mps2 = 0.0, max_specific_force_at_s = 0.0;
  double max_speed_mps = 0.0;
};
FlightPathPeaks flight_path_peaks(const FlightPath& path);

/// Throws earol::Error naming the time and value where `path` first goes beyond `limits`
/// (body rate in °/s, specific force in m/s²), and what to do.
void check_flight_feasible(const FlightPath& path, const FlightLimits& limits);

class FlightPath {
 public:
  FlightPath() = default;

  /// Built-in path of a built-in world (maze: corridor traverse with turns at about 1 m;
  /// outdoor: a loop around the containers and vegetation; open_field: a wide loop).
  static FlightPath builtin(const std::string& name, std::uint64_t seed = 0,
                            const FlightPathConfig& config = {});
  static std::vector<std::string> builtin_names();

  /// Fly through waypoints at config.cruise_speed_mps, taking off from below the first and
  /// landing below the last; yaw follows the direction of travel.
  static FlightPath from_waypoints(const std::vector<Eigen::Vector3d>& waypoints_world,
                                   const FlightPathConfig& config = {});

  /// Fly a recorded trajectory (e.g. a TUM file) kinematically. Unless
  /// config.keep_poses_in_place, the poses are shifted so the first lies above `start_world`
  /// (its z is taken as the ground) and lifted min_altitude_m above it; their yaw is kept, roll
  /// and pitch follow from flatness. Sparse poses are resampled smoothly: the local fits span
  /// at least 6 median sample intervals either side (6 samples at the ends), so that a path
  /// sampled every 0.3 s flies as smoothly as a dense one. Throws on fewer than 2 poses, non-finite values, or
  /// timestamps that do not increase (naming the index).
  static FlightPath from_poses(const std::vector<StampedPose>& poses,
                               const Eigen::Vector3d& start_world,
                               const FlightPathConfig& config = {});

  /// Knot-based construction: positions, their first three derivatives and yaw at knot times
  /// (strictly increasing); a C³ septic Hermite spline joins them.
  static FlightPath from_knots(const std::vector<double>& t_s,
                               const std::vector<Eigen::Matrix<double, 3, 4>>& p_derivs,
                               const std::vector<Eigen::Vector4d>& yaw_derivs);

  /// `laps` copies of `lap` flown back to back, continuously: after each landing the vehicle
  /// moves on the ground in `transfer_s` (a C³ rest-to-rest septic, yaw turned the short
  /// way) from the landing pose to the take-off pose, then flies the lap again. A lap that
  /// lands where it took off gets a transfer that stays at rest. Throws when `lap` is empty
  /// or does not start and end at rest, laps < 1 or transfer_s <= 0. laps = 1 returns `lap`.
  static FlightPath repeated(const FlightPath& lap, int laps, double transfer_s = 6.0);

  /// State at t_s since the start (clamped to [0, duration]; at rest outside).
  KinematicState evaluate(double t_s) const;
  double duration_s() const { return position_.empty() ? 0.0 : position_.duration(); }
  const Trajectory& position() const { return position_; }
  double yaw(double t_s) const;

 private:
  Trajectory position_;
  Trajectory yaw_;  ///< yaw in the x row; y, z unused
};

}  // namespace earol::sim
