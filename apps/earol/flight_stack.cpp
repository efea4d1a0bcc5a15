// The closed-loop flight stack: wiring only (see flight_stack.hpp).
#include "flight_stack.hpp"
#include "lio_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <set>
#include <sstream>

#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"
#include "earol/io/trajectory_eval.hpp"
#include "earol/lio/odometry.hpp"
#include "earol/mapping/entropy_map.hpp"
#include "earol/mapping/esdf.hpp"
#include "earol/mapping/observed_clearance.hpp"
#include "earol/mapping/occupancy_grid.hpp"
#include "earol/mapping/voxel_filter.hpp"
#include "earol/nmpc/flight_fsm.hpp"
#include "earol/nmpc/geometric_controller.hpp"
#include "earol/nmpc/nmpc_controller.hpp"
#include "earol/sim/builtin_targets.hpp"
#include "earol/sim/imu_sim.hpp"
#include "earol/sim/mid360.hpp"
#include "earol/sim/quadrotor.hpp"
#include "earol/sim/target.hpp"
#include "earol/sim/world.hpp"
#include "earol/tracking/ring_detector.hpp"
#include "earol/tracking/ring_tracker.hpp"
#include "earol/traj/front_end.hpp"
#include "earol/traj/optimizer.hpp"
#include "earol/yaw/mount_entropy_source.hpp"
#include "earol/yaw/mount_point_source.hpp"
#include "earol/yaw/tracking_metrics.hpp"
#include "earol/yaw/visibility.hpp"
#include "earol/yaw/yaw_planner.hpp"

namespace earol::app {

void FlightStackConfig::validate() const {
  EAROL_CHECK(mission == "explore" || mission == "track",
              "unknown mission '" << mission << "' (expected explore or track)");
  EAROL_CHECK(controller == "nmpc" || controller == "geometric",
              "unknown controller '" << controller << "' (expected nmpc or geometric)");
  EAROL_CHECK(yaw_mode == "perception" || yaw_mode == "differential" || yaw_mode == "face_target",
              "unknown yaw mode '" << yaw_mode << "' (expected perception, differential or face_target)");
  EAROL_CHECK(estimator == "lio" || estimator == "truth",
              "unknown estimator '" << estimator << "' (expected lio or truth)");
  EAROL_CHECK(cruise_speed_mps > 0.0 && max_accel_mps2 > 0.0, "speed and acceleration limits must be positive");
  EAROL_CHECK(rest_s >= 1.0, "rest_s must be >= 1 s (the odometry initialises at rest), got " << rest_s);
  EAROL_CHECK(max_time_s > rest_s, "max_time_s must exceed rest_s");
  EAROL_CHECK(lidar_dropout_s > 0.0 && imu_gap_s > 0.0, "injected failure lengths must be positive");
  EAROL_CHECK(lidar_timeout_s > 0.0, "lidar_timeout_s must be positive, got " << lidar_timeout_s);
  EAROL_CHECK(!fixed_route || route_start_s > rest_s + 3.0,
              "route_start_s must leave the take-off at least 3 s after rest_s, got " << route_start_s);
  vehicle.validate();
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kSimStepS = 1e-3;   // simulator (docs/design.md: 1 kHz)
constexpr int kImuEvery = 5;         // 200 Hz
constexpr int kControlEvery = 20;    // 50 Hz
constexpr int kLidarEvery = 100;     // 10 Hz
constexpr int kReplanEvery = 200;    // 5 Hz
constexpr int kYawEvery = 100;       // 10 Hz: the yaw horizon's layers are 0.2 s apart

/// Adds the wall time of a scope to one module's account.
class ScopedTimer {
 public:
  explicit ScopedTimer(ModuleTiming& timing) : timing_(timing), start_(Clock::now()) {}
  ~ScopedTimer() {
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
    ++timing_.calls;
    timing_.total_ms += ms;
    timing_.max_ms = std::max(timing_.max_ms, ms);
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  ModuleTiming& timing_;
  Clock::time_point start_;
};

/// Mission goals per world (flight altitude of the world), chosen clear of the walls.
std::vector<Eigen::Vector3d> mission_goals(const sim::World& world, const std::string& mission) {
  const std::string& name = world.info().name;
  if (name == "maze") {
    const double z = 1.0;
    if (mission == "track") {
      // East along the corridor, then north through the east room (the target follows).
      return {{15.5, 0.8, z}, {15.6, 8.2, z}};
    }
    return {{15.5, 0.8, z}, {15.5, 10.5, z}, {10.5, 10.5, z}, {10.5, 3.0, z}, {7.0, 3.0, z}};
  }
  if (name == "outdoor") {
    const double z = 2.0;
    // Track: along the lane south of the open-air maze where the site's ground vehicle loops.
    if (mission == "track") return {{-10.0, -9.5, z}, {10.0, -9.5, z}};
    return {{24, -24, z}, {24, 24, z}, {-24, 24, z}, {-24, -22, z}};
  }
  if (name == "open_field") {
    const double z = 1.5;
    return {{12, 0, z}, {12, 12, z}, {-12, 12, z}, {-12, -12, z}, {0, -12, z}, {0, -0.5, z}};
  }
  throw Error("earol sim: no mission goals for world '" + name + "'");
}

/// The heading the drone rests at before take-off: the world's, except on the maze's track
/// mission, where it faces the target vehicle parked north of it in the start bay, as an
/// operator sets a drone down facing what it is to follow.
double mission_start_yaw_rad(const sim::World& world, const std::string& mission) {
  if (world.info().name == "maze" && mission == "track") return 0.5 * kPi;
  return world.info().start_yaw_rad;
}

/// The ground vehicle of the `track` mission.
///  - maze (the paper's tracking experiment, docs/paper-notes.md "Tracking experiment"): parked
///    in the start bay 1.8 m in front of the drone (mission_start_yaw_rad), it sets off 1 s after
///    the drone's route starts and follows it down the corridor at 0.8–1.0 m/s (seed): beside the
///    drone's direction of travel at first, behind it for the rest of the route, so that the
///    drone must turn away from its direction of travel to keep the ring in view. The ring's
///    axis is turned 45° off the vehicle's lateral axis, so that from behind it shows an
///    ellipse instead of its edge and its 1 m diameter spans 0.71 m across the 1.6 m corridor;
///  - outdoor: the site's own ground vehicle (looping south of the open-air maze).
sim::GroundTarget make_target(const sim::World& world, std::uint64_t seed, double route_start_s) {
  const std::string& name = world.info().name;
  if (name == "maze") {
    sim::TargetConfig tc;
    tc.speed_mps = 0.8 + 0.05 * static_cast<double>(seed % 5);
    tc.start_delay_s = route_start_s + 1.0;
    tc.ring_yaw_rad = 0.25 * kPi;
    // Out along y = 0.75 and back along y = 0.85: the ring keeps ≥ 0.1 m off the corridor's
    // pilasters, pipe and door frames.
    return sim::GroundTarget({{1.0, 2.6}, {1.0, 1.3}, {2.2, 0.75}, {12.4, 0.75}, {12.7, 0.8}, {12.4, 0.85},
                              {2.2, 0.85}, {1.3, 1.4}},
                             tc);
  }
  if (const std::optional<sim::GroundTarget> own = sim::builtin_moving_target(name)) return *own;
  const Eigen::Vector3d s = world.info().start_p_world;
  return sim::GroundTarget::random_loop(Eigen::Vector2d(s.x() + 8.0, s.y() + 8.0), 4.0, seed, sim::TargetConfig{});
}

/// The odometry's configuration: the one `earol lio` and `bench localization` run (earol
/// mode, the vehicle's extrinsics, blind radius, range noise and IMU noise densities), started
/// at the mission's yaw.
lio::Config lio_config_for(const VehicleConfig& vehicle, double initial_yaw_rad) {
  lio::Config c = lio_config_for_mode(vehicle, "earol");
  c.initial_yaw_rad = initial_yaw_rad;
  return c;
}

Eigen::Isometry3d pose_of(const sim::QuadrotorState& s) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = s.R_world_body;
  T.translation() = s.p_world;
  return T;
}

/// Interpolates the true LiDAR poses recorded at every simulator step of a frame.
class PoseBuffer {
 public:
  void clear(double t0_s) {
    t0_s_ = t0_s;
    poses_.clear();
  }
  void push(const Eigen::Isometry3d& T) { poses_.push_back(T); }
  Eigen::Isometry3d at(double t_s) const {
    const double u = std::clamp((t_s - t0_s_) / kSimStepS, 0.0, static_cast<double>(poses_.size() - 1));
    const std::size_t i = std::min(static_cast<std::size_t>(u), poses_.size() - 1);
    const std::size_t j = std::min(i + 1, poses_.size() - 1);
    const double a = u - static_cast<double>(i);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = (1.0 - a) * poses_[i].translation() + a * poses_[j].translation();
    const Eigen::Quaterniond qi(poses_[i].linear()), qj(poses_[j].linear());
    T.linear() = qi.slerp(a, qj).toRotationMatrix();
    return T;
  }
  bool empty() const { return poses_.empty(); }

 private:
  double t0_s_ = 0.0;
  std::vector<Eigen::Isometry3d> poses_;
};

/// Clearance of the airframe to the true static geometry, ground excluded (contact with the
/// ground is the simulator's ground model: take-off and landing).
double clearance_to_obstacles(const sim::World& world, const Eigen::Vector3d& p, double t_s,
                              double radius_m) {
  double d = std::numeric_limits<double>::infinity();
  for (const sim::Shape& s : world.shapes()) d = std::min(d, sim::shape_distance(s, p));
  for (std::size_t k = 0; k < world.dynamic_count(); ++k) {
    d = std::min(d, sim::shape_distance(world.dynamic_shape_at(k, t_s), p));
  }
  return d - radius_m;
}

traj::KinematicState traj_state(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                const Eigen::Vector3d& a) {
  traj::KinematicState s;
  s.p_world = p;
  s.v_world = v;
  s.a_world = a;
  return s;
}

/// The fixed route of the tracking experiment (FlightStackConfig::fixed_route): through the
/// mission goals from the take-off point, planned once by MINCO on the true static world (the
/// experimenter's map) with inner waypoints about 1 m apart at the cruise speed, starting and
/// ending at rest. Throws earol::Error when the optimizer fails (nothing is flown then).
Trajectory plan_fixed_route(const sim::World& static_world, const Eigen::Vector3d& takeoff_world,
                            const std::vector<Eigen::Vector3d>& goals,
                            const traj::TrajectoryOptimizer& planner, double speed_mps) {
  std::vector<Eigen::Vector3d> corners{takeoff_world};
  corners.insert(corners.end(), goals.begin(), goals.end());
  std::vector<Eigen::Vector3d> inner;
  std::vector<double> durations;
  Eigen::Vector3d last = takeoff_world;
  for (std::size_t c = 1; c < corners.size(); ++c) {
    const Eigen::Vector3d a = corners[c - 1], b = corners[c];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 1.0)));
    for (int k = 1; k <= n; ++k) {
      const Eigen::Vector3d q = a + (b - a) * (static_cast<double>(k) / n);
      durations.push_back((q - last).norm() / speed_mps);
      if (!(c + 1 == corners.size() && k == n)) inner.push_back(q);
      last = q;
    }
  }
  // Starting from and stopping at rest takes longer than cruising: the first and last pieces
  // get the time of a 1.5× longer stretch.
  durations.front() *= 1.5;
  durations.back() *= 1.5;
  Eigen::Matrix3Xd Q(3, static_cast<Eigen::Index>(inner.size()));
  for (std::size_t i = 0; i < inner.size(); ++i) Q.col(static_cast<Eigen::Index>(i)) = inner[i];
  const Eigen::VectorXd T = Eigen::Map<const Eigen::VectorXd>(durations.data(), static_cast<Eigen::Index>(durations.size()));
  const sim::WorldDistanceField field(static_world);
  traj::KinematicState start, goal;
  start.p_world = takeoff_world;
  goal.p_world = goals.back();
  const traj::PlanResult r = planner.optimize(start, goal, Q, T, &field, true);
  EAROL_CHECK(r.ok(), "earol sim: the fixed route could not be planned: " << r.message);
  return r.trajectory;
}

/// The global grid's cells that some yaw could observe along the route (docs/paper-notes.md "22 %
/// enhancement"): centres above the ground and below `top_z`, within `range_m` of a route
/// sample (one per metre) and in line of sight of it in the true static world. Cells inside
/// walls or behind them, above the crop and far from the route stay unknown whatever the yaw,
/// so they are not counted.
std::vector<Eigen::Vector3i> observable_cells(const sim::World& static_world, const mapping::OccupancyGrid& grid,
                                              const Trajectory& route, double ground_z, double top_z,
                                              double range_m) {
  std::vector<Eigen::Vector3d> samples;
  const double step_s = 1.0;  // ≈ 1 m at cruise speed
  for (double tt = 0.0; tt < route.duration() + step_s; tt += step_s) {
    const Eigen::Vector3d p = route.position(std::min(tt, route.duration()));
    if (samples.empty() || (p - samples.back()).norm() > 0.5) samples.push_back(p);
  }
  std::vector<Eigen::Vector3i> cells;
  const Eigen::Vector3i lo = grid.window_min_index(), hi = grid.window_max_index();
  const double half_diag = 0.5 * std::sqrt(3.0) * grid.resolution();
  for (int k = lo.z(); k <= hi.z(); ++k) {
    for (int j = lo.y(); j <= hi.y(); ++j) {
      for (int i = lo.x(); i <= hi.x(); ++i) {
        const Eigen::Vector3i idx(i, j, k);
        const Eigen::Vector3d c = grid.cell_center(idx);
        if (c.z() <= ground_z + 0.5 * grid.resolution() || c.z() > top_z) continue;
        for (const Eigen::Vector3d& p : samples) {
          const Eigen::Vector3d d = c - p;
          const double r = d.norm();
          if (r > range_m) continue;
          if (static_world.line_of_sight(p, c, half_diag)) {
            cells.push_back(idx);
            break;
          }
        }
      }
    }
  }
  return cells;
}

/// Angle of the target off the FOV centre (the body's forward axis), horizontally [rad].
/// The modes that fly the mission's route (the planner and yaw planner run; metrics count).
bool on_mission(nmpc::FlightMode mode) {
  return mode == nmpc::FlightMode::kMission || mode == nmpc::FlightMode::kTrack ||
         mode == nmpc::FlightMode::kSearch;
}

double off_center_rad(const Eigen::Vector3d& p_target, const Eigen::Isometry3d& T_world_body) {
  const Eigen::Vector3d d = p_target - T_world_body.translation();
  const Eigen::Vector3d fwd = T_world_body.linear().col(0);
  const double target_yaw = std::atan2(d.y(), d.x());
  const double body_yaw = std::atan2(fwd.y(), fwd.x());
  return std::abs(so3::wrap_angle(target_yaw - body_yaw));
}

/// The global occupancy grid as the trajectory front end's search space: a horizontal band
/// around the flight altitude (the cropped LiDAR never sees above the walls, and flying over
/// them is not the mission), occupied cells inflated by the airframe, unknown cells free but
/// `unknown_cost` times dearer than observed free cells: the route keeps to mapped corridors
/// and crosses unknown space only where no mapped way is comparably short (goals in
/// unexplored space stay reachable).
class GlobalGridView final : public traj::OccupancyView {
 public:
  GlobalGridView(const mapping::OccupancyGrid& grid, double z_min_m, double z_max_m, double inflation_m,
                 double unknown_cost)
      : res_(grid.resolution()), unknown_cost_(unknown_cost) {
    const Eigen::Vector3d wmin = grid.window_min_world();
    z0_ = static_cast<int>(std::floor((z_min_m - wmin.z()) / res_));
    const int z1 = static_cast<int>(std::ceil((z_max_m - wmin.z()) / res_));
    z0_ = std::clamp(z0_, 0, grid.size_cells().z() - 1);
    dim_ = Eigen::Vector3i(grid.size_cells().x(), grid.size_cells().y(),
                           std::max(1, std::min(z1, grid.size_cells().z()) - z0_));
    origin_ = wmin + Eigen::Vector3d(0, 0, z0_ * res_);
    // A cell is blocked when an occupied cell lies within inflation_m of it, centre to centre
    // (metric, not rounded up to whole cells: at 0.2 m a ⌈r/res⌉ ball closes a 1.6 m corridor
    // at its fixtures). The band is dilated once here, from the occupied cells, so that the
    // search's many free-cell queries are one lookup each.
    const int r = static_cast<int>(std::ceil(inflation_m / res_));
    std::vector<Eigen::Vector3i> ball;
    for (int dz = -r; dz <= r; ++dz)
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          if ((dx * dx + dy * dy + dz * dz) * res_ * res_ <= inflation_m * inflation_m + 1e-9) {
            ball.emplace_back(dx, dy, dz);
          }
        }
    cells_.assign(static_cast<std::size_t>(dim_.prod()), kFree);
    const Eigen::Vector3i& n = grid.size_cells();
    for (int k = std::max(0, z0_ - r); k < std::min(n.z(), z0_ + dim_.z() + r); ++k)
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i) {
          const mapping::CellState state = grid.state_local(i, j, k);
          const Eigen::Vector3i o(i, j, k - z0_);  // the cell in band cells
          const bool in_band = o.z() >= 0 && o.z() < dim_.z();
          if (state == mapping::CellState::kUnknown && in_band) cells_[index(o)] |= kUnknown;
          if (state != mapping::CellState::kOccupied) continue;
          for (const Eigen::Vector3i& d : ball) {
            const Eigen::Vector3i c = o - d;
            if ((c.array() >= 0).all() && (c.array() < dim_.array()).all()) cells_[index(c)] |= kBlocked;
          }
        }
  }
  Eigen::Vector3i dimensions() const override { return dim_; }
  double resolution_m() const override { return res_; }
  Eigen::Vector3d origin_world() const override { return origin_; }
  bool is_free(const Eigen::Vector3i& cell) const override {
    if ((cell.array() < 0).any() || (cell.array() >= dim_.array()).any()) return false;
    return (cells_[index(cell)] & kBlocked) == 0;
  }
  double traversal_cost(const Eigen::Vector3i& cell) const override {
    if ((cell.array() < 0).any() || (cell.array() >= dim_.array()).any()) return unknown_cost_;
    return (cells_[index(cell)] & kUnknown) != 0 ? unknown_cost_ : 1.0;
  }

 private:
  double res_;
  double unknown_cost_;
  int z0_ = 0;
  std::size_t index(const Eigen::Vector3i& c) const {
    return static_cast<std::size_t>(c.x()) +
           static_cast<std::size_t>(dim_.x()) * (static_cast<std::size_t>(c.y()) +
                                                 static_cast<std::size_t>(dim_.y()) * static_cast<std::size_t>(c.z()));
  }
  // Per band cell, flags: unknown (never observed), blocked (an occupied cell within the
  // inflation); neither = observed free.
  static constexpr std::uint8_t kFree = 0, kUnknown = 1, kBlocked = 2;
  std::vector<std::uint8_t> cells_;
  Eigen::Vector3i dim_;
  Eigen::Vector3d origin_;
};

/// The local goal: the farthest point along `path` (from its first point) that stays inside
/// the box [lo, hi] and up to which the path runs through space known to be free, backed off
/// by `stop_margin_m`. The vehicle plans to come to rest there, so it never commits to space
/// it could not stop short of and has not seen: its speed follows the free distance ahead,
/// and a wall the sensor has not seen yet cannot be flown into (unknown space counts as free
/// for the distance field). A cell is known free when the local grid observed it free, or
/// when it is unknown but the sensor looks at it right now (inside the mount's FOV at the
/// current yaw, in range) with no occupied cell in between: a ray there returned nothing, as
/// over open ground at flight altitude, where no return carves free space. Cells within
/// `near_m` of the start may be unknown (the sensor's blind zone around the airframe).
struct LocalGoal {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  bool limited_by_unknown = false;
};
LocalGoal local_goal_on_path(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& lo,
                             const Eigen::Vector3d& hi, const mapping::OccupancyGrid& grid,
                             const yaw::MountVisibility& mount, const Eigen::Vector3d& p_body_world,
                             double yaw_rad, double near_m, double stop_margin_m, bool stop_at_unknown) {
  auto known_free = [&](const Eigen::Vector3d& q) {
    const mapping::CellState state = grid.state(q);
    if (state != mapping::CellState::kUnknown) return state == mapping::CellState::kFree;
    if (!mount.is_visible(q - p_body_world, yaw_rad)) return false;
    const double length = (q - p_body_world).norm();
    const int n = static_cast<int>(std::ceil(length / (0.5 * grid.resolution())));
    for (int k = 1; k < n; ++k) {
      const Eigen::Vector3d r = p_body_world + (q - p_body_world) * (static_cast<double>(k) / n);
      if (grid.state(r) == mapping::CellState::kOccupied) return false;
    }
    return true;
  };
  // Horizontal extent only: the route's cells lie in the altitude band by construction, but
  // its first point is the vehicle, which may be off the band.
  auto inside = [&](const Eigen::Vector3d& p) {
    return (p.head<2>().array() >= lo.head<2>().array()).all() && (p.head<2>().array() <= hi.head<2>().array()).all();
  };
  constexpr double kStepM = 0.05;
  std::vector<Eigen::Vector3d> walked{path.front()};
  LocalGoal out;
  double s = 0.0;
  bool stop = false;
  for (std::size_t i = 1; i < path.size() && !stop; ++i) {
    const Eigen::Vector3d a = path[i - 1], b = path[i];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / kStepM)));
    for (int k = 1; k <= n; ++k) {
      const Eigen::Vector3d q = a + (b - a) * (static_cast<double>(k) / n);
      if (!inside(q)) {
        stop = true;
        break;
      }
      if (stop_at_unknown && s > near_m && !known_free(q)) {
        out.limited_by_unknown = true;
        stop = true;
        break;
      }
      s += (q - walked.back()).norm();
      walked.push_back(q);
    }
  }
  // Back off along the walked points by the stop margin (only when unknown space limited it:
  // the box edge is not an obstacle).
  double back = out.limited_by_unknown ? stop_margin_m : 0.0;
  std::size_t j = walked.size() - 1;
  while (j > 0 && back > 0.0) {
    back -= (walked[j] - walked[j - 1]).norm();
    --j;
  }
  out.p_world = walked[j];
  return out;
}

/// The reaction to an IMU outage (the odometry's state stops advancing): the flight
/// controller's own rate loop still tracks commanded body rates, but the position loop is
/// blind. Dead reckoning from the last estimate: the attitude is predicted by integrating the
/// commanded rates (which the rate loop follows), the rates level the vehicle, and the thrust
/// carries the weight at the predicted tilt while braking the last known vertical velocity.
/// Holding the last command instead keeps a manoeuvre's thrust and tilt, and the vehicle sinks
/// or climbs for the length of the outage.
class DeadReckoningHover {
 public:
  void start(const Eigen::Matrix3d& R_world_body, const Eigen::Vector3d& v_world) {
    R_pred_ = R_world_body;
    vz_pred_mps_ = v_world.z();
  }
  ControlCommand command(double t_s, double dt_s, const PlatformParams& platform) {
    // Level: rotate body z onto world up about their common normal, at most kMaxRate.
    const Eigen::Vector3d up_body = R_pred_.transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ().cross(up_body);
    const double tilt = std::atan2(axis.norm(), up_body.z());
    Eigen::Vector3d rate = Eigen::Vector3d::Zero();
    if (axis.norm() > 1e-9) rate = std::min(kLevelGain * tilt, kMaxRateRads) * axis.normalized();
    // Vertical: brake the predicted vertical speed with time constant kBrakeS.
    const double az = -vz_pred_mps_ / kBrakeS;
    const double cos_tilt = std::max(std::cos(tilt), 0.5);
    ControlCommand c;
    c.stamp_s = t_s;
    c.thrust_n = std::clamp(platform.mass_kg * (kGravity + az) / cos_tilt, 0.0, platform.max_thrust_n);
    c.body_rate_rads = rate;
    // Predict what this command does over one control period.
    R_pred_ = R_pred_ * so3::exp(rate * dt_s);
    vz_pred_mps_ += (c.thrust_n * cos_tilt / platform.mass_kg - kGravity) * dt_s;
    return c;
  }

 private:
  static constexpr double kLevelGain = 3.0;    // [1/s]
  static constexpr double kMaxRateRads = 1.0;  // [rad/s]
  static constexpr double kBrakeS = 0.4;       // [s]
  Eigen::Matrix3d R_pred_ = Eigen::Matrix3d::Identity();
  double vz_pred_mps_ = 0.0;
};

}  // namespace

FlightSummary run_flight(const FlightStackConfig& cfg, FlightLog& log,
                         const std::function<void(double, const std::string&)>& progress,
                         const std::atomic<bool>& stop) {
  cfg.validate();
  const auto wall_start = Clock::now();
  FlightSummary summary;
  // Repeats of the previous event (e.g. a planner failing at 5 Hz) are counted, not listed.
  auto event = [&](double t, const std::string& what) {
    if (!summary.events.empty() && summary.events.back().what.rfind(what, 0) == 0) {
      FlightEvent& last = summary.events.back();
      const std::size_t mark = last.what.find(" [repeated ");
      const int n = mark == std::string::npos ? 1 : std::stoi(last.what.substr(mark + 11));
      last.what = what + " [repeated " + std::to_string(n + 1) + "x until t=" + std::to_string(t).substr(0, 6) + " s]";
      return;
    }
    summary.events.push_back({t, what});
  };

  // --- World, vehicle and sensors (the simulator stands in for the drone) ---
  // A track mission brings its own target vehicle (with_target) instead of the world's.
  sim::World world = sim::World::builtin(cfg.world, cfg.mission != "track");
  // The world without the target vehicle: what the experimenter's map holds (the fixed route,
  // the observable cells) and what blocks the line of sight to the ring.
  const sim::World static_world = sim::World::builtin(cfg.world, false);
  std::optional<sim::GroundTarget> target;
  sim::TargetObjectIds target_ids;
  if (cfg.mission == "track" && cfg.with_target) {
    target = make_target(world, cfg.seed, cfg.route_start_s);
    target_ids = target->add_to(world);
  }
  const sim::WorldInfo& info = world.info();
  const VehicleConfig& vehicle = cfg.vehicle;
  const double ground_z = world.ground().height_at(info.start_p_world.x(), info.start_p_world.y());

  sim::QuadrotorConfig qc;
  qc.seed = cfg.seed;
  qc.ground_height_m = ground_z;
  sim::Quadrotor quad(vehicle.platform, qc);
  sim::QuadrotorState s0;
  s0.p_world = Eigen::Vector3d(info.start_p_world.x(), info.start_p_world.y(), ground_z + qc.gear_height_m);
  const double start_yaw_rad = mission_start_yaw_rad(world, cfg.mission);
  s0.R_world_body = so3::rot_z(start_yaw_rad);
  s0.on_ground = true;
  quad.reset(s0);

  sim::ImuSimConfig imu_cfg;
  imu_cfg.seed = cfg.seed * 7919 + 1;
  sim::ImuSimulator imu_sim(vehicle.imu, vehicle.lidar.T_body_imu(), imu_cfg);
  sim::Mid360Config lidar_cfg;
  lidar_cfg.seed = cfg.seed * 104729 + 3;
  const sim::Mid360 lidar(vehicle.lidar, lidar_cfg, vehicle.platform);
  const Eigen::Isometry3d T_body_lidar = vehicle.lidar.T_body_lidar();

  // --- Odometry, maps, tracker, planners, controller, supervisor ---
  lio::Odometry odometry(lio_config_for(vehicle, start_yaw_rad));
  const bool use_lio = cfg.estimator == "lio";
  // The odometry starts at its own origin with the configured yaw; the mission frame is the
  // world, in which the drone knows its take-off point (as a real mission is given relative to
  // the launch site). T_world_odom maps odometry poses and points into the mission frame.
  const Eigen::Vector3d p_world_odom = s0.p_world;
  auto odometry_in_world = [&]() {
    OdometryState st = odometry.state();
    st.T_world_body.pretranslate(p_world_odom);
    return st;
  };

  mapping::OccupancyGridConfig local_cfg;
  local_cfg.resolution_m = 0.1;
  local_cfg.size_cells = Eigen::Vector3i(100, 100, 40);  // 10 × 10 × 4 m around the vehicle
  mapping::OccupancyGrid local_grid(local_cfg);
  mapping::OccupancyGridConfig global_cfg;
  global_cfg.resolution_m = 0.2;
  const Eigen::Vector3d gmin = info.bounds.min(), gmax = info.bounds.max();
  global_cfg.size_cells = ((gmax - gmin) / global_cfg.resolution_m).array().ceil().cast<int>().matrix();
  mapping::OccupancyGrid global_grid(global_cfg);
  global_grid.place_window(gmin);
  mapping::EsdfConfig esdf_cfg;
  esdf_cfg.max_distance_m = 2.0;
  mapping::Esdf esdf(esdf_cfg);
  const mapping::EntropyMapConfig entropy_cfg{};  // the paper's 5 m local box, e^{−R} attenuation

  // Detections the target cannot be are dropped (maze track seed 1: 132 of 133 detections
  // were clutter): the ring rides at a known height on its vehicle, and its hollow centre lies
  // about a radius (0.485 m) from the nearest surface of the local map.
  tracking::RingDetectorConfig ring_cfg;
  ring_cfg.sensor = tracking::RingSensorModel::from_lidar(vehicle.lidar);
  if (cfg.mission == "track") {
    // The target's nominal ring height (with or without the vehicle in the world).
    const double ring_height_m = target ? target->config().ring_center_height_m : sim::TargetConfig{}.ring_center_height_m;
    const double ring_z = ground_z + ring_height_m;
    ring_cfg.center_z_min_m = ring_z - 0.3;
    ring_cfg.center_z_max_m = ring_z + 0.3;
    ring_cfg.min_hole_clearance_m = 0.3;
  }
  const tracking::RingDetector ring_detector(ring_cfg);
  // The map the detector's hole-clearance test reads. A ring's centre is a hole the scans see
  // through; circles drawn on the MID360's scan curves on a wall are centred on the wall. The
  // planner's ESDF alone let those through wherever it has no information: beyond its 10 m
  // window (maze phantoms 5.5–8 m ahead of or behind the drone) and in cells never observed
  // (an unobserved wall is free to the ESDF). So: an unobserved centre cell is no evidence of
  // a hole (distance 0); in the local window the ESDF decides; beyond it, the nearest occupied
  // cell of the global grid within the clearance (brute force over its 0.2 m cells).
  const mapping::ObservedClearance hole_map(esdf, local_grid, global_grid,
                                            std::max(ring_cfg.min_hole_clearance_m, global_cfg.resolution_m));
  tracking::RingTracker ring_tracker;

  traj::Config traj_cfg;
  traj_cfg.max_vel_mps = cfg.cruise_speed_mps;
  traj_cfg.max_acc_mps2 = cfg.max_accel_mps2;
  // Clearance D of the obstacle penalty: airframe radius plus the odometry's and the map's
  // errors (a few cm each) plus margin; the search keeps the route this far from walls too.
  traj_cfg.clearance_m = vehicle.platform.collision_radius_m + 0.3;
  traj_cfg.search_inflation_m = vehicle.platform.collision_radius_m + 0.15;
  // D is a soft penalty: a warm-started replan can settle with a corner inside the airframe
  // radius (outdoor seed 1 cut a building corner at 0.11 m). Such a solution is rejected, and
  // replan() then plans afresh from the search.
  traj_cfg.collision_distance_m = vehicle.platform.collision_radius_m;
  const traj::TrajectoryOptimizer planner(traj_cfg);

  yaw::Config yaw_cfg;
  yaw_cfg.mode = yaw::yaw_mode_from_string(cfg.yaw_mode == "perception" ? "perception_aware" : cfg.yaw_mode);
  yaw_cfg.fov_occlusion = cfg.yaw_fov_occlusion;
  // The view constraint (yaw::Config::view_*), what the way ahead must show:
  //  - planning in the loop (the local planner flies into space it has just seen): the point
  //    1 s ahead on the trajectory, at the flight altitude, stays in the tilted MID360's field
  //    of view (about ±96° of azimuth off the direction of travel). With only the column's foot
  //    required, outdoor explore seeds 4 and 8 looked away from the way ahead and clipped
  //    obstacles (clearance −0.35 / −0.04 m; 10/10 flights clean with the altitude point);
  //  - a fixed route (planned on the known world, not on what the sensor sees): the foot of
  //    the column from the ground up to that point is enough (walls stand on the ground, so
  //    a wall there is seen), and behind, where the mount sees the ground a few metres away,
  //    a target behind the vehicle can be kept in view.
  yaw_cfg.view_ground_z_m = ground_z;
  if (!cfg.fixed_route) {
    yaw_cfg.view_samples = 1;
    yaw_cfg.view_required_samples = 1;
  }
  // A 4 s yaw horizon (20 layers of 0.2 s; the paper gives no length): with 2 s the FOV planner
  // left 3.8 % more final observable entropy than the differential yaw on the maze explore
  // fixed route (dev seeds 21-24; 3 s: +0.05 %, 4 s: +0.2 %, 6 s: +0.2 %), mostly where the route
  // ends and the vehicle hovers and lands looking where the last plan turned it.
  yaw_cfg.layers = 20;
  yaw::YawPlanner yaw_planner(yaw_cfg);
  // The exploration term through the mount's field of view, from each layer's planned
  // position (EAROL Eq. (cost), first term), on the local planning grid.
  const yaw::MountVisibility mount_visibility(vehicle.lidar);
  const yaw::MountEntropySource entropy_source(local_grid, mount_visibility, entropy_cfg, yaw_cfg);

  nmpc::Config ctl_cfg;
  // Deterministic runs: the iteration count bounds the work, not the wall clock (a loaded
  // machine would otherwise cut iterations and change the flight).
  if (cfg.deterministic) ctl_cfg.max_solve_ms = 1e4;
  std::unique_ptr<nmpc::Controller> controller;
  if (cfg.controller == "nmpc") {
    controller = std::make_unique<nmpc::NmpcController>(ctl_cfg, vehicle.platform);
  } else {
    controller = std::make_unique<nmpc::GeometricController>(ctl_cfg, vehicle.platform);
  }
  nmpc::FsmConfig fsm_cfg;
  fsm_cfg.takeoff_height_m = mission_goals(world, cfg.mission).front().z() - ground_z;
  // The reference counts as fresh only when a replan succeeded: the current plan covers a
  // few seconds, so several failed replans in a row are tolerated before Failsafe.
  fsm_cfg.command_timeout_s = 3.0;
  nmpc::FlightFsm fsm(fsm_cfg);

  // --- Mission state ---
  const std::vector<Eigen::Vector3d> goals = mission_goals(world, cfg.mission);
  log.goals_world = goals;
  summary.goals_total = static_cast<int>(goals.size());
  std::size_t goal_index = 0;
  const double plan_band_m = 0.35;  // the planner stays within ±this of the goal altitude [m]
  // The route keeps the airframe plus a margin off the mapped obstacles; the optimizer's
  // obstacle term then pushes the trajectory out to its clearance D where there is room.
  const double kRouteInflationM = vehicle.platform.collision_radius_m + 0.1;
  // Routes through unobserved cells cost this many times their length (GlobalGridView).
  constexpr double kUnknownRouteCost = 3.0;
  // The local goal stays this far short of the first unobserved cell on the route [m], and
  // cells this close to the vehicle may be unobserved (LiDAR blind zone, airframe) [m].
  constexpr double kStopMarginM = 0.3;
  constexpr double kBlindM = 0.4;
  const double ceiling_z_m = goals.front().z() + traj_cfg.clearance_m + 0.1;  // virtual ceiling [m]
  traj::PlanResult plan;          // current trajectory of the mission (time base: sim clock)
  bool have_plan = false;
  // The tracking experiment's fixed route (no replanning) and the cells its entropy counts.
  std::optional<Trajectory> fixed_route;
  std::vector<Eigen::Vector3i> observable;
  if (cfg.fixed_route) {
    const Eigen::Vector3d takeoff_world(s0.p_world.x(), s0.p_world.y(), goals.front().z());
    fixed_route = plan_fixed_route(static_world, takeoff_world, goals, planner, cfg.cruise_speed_mps);
    fixed_route->set_start_time_s(cfg.route_start_s);
    const double top_z = info.crop_above_m > 0.0 ? ground_z + info.crop_above_m
                                                 : goals.front().z() + 1.5;
    observable = observable_cells(static_world, global_grid, *fixed_route, ground_z, top_z,
                                  vehicle.lidar.max_range_m);
    summary.entropy_observable_cells = static_cast<long>(observable.size());
    goal_index = goals.size() - 1;  // the route passes the inner goals by itself
  }
  // Exploration upper bound (FlightStackConfig::yaw_oracle): the yaw planner scores, through
  // the mount's field of view, the entropy one more scan would remove from each observable cell
  // of the metric's grid that is in the true line of sight of the route point nearest to the
  // layer's position: H(l) − H(l + δ), δ the hit or miss update of the cell's true state,
  // times the chance that a scan's rays cross a 0.2 m cell at range R, min(1, (6 m / R)²).
  std::vector<Eigen::Vector3d> oracle_route;          // route samples every 0.5 m
  std::vector<std::vector<int>> oracle_sight;         // per sample: observable cells in sight
  std::vector<unsigned char> oracle_occupied;         // per observable cell: truly occupied
  std::unique_ptr<yaw::MountPointSource> oracle_source;
  if (cfg.yaw_oracle && cfg.fixed_route && !observable.empty()) {
    for (double tt = 0.0; tt <= fixed_route->duration() + 0.1; tt += 0.1) {
      const Eigen::Vector3d p = fixed_route->position(std::min(tt, fixed_route->duration()));
      if (oracle_route.empty() || (p - oracle_route.back()).norm() >= 0.5) oracle_route.push_back(p);
    }
    const double half_diag = 0.5 * std::sqrt(3.0) * global_grid.resolution();
    const double lidar_z = T_body_lidar.translation().z();
    for (const Eigen::Vector3i& c : observable)
      oracle_occupied.push_back(static_world.distance(global_grid.cell_center(c)) < 0.5 * global_grid.resolution());
    double max_sum = 0.0;
    const double unknown_gain = 1.0 - mapping::binary_entropy_bits(1.0 / (1.0 + std::exp(-global_grid.log_odds_miss())));
    for (const Eigen::Vector3d& p : oracle_route) {
      const Eigen::Vector3d sensor = p + Eigen::Vector3d(0.0, 0.0, lidar_z);
      std::vector<int>& list = oracle_sight.emplace_back();
      double sum = 0.0;
      for (std::size_t k = 0; k < observable.size(); ++k) {
        const Eigen::Vector3d x = global_grid.cell_center(observable[k]);
        const double r = (x - sensor).norm();
        if (r > vehicle.lidar.max_range_m || !static_world.line_of_sight(sensor, x, half_diag)) continue;
        list.push_back(static_cast<int>(k));
        sum += std::min(1.0, earol::square(6.0 / std::max(r, 1e-3))) * unknown_gain;
      }
      max_sum = std::max(max_sum, sum);
    }
    auto entropy_of = [](double l) { return mapping::binary_entropy_bits(1.0 / (1.0 + std::exp(-l))); };
    const double l_lo = global_grid.log_odds_min(), l_hi = global_grid.log_odds_max();
    const float l_hit = global_grid.log_odds_hit(), l_miss = global_grid.log_odds_miss();
    auto supplier = [&, entropy_of, l_lo, l_hi, l_hit, l_miss](const Eigen::Vector3d& p_body,
                                                               std::vector<yaw::WeightedPoint>& out) {
      std::size_t best = 0;
      for (std::size_t s = 1; s < oracle_route.size(); ++s)
        if ((oracle_route[s] - p_body).squaredNorm() < (oracle_route[best] - p_body).squaredNorm()) best = s;
      for (const int k : oracle_sight[best]) {
        const Eigen::Vector3i& c = observable[static_cast<std::size_t>(k)];
        const double p = std::clamp(global_grid.probability_at(c), 1e-9, 1.0 - 1e-9);
        const double l = std::log(p / (1.0 - p));
        const double l_next = std::clamp(l + (oracle_occupied[static_cast<std::size_t>(k)] ? l_hit : l_miss), l_lo, l_hi);
        const Eigen::Vector3d x = global_grid.cell_center(c);
        const double r = (x - p_body).norm();
        out.push_back({x, std::min(1.0, earol::square(6.0 / std::max(r, 1e-3))) * (entropy_of(l) - entropy_of(l_next))});
      }
    };
    oracle_source = std::make_unique<yaw::MountPointSource>(mount_visibility, supplier, std::max(max_sum, 1e-6), yaw_cfg);
  }
  auto observable_entropy = [&]() {
    double bits = 0.0;
    for (const Eigen::Vector3i& c : observable) bits += mapping::binary_entropy_bits(global_grid.probability_at(c));
    return bits;
  };
  bool replan_now = false;        // a new goal: replan at the next control step
  Trajectory hold_traj;           // takeoff / hover / land reference
  nmpc::YawProfile yaw_profile = nmpc::constant_yaw(start_yaw_rad);
  bool yaw_planned = false;  // yaw_profile comes from a yaw plan (not a hold's constant yaw)
  yaw::YawPlan yaw_plan;
  bool mission_complete = false, land_requested = false, takeoff_requested = false;
  nmpc::FlightMode last_mode = nmpc::FlightMode::kIdle;
  ControlCommand command;          // zero thrust: motors idle on the ground
  OdometryState estimate;
  estimate.health = OdometryHealth::kInitializing;
  double last_reference_s = -1e9;
  double min_clearance = std::numeric_limits<double>::infinity();
  bool in_collision = false;
  Eigen::Vector3d last_p = quad.state().p_world;
  yaw::TrackingMetrics tracking_metrics;
  long tracking_steps_after_acquisition = 0;
  bool acquired_in_mission = false;  // the reported track was the target at a control step
  int ring_frames = 0, ring_detections = 0, ring_false_detections = 0;
  // Failure injection and its watchdogs (events in the summary).
  double last_lidar_update_s = -1.0;  // end stamp of the last scan the odometry registered
  bool lidar_stale = false, odometry_stale = false;
  bool dropout_logged = false, dropout_end_logged = false, gap_logged = false, gap_end_logged = false;
  int odometry_gaps_seen = 0;
  double recovery_until_s = -1.0;
  DeadReckoningHover dead_reckoning;  // the reaction to an IMU outage
  constexpr double kImuRecoveryS = 1.0;  // hover this long after an IMU outage [s]
  // The driver's rule for scans the IMU does not cover: a scan is handed to the odometry only
  // when IMU samples arrived without a gap over its whole span (deskew and propagation need
  // them); otherwise it is dropped and the drop recorded.
  double last_imu_push_s = -1.0, imu_covered_since_s = 0.0;
  int scans_dropped_no_imu = 0;
  int scans_in_maps = -1;  // odometry.stats().scans_processed when the maps were last fed
  LidarScan registered_scan;  // the full frame of the last scan handed to the odometry (feeds the maps)
  sim::ScanTruth scan_truth, registered_truth;  // labels of the last frame / of registered_scan
  if (use_lio) {
    odometry.set_scan_callback([&](const lio::ScanResult& r, const OdometryState&) {
      if (r.status == lio::ScanResult::Status::kUpdated || r.status == lio::ScanResult::Status::kMapInitialised) {
        last_lidar_update_s = r.stamp_s;
      }
    });
  }
  TargetEstimate target_estimate;
  std::set<int> reported_track_ids;  // tracks the tracker has reported so far

  PoseBuffer frame_poses;
  frame_poses.clear(0.0);
  std::vector<Eigen::Vector3d> scan_world;
  std::vector<bool> scan_is_ring;  // per point of scan_world: the simulator labels it as the ring
  auto is_ring_id = [&](int id) {
    return std::find(target_ids.ring_ids.begin(), target_ids.ring_ids.end(), id) != target_ids.ring_ids.end();
  };
  const long steps_total = static_cast<long>(cfg.max_time_s / kSimStepS);
  long step = 0;
  double t = 0.0;
  bool landed_after_mission = false, landed_early = false;

  for (step = 0; step < steps_total && !stop.load(); ++step) {
    t = static_cast<double>(step) * kSimStepS;
    const sim::QuadrotorState& truth = quad.state();
    const Eigen::Isometry3d T_world_body_true = pose_of(truth);

    // --- Sensors: IMU at 200 Hz, LiDAR poses every step, a frame every 100 ms ---
    {
      ScopedTimer timer(summary.timing["sim_sensors"]);
      const bool imu_gap = cfg.imu_gap_at_s >= 0.0 && t >= cfg.imu_gap_at_s && t < cfg.imu_gap_at_s + cfg.imu_gap_s;
      if (imu_gap && !gap_logged) {
        gap_logged = true;
        event(t, "injected: IMU gap of " + std::to_string(cfg.imu_gap_s).substr(0, 4) + " s starts");
      }
      if (!imu_gap && gap_logged && !gap_end_logged) {
        gap_end_logged = true;
        event(t, "injected: IMU gap ends");
      }
      if (step % kImuEvery == 0 && imu_gap) ++summary.imu_samples_dropped;
      if (step % kImuEvery == 0 && !imu_gap) {
        sim::KinematicState k;
        k.t_s = t;
        k.p_world = truth.p_world;
        k.v_world = truth.v_world;
        // The touch-down impulse as the accelerometer integrates it over its sample period.
        k.a_world = quad.acceleration_world() + quad.take_contact_delta_v_world() / (kImuEvery * kSimStepS);
        k.R_world_body = truth.R_world_body;
        k.omega_body = truth.omega_body;
        k.omega_dot_body = quad.angular_acceleration_body();
        const ImuSample imu = imu_sim.measure(k);
        if (last_imu_push_s >= 0.0 && t - last_imu_push_s > 2.5 * kImuEvery * kSimStepS) imu_covered_since_s = t;
        last_imu_push_s = t;
        if (use_lio) {
          ScopedTimer lio_timer(summary.timing["lio_propagate"]);
          odometry.push_imu(imu);
          if (odometry.stats().imu_gaps > odometry_gaps_seen) {
            odometry_gaps_seen = odometry.stats().imu_gaps;
            std::ostringstream e;
            e << "odometry: IMU gap of " << odometry.stats().imu_max_gap_s << " s detected (propagated across it)";
            event(t, e.str());
          }
        }
      }
      frame_poses.push(T_world_body_true * T_body_lidar);
    }
    if (step % kLidarEvery == kLidarEvery - 1) {
      const double t0 = t + kSimStepS - 1.0 / vehicle.lidar.frame_rate_hz;
      const bool dropout = cfg.lidar_dropout_at_s >= 0.0 && t >= cfg.lidar_dropout_at_s &&
                           t < cfg.lidar_dropout_at_s + cfg.lidar_dropout_s;
      if (dropout && !dropout_logged) {
        dropout_logged = true;
        event(t, "injected: LiDAR dropout of " + std::to_string(cfg.lidar_dropout_s).substr(0, 4) + " s starts");
      }
      if (!dropout && dropout_logged && !dropout_end_logged) {
        dropout_end_logged = true;
        event(t, "injected: LiDAR dropout ends");
      }
      if (dropout) ++summary.lidar_frames_dropped;
      // The full frame with its labels; the maze's 1.5 m crop starves the odometry only
      // (docs/paper-notes.md "The 1.5 m crop"): the ring detector and the maps see every return.
      LidarScan full_scan, scan;
      {
        ScopedTimer timer(summary.timing["sim_lidar"]);
        if (!dropout) {
          full_scan = lidar.scan(world, [&](double tt) { return frame_poses.at(tt); }, t0, 0.0, &scan_truth);
          scan = sim::crop_scan(full_scan, scan_truth, info.crop_above_m);
        }
      }
      frame_poses.clear(t + kSimStepS);
      const bool imu_covers_scan = imu_covered_since_s <= t0 && t - last_imu_push_s < 2.5 * kImuEvery * kSimStepS;
      if (!dropout && use_lio && !imu_covers_scan) {
        if (scans_dropped_no_imu++ == 0) event(t, "driver: scan without IMU coverage dropped");
      }
      if (!dropout && use_lio && imu_covers_scan) {
        ScopedTimer timer(summary.timing["lio_update"]);
        odometry.push_scan(scan);
        registered_scan = full_scan;  // processed now or at the next IMU sample, before the next scan
        registered_truth = scan_truth;
        const OdometryState after = odometry_in_world();
        if (after.health == OdometryHealth::kDegenerate) ++summary.degenerate_scans;
      }
      // World points for the maps: the odometry's registered scan (or the true pose), without
      // the returns inside the blind radius — the MID360 sees its own airframe there (arms,
      // propellers, landing gear), and those returns would mark the vehicle's own position
      // occupied wherever it flies (the odometry drops them by the same rule).
      scan_world.clear();
      scan_is_ring.clear();
      const double blind_sq = vehicle.lidar.blind_radius_m * vehicle.lidar.blind_radius_m;
      auto outside_blind_zone = [&](const LidarPoint& lp) {
        return static_cast<double>(lp.position().squaredNorm()) >= blind_sq;
      };
      // Every return outside the blind radius into scan_world, with the simulator's ring label
      // (registered_truth holds the labels of the scan being added).
      auto add_to_scan_world = [&](const LidarScan& scan_lidar, const Eigen::Isometry3d& T_wl) {
        for (std::size_t i = 0; i < scan_lidar.points.size(); ++i) {
          const LidarPoint& lp = scan_lidar.points[i];
          if (!outside_blind_zone(lp)) continue;
          scan_world.push_back(T_wl * lp.position());
          scan_is_ring.push_back(i < registered_truth.object_id.size() && is_ring_id(registered_truth.object_id[i]));
        }
      };
      Eigen::Vector3d origin_world;
      // Only a scan the odometry registered since the last frame enters the maps (none during
      // a dropout or after a dropped scan: re-inserting the previous one would double-count).
      const bool new_registration = use_lio && odometry.initialized() &&
                                    odometry.stats().scans_processed != scans_in_maps;
      if (new_registration) {
        // Every return of the registered scan at the odometry's pose, as the true-pose branch
        // below does: the odometry's own scan is downsampled at its adaptive voxel (0.15–0.8 m),
        // too sparse for 0.1 m planning cells (walls came out with holes the planner cut
        // through).
        scans_in_maps = odometry.stats().scans_processed;
        const OdometryState now = odometry_in_world();
        const Eigen::Isometry3d T_wl = now.T_world_body * T_body_lidar;
        add_to_scan_world(registered_scan, T_wl);
        origin_world = T_wl.translation();
      } else if (!use_lio) {
        const Eigen::Isometry3d T_wl = T_world_body_true * T_body_lidar;
        registered_truth = scan_truth;
        add_to_scan_world(full_scan, T_wl);
        origin_world = T_wl.translation();
      }
      if (!scan_world.empty()) {
        {
          {
            ScopedTimer timer(summary.timing["maps_occupancy"]);
            local_grid.recenter(origin_world);
            local_grid.insert_scan(origin_world, scan_world);
            // A virtual ceiling above the flight band: without it the optimizer escapes walls
            // upwards, over their tops, into space nobody asked it to fly.
            const Eigen::Vector3d wmin = local_grid.window_min_world(), wmax = local_grid.window_max_world();
            local_grid.set_box(Eigen::Vector3d(wmin.x(), wmin.y(), ceiling_z_m),
                               Eigen::Vector3d(wmax.x(), wmax.y(), ceiling_z_m + 0.25),
                               mapping::CellState::kOccupied);
            global_grid.insert_scan(origin_world, scan_world);
          }
          {
            ScopedTimer timer(summary.timing["maps_esdf"]);
            esdf.update(local_grid);
          }
        }
        if (cfg.mission == "track") {
          ScopedTimer timer(summary.timing["tracking"]);
          // The whole frame: the tracker's gate only associates (a window around the current
          // track would keep the true ring out once a phantom is locked); inside the confirmed
          // tracks' gates the detector accepts a ring on less evidence (track-before-detect).
          const tracking::RingDetectionResult det = ring_detector.detect(
              scan_world, origin_world, std::nullopt, &hole_map, ring_tracker.detection_priors(t));
          // The detector's model of which places it can see now: a track outside the sensor's
          // field of view or beyond the usable range is neither confirmed nor refuted by a miss.
          const Eigen::Isometry3d T_world_body_now = use_lio ? odometry_in_world().T_world_body : T_world_body_true;
          const Eigen::Vector3d fwd_now = T_world_body_now.linear().col(0);
          const double yaw_now = std::atan2(fwd_now.y(), fwd_now.x());
          const Eigen::Vector3d p_body_now = T_world_body_now.translation();
          tracking::FrameContext frame;
          frame.p_detect = [&](const Eigen::Vector3d& p) {
            const Eigen::Vector3d rel = p - p_body_now;
            if (rel.norm() > ring_detector.usable_range_m()) return 0.0;
            return mount_visibility.is_visible(rel, yaw_now) ? ring_tracker.config().p_detect : 0.0;
          };
          ring_tracker.update(t, det, frame);
          // Evaluation against the simulator's labels (never fed back).
          const Eigen::Vector3d origin_true = (T_world_body_true * T_body_lidar).translation();
          const std::optional<Eigen::Vector3d> ring =
              target ? std::optional<Eigen::Vector3d>(target->ring_center_world(t)) : std::nullopt;
          FlightLog::RingFrame frame_log;
          frame_log.t_s = t;
          if (ring) {
            for (int id : registered_truth.object_id) {
              if (std::find(target_ids.ring_ids.begin(), target_ids.ring_ids.end(), id) != target_ids.ring_ids.end()) {
                ++frame_log.ring_returns;
              }
            }
            frame_log.range_m = (*ring - origin_true).norm();
            frame_log.required_returns = ring_detector.required_returns(frame_log.range_m);
            frame_log.line_of_sight = static_world.line_of_sight(origin_true, *ring, ring_cfg.ring_radius_m);
            frame_log.positive = frame_log.range_m <= ring_detector.usable_range_m() &&
                                 frame_log.ring_returns >= frame_log.required_returns && frame_log.line_of_sight;
          }
          const bool positive = frame_log.positive;
          ++ring_frames;
          bool detected_true = false;
          for (const tracking::RingDetection& d : det.rings) {
            ++summary.ring_detections_total;
            log.ring_detections.push_back({t, ring && (d.center_world - *ring).norm() <= 0.5, d});
            if (ring && (d.center_world - *ring).norm() <= 0.5) {
              ++summary.ring_detections_true;
              ++frame_log.true_detections;
              detected_true = true;
            } else {
              ++frame_log.false_detections;
            }
          }
          if (det.detected()) {
            ++ring_detections;
            if (!ring || (det.rings.front().center_world - *ring).norm() > 0.5) ++ring_false_detections;
          }
          if (positive && !detected_true) {
            frame_log.miss_reason = "ring returns in no cluster";
            int best_ring_points = 0;
            for (const tracking::RingCandidateReport& cr : det.candidates) {
              const Eigen::Array3d lo = cr.min_world.array() - 0.02, hi = cr.max_world.array() + 0.02;
              int ring_points = 0;
              for (std::size_t i = 0; i < scan_world.size(); ++i) {
                if (scan_is_ring[i] && (scan_world[i].array() >= lo).all() && (scan_world[i].array() <= hi).all()) {
                  ++ring_points;
                }
              }
              if (ring_points > best_ring_points) {
                best_ring_points = ring_points;
                frame_log.miss_reason = cr.outcome;
                frame_log.miss_cluster_points = cr.points;
                frame_log.miss_ring_points = ring_points;
              }
            }
          }
          if (positive) {
            ++summary.ring_frames_positive;
            if (detected_true) ++summary.ring_frames_detected;
            if (summary.first_line_of_sight_s < 0.0) summary.first_line_of_sight_s = t;
          }
          const TargetEstimate& reported = ring_tracker.estimate();
          frame_log.tracked = reported.tracked;
          frame_log.true_track = reported.tracked && ring && (reported.p_world - *ring).norm() < 1.0;
          if (frame_log.true_track && summary.first_true_track_s < 0.0) summary.first_true_track_s = t;
          log.ring_frames.push_back(frame_log);
          // Each track counts once, when it is first reported (a track reported again after a
          // competitor was is the same hypothesis).
          if (reported.tracked && reported_track_ids.insert(ring_tracker.reported_id()).second) {
            ++summary.tracks_confirmed;
            if (!ring || (reported.p_world - *ring).norm() > 1.0) {
              ++summary.phantom_tracks_confirmed;
              std::ostringstream e;
              e << "tracker: track " << ring_tracker.reported_id() << " confirmed at (" << reported.p_world.transpose()
                << ") is not the target";
              event(t, e.str());
            } else {
              event(t, "tracker: target confirmed (track " + std::to_string(ring_tracker.reported_id()) + ")");
            }
          }
          // The tracker coasts a confirmed track itself (and drops it after lost_after_s); the
          // yaw planner weights it by its confidence.
          target_estimate = reported;
        }
      }
      // 10 Hz logs: estimated and true body poses, global entropy.
      if (use_lio ? odometry.initialized() : true) {
        const OdometryState est = use_lio ? odometry_in_world() : OdometryState{};
        log.estimated.push_back({t, use_lio ? est.T_world_body : T_world_body_true});
        log.ground_truth.push_back({t, T_world_body_true});
      }
      if (step % 1000 == 999) {
        log.entropy_t_s.push_back(t);
        log.global_entropy_bits.push_back(mapping::global_entropy_bits(global_grid));
        if (!observable.empty()) log.observable_entropy_bits.push_back(observable_entropy());
        const mapping::EntropyImage image = mapping::project_entropy_2d(global_grid);
        log.entropy_image_t_s.push_back(t);
        log.entropy_image_bits.push_back(image.bits);
        log.entropy_image_width = image.width;
        log.entropy_image_height = image.height;
        log.entropy_image_resolution_m = image.resolution_m;
        log.entropy_image_max_bits = image.max_column_bits;
        log.entropy_image_min_world = image.min_corner_world;
      }
    }

    // --- Control at 50 Hz on the estimate; the supervisor decides what to track ---
    if (step % kControlEvery == 0) {
      if (use_lio) {
        estimate = odometry_in_world();
      } else {
        estimate.stamp_s = t;
        estimate.T_world_body = T_world_body_true;
        estimate.v_world = truth.v_world;
        estimate.omega_body = truth.omega_body;
        estimate.health = OdometryHealth::kOk;
      }
      if (!use_lio || odometry.initialized()) estimate.stamp_s = std::max(estimate.stamp_s, t - 1e9);
      if (t >= cfg.rest_s && !takeoff_requested) takeoff_requested = true;

      // Watchdogs of the wiring: the odometry propagates on the IMU alone while no scan is
      // registered, which drifts within seconds; past lidar_timeout_s the supervisor is told
      // the odometry is lost (FSM: hover, land after lost_hover_s, resume when it returns).
      const bool airborne = fsm.mode() != nmpc::FlightMode::kIdle;
      if (use_lio && odometry.initialized() && last_lidar_update_s >= 0.0 && airborne) {
        const double lidar_age = t - last_lidar_update_s;
        summary.lidar_max_age_s = std::max(summary.lidar_max_age_s, lidar_age);
        const bool stale_now = lidar_age > cfg.lidar_timeout_s;
        if (stale_now != lidar_stale) {
          std::ostringstream e;
          if (stale_now) {
            e << "watchdog: no LiDAR update for " << lidar_age << " s, odometry reported lost";
          } else {
            e << "watchdog: LiDAR updates resumed";
          }
          event(t, e.str());
          lidar_stale = stale_now;
        }
        if (lidar_stale) estimate.health = OdometryHealth::kLost;
      }
      if (use_lio && odometry.initialized() && airborne) {
        const double age = t - estimate.stamp_s;
        summary.odometry_max_age_s = std::max(summary.odometry_max_age_s, age);
        const bool stale_now = age > 2.0 / 50.0 + 1e-6;  // two control periods without IMU
        if (stale_now != odometry_stale) {
          if (stale_now) {
            dead_reckoning.start(estimate.T_world_body.linear(), estimate.v_world);
            event(t, "watchdog: odometry state not advancing (no IMU), levelled hover on dead reckoning");
          } else {
            recovery_until_s = t + kImuRecoveryS;
            // The controller's warm start and disturbance estimate saw a frozen state.
            controller->reset();
            event(t, "watchdog: odometry advancing again; reported lost until it has re-converged");
          }
          odometry_stale = stale_now;
        }
        // After an IMU outage the filter has bridged the gap by interpolation: report it lost
        // (FSM: stop and hover) until a few scans have corrected it, then resume.
        // The supervisor acts on the fresh state after the gap, so that Hover holds where the
        // vehicle is, not where the frozen estimate left it.
        if (!odometry_stale && t < recovery_until_s) estimate.health = OdometryHealth::kLost;
      }

      nmpc::FsmInput in = nmpc::FsmInput::from_odometry(estimate, t);
      if (estimate.health == OdometryHealth::kInitializing) in.state_stamp_s = t;
      in.last_reference_s = last_reference_s;
      in.takeoff_requested = takeoff_requested;
      in.mission_requested = true;
      in.mission_complete = mission_complete;
      in.land_requested = land_requested;
      in.target_visible = ring_tracker.estimate().tracked;
      const nmpc::FsmOutput out = fsm.update(in);
      if (out.changed) {
        event(t, std::string("fsm: ") + nmpc::to_string(out.previous) + " -> " +
                     nmpc::to_string(out.mode) + " (" + nmpc::to_string(out.reason) + ")");
      }
      const Eigen::Vector3d p_est = estimate.T_world_body.translation();
      const Eigen::Vector3d fwd = estimate.T_world_body.linear().col(0);
      const double yaw_est = std::atan2(fwd.y(), fwd.x());

      // References per mode.
      if (out.changed) {
        if (out.mode == nmpc::FlightMode::kTakeoff || out.mode == nmpc::FlightMode::kHover ||
            out.mode == nmpc::FlightMode::kLand || out.mode == nmpc::FlightMode::kFailsafe) {
          // The reference starts at the vehicle's velocity: a hover entered in flight (the
          // odometry reported lost mid-mission) as a step to rest at the hold point made the
          // NMPC saturate its body rates and tumble the vehicle (maze seed 3, 0.83 m/s:
          // roll ±40–80°, session 6). It brakes at about kBrakeMps2 instead.
          constexpr double kBrakeMps2 = 2.0;
          const Eigen::Vector3d v_est =
              estimate.v_world.allFinite() ? estimate.v_world : Eigen::Vector3d::Zero();
          const double speed = v_est.norm();
          // Where braking at kBrakeMps2 brings it to rest: the quintic that stops over
          // d = v T / 2 peaks at 1.5 v / T, so T = 1.5 v / a and d = 0.75 v² / a.
          const double t_brake_s = 1.5 * speed / kBrakeMps2;
          const Eigen::Vector3d p_stop = p_est + v_est * (0.5 * t_brake_s);
          const bool landing =
              out.mode == nmpc::FlightMode::kLand || out.mode == nmpc::FlightMode::kFailsafe;
          const bool brake_first = landing && speed > 0.1;
          Eigen::Vector3d goal = out.hold_position_world;
          if (landing) {
            const Eigen::Vector3d above = brake_first ? p_stop : p_est;
            goal = Eigen::Vector3d(above.x(), above.y(), ground_z + qc.gear_height_m - 0.2);
          } else if (out.mode == nmpc::FlightMode::kHover) {
            goal += v_est * (0.75 * speed / kBrakeMps2);  // hold where it comes to rest
          }
          if (brake_first) {
            // Brake to rest first, then descend: one quintic over the long descent would carry
            // the horizontal speed out and back (0.27 m on bench paper's track seed 8, which
            // grazed a wall at 2 mm while landing; session 6).
            const Trajectory brake = Trajectory::moving_to_rest(p_est, v_est, p_stop, t_brake_s);
            const double dist = (goal - p_stop).norm();
            const Trajectory descent = Trajectory::rest_to_rest(
                p_stop, goal, std::max(1.0, 1.875 * dist / fsm_cfg.land_speed_mps));
            hold_traj = Trajectory();
            hold_traj.add_piece(brake.piece(0).duration_s, brake.piece(0).coeffs);
            hold_traj.add_piece(descent.piece(0).duration_s, descent.piece(0).coeffs);
          } else {
            const double dist = (goal - p_est).norm();
            const double dur =
                std::max({1.0, 1.875 * dist / fsm_cfg.land_speed_mps, t_brake_s});
            hold_traj = Trajectory::moving_to_rest(p_est, v_est, goal, dur);
          }
          hold_traj.set_start_time_s(t);
          yaw_profile = nmpc::constant_yaw(yaw_est);
          yaw_planned = false;
          if (out.mode == nmpc::FlightMode::kHover && last_mode == nmpc::FlightMode::kMission && mission_complete) {
            land_requested = true;
          }
        }
        // A plan interrupted by Hover, Land or Failsafe is stale when the mission resumes:
        // plan afresh from where the vehicle is.
        if (out.mode == nmpc::FlightMode::kHover || out.mode == nmpc::FlightMode::kLand ||
            out.mode == nmpc::FlightMode::kFailsafe) {
          have_plan = false;
        }
        if (out.mode == nmpc::FlightMode::kMission) last_reference_s = t;
        if (out.mode == nmpc::FlightMode::kIdle &&
            (last_mode == nmpc::FlightMode::kLand || last_mode == nmpc::FlightMode::kFailsafe)) {
          landed_after_mission = mission_complete;
          landed_early = !mission_complete;  // the run ends on the ground either way
        }
        last_mode = out.mode;
      }
      const bool flying_mission = on_mission(out.mode);

      // Replanning at 5 Hz while on the mission (front end + MINCO, warm-started).
      if (flying_mission && fixed_route) {
        if (!have_plan) {
          plan = traj::PlanResult{};
          plan.status = traj::Status::kSuccess;
          plan.trajectory = *fixed_route;
          have_plan = true;
        }
        last_reference_s = t;  // a fixed reference never goes stale
      } else if (flying_mission && (step % kReplanEvery == 0 || !have_plan || replan_now)) {
        replan_now = false;
        ScopedTimer timer(summary.timing["planner"]);
        const double tau = have_plan ? t - plan.trajectory.start_time_s() : 0.0;
        const Eigen::Vector3d v0 = have_plan ? plan.trajectory.velocity(tau) : Eigen::Vector3d::Zero();
        const Eigen::Vector3d a0 = have_plan ? plan.trajectory.acceleration(tau) : Eigen::Vector3d::Zero();
        const Eigen::Vector3d p0 = have_plan ? plan.trajectory.position(tau) : p_est;
        const traj::KinematicState start = traj_state(p0, v0, a0);
        // Global route on the global grid, then a local goal inside the ESDF window.
        const double z_goal = goals[goal_index].z();
        const GlobalGridView route_view(global_grid, z_goal - plan_band_m, z_goal + plan_band_m,
                                        kRouteInflationM, kUnknownRouteCost);
        const traj::SearchResult route =
            traj::astar_search(route_view, p0, goals[goal_index], traj_cfg.max_expansions);
        const double margin = 1.0;
        Eigen::Vector3d lo = local_grid.window_min_world().array() + margin;
        Eigen::Vector3d hi = local_grid.window_max_world().array() - margin;
        lo.z() = z_goal - plan_band_m;
        hi.z() = z_goal + plan_band_m;
        // The route's cells, not its shortened polyline: a shortcut may cut through unknown
        // corners the route itself avoided.
        const LocalGoal local = route.path.size() >= 2
                                    ? local_goal_on_path(route.path, lo, hi, local_grid, mount_visibility, p_est,
                                                         yaw_est, kBlindM, kStopMarginM, cfg.goal_in_known_free)
                                    : LocalGoal{goals[goal_index], false};
        const Eigen::Vector3d goal = local.p_world;
        traj::PlanResult next = have_plan ? planner.replan(start, tau, plan, goal, esdf, route_view)
                                          : planner.plan(start, goal, esdf, route_view);
        ++summary.replans;
        if (next.ok()) {
          next.trajectory.set_start_time_s(t);
          plan = std::move(next);
          have_plan = true;
          last_reference_s = t;
        } else {
          event(t, "planner: " + next.message);
        }
      }
      if (flying_mission && have_plan) {
        const Eigen::Vector3d goal = goals[goal_index];
        if (!mission_complete && (p_est - goal).norm() < 0.3 && estimate.v_world.norm() < 0.5) {
          ++summary.goals_reached;
          event(t, "goal " + std::to_string(goal_index + 1) + " reached");
          if (goal_index + 1 < goals.size()) {
            ++goal_index;
            // Keep flying the current plan (it ends at rest on the goal just reached) until
            // the next step plans from its state towards the new goal: dropping it would leave
            // the controller on the take-off reference for a step.
            replan_now = true;
          } else {
            mission_complete = true;
            // Track and Search have no "mission complete" row: land from there directly.
            if (out.mode != nmpc::FlightMode::kMission) land_requested = true;
          }
        }
        // Yaw: perception-aware plan (receding horizon) or a baseline along the trajectory, at
        // 10 Hz and at once after a hold reference replaced it; the NMPC samples the spline of
        // the last plan in between.
        if (step % kYawEvery == 0 || !yaw_planned) {
          yaw_planned = true;
          ScopedTimer timer(summary.timing["yaw"]);
          yaw::YawRequest req;
          req.trajectory = &plan.trajectory;
          req.t_now_s = t;
          req.yaw_rad = yaw_est;
          req.yaw_rate_rads = estimate.omega_body.z();
          req.target = target_estimate.tracked ? &target_estimate : nullptr;  // age-checked by the planner
          if (oracle_source) oracle_source->invalidate();  // the grid changes between plans
          req.entropy = oracle_source ? static_cast<const yaw::SectorEntropySource*>(oracle_source.get())
                                      : &entropy_source;
          req.visibility = &mount_visibility;
          yaw_planner.plan(req, yaw_plan);
          if (yaw_plan.usable()) {
            const yaw::YawPlan captured = yaw_plan;
            yaw_profile = [captured](double tt) {
              const auto s = captured.sample(tt);
              return nmpc::YawSample{s.yaw_rad, s.yaw_rate_rads};
            };
          }
        }
      }

      {
        ScopedTimer timer(summary.timing["control"]);
        if (out.mode == nmpc::FlightMode::kIdle) {
          command = ControlCommand{};
          command.stamp_s = t;
          controller->reset();
        } else if (odometry_stale) {
          // A frozen state would make the controller chase a reference from a stale position:
          // level and carry the weight on dead reckoning until the IMU returns.
          command = dead_reckoning.command(t, kControlEvery * kSimStepS, vehicle.platform);
        } else {
          const Trajectory& ref = flying_mission && have_plan ? plan.trajectory : hold_traj;
          const nmpc::SolveResult r = controller->track(estimate, ref, yaw_profile);
          command = r.command;
        }
      }
      // Tracking metrics of the paper's experiment (docs/paper-notes.md "Tracking error"): from
      // this run's first true acquisition, over the control steps with the ring in line of sight
      // and within the detector's modelled range; every step is logged with both flags so
      // that bench paper can count two runs over the same window.
      if (target && flying_mission) {
        const Eigen::Vector3d ring = target->ring_center_world(t);
        const Eigen::Vector3d origin_true = (T_world_body_true * T_body_lidar).translation();
        const bool sight = (ring - origin_true).norm() <= ring_detector.usable_range_m() &&
                           static_world.line_of_sight(origin_true, ring, ring_cfg.ring_radius_m);
        const TargetEstimate& reported = ring_tracker.estimate();
        const bool true_track = reported.tracked && (reported.p_world - ring).norm() < 1.0;
        const double off = off_center_rad(ring, T_world_body_true);
        const double off_deg = rad_to_deg(off);
        log.tracking_t_s.push_back(t);
        log.tracking_angle_deg.push_back(off_deg);
        log.tracking_line_of_sight.push_back(sight ? 1 : 0);
        log.tracking_true_track.push_back(true_track ? 1 : 0);
        if (true_track && !acquired_in_mission) acquired_in_mission = true;
        if (acquired_in_mission) {
          ++tracking_steps_after_acquisition;
          if (sight) {
            const Eigen::Vector3d fwd_true = T_world_body_true.linear().col(0);
            tracking_metrics.add(ring - T_world_body_true.translation(), std::atan2(fwd_true.y(), fwd_true.x()),
                                 &mount_visibility);
            summary.tracking_cumulative_deg += off_deg;
            summary.tracking_max_deg = std::max(summary.tracking_max_deg, off_deg);
            if (off > deg_to_rad(yaw_cfg.dead_zone_deg)) summary.tracking_t_sum += yaw::tracking_cost(off);
          }
        }
      }
    }

    // --- Vehicle ---
    {
      ScopedTimer timer(summary.timing["sim_dynamics"]);
      quad.step(command, kSimStepS);
    }
    const sim::QuadrotorState& after = quad.state();
    if (!after.p_world.allFinite()) {
      event(t, "simulation diverged");
      break;
    }
    summary.path_length_m += (after.p_world - last_p).norm();
    last_p = after.p_world;
    if (on_mission(fsm.mode())) {
      summary.max_body_rate_rads = std::max(summary.max_body_rate_rads, after.omega_body.norm());
    }
    if (!after.on_ground && after.p_world.z() > ground_z + 0.3) {
      const double c = clearance_to_obstacles(world, after.p_world, t, vehicle.platform.collision_radius_m);
      min_clearance = std::min(min_clearance, c);
      if (c < 0.0 && !in_collision) {
        ++summary.collisions;
        event(t, "collision");
      }
      in_collision = c < 0.0;
    }
    if (landed_after_mission || landed_early) break;
    if (progress && step % 1000 == 0) {
      std::ostringstream line;
      line << "t=" << static_cast<int>(t) << " s  mode " << nmpc::to_string(fsm.mode()) << "  goal "
           << goal_index + 1 << "/" << goals.size();
      progress(std::min(1.0, t / cfg.max_time_s), line.str());
    }
  }

  // --- Summary ---
  summary.sim_time_s = t;
  summary.wall_time_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  summary.realtime_factor = summary.sim_time_s / std::max(1e-9, summary.wall_time_s);
  summary.interrupted = stop.load();
  summary.final_mode = nmpc::to_string(fsm.mode());
  summary.min_clearance_m = std::isfinite(min_clearance) ? min_clearance : 0.0;
  summary.success = landed_after_mission && summary.collisions == 0;
  summary.end_reason = summary.interrupted ? "interrupted"
                       : landed_after_mission ? "landed after the mission"
                       : landed_early ? "landed before the mission was complete"
                       : step >= steps_total ? "time limit" : "stopped";
  summary.tracking_steps = tracking_metrics.steps;
  if (tracking_steps_after_acquisition > 0) {
    summary.tracking_line_of_sight_pct = 100.0 * static_cast<double>(tracking_metrics.steps) /
                                         static_cast<double>(tracking_steps_after_acquisition);
  }
  summary.tracking_mean_deg = rad_to_deg(tracking_metrics.mean_rad());
  summary.tracking_visible_pct = 100.0 * tracking_metrics.visible_fraction();
  if (summary.first_line_of_sight_s >= 0.0 && summary.first_true_track_s >= 0.0) {
    summary.acquire_latency_s = std::max(0.0, summary.first_true_track_s - summary.first_line_of_sight_s);
  }
  if (ring_frames > 0) summary.ring_detected_pct = 100.0 * ring_detections / ring_frames;
  if (ring_detections > 0) summary.ring_false_detection_pct = 100.0 * ring_false_detections / ring_detections;
  // Final value and run mean of an entropy series (1 Hz samples).
  auto final_and_mean = [](const std::vector<double>& series, double& final_bits, double& mean_bits) {
    final_bits = series.back();
    double sum = 0.0;
    for (double b : series) sum += b;
    mean_bits = sum / static_cast<double>(series.size());
  };
  if (!log.global_entropy_bits.empty()) {
    final_and_mean(log.global_entropy_bits, summary.final_global_entropy_bits, summary.mean_global_entropy_bits);
  }
  if (!log.observable_entropy_bits.empty()) {
    final_and_mean(log.observable_entropy_bits, summary.final_observable_entropy_bits,
                   summary.mean_observable_entropy_bits);
    for (const Eigen::Vector3i& c : observable) {
      if (global_grid.state_at(c) != mapping::CellState::kUnknown) ++summary.entropy_new_observed_cells;
    }
  }
  if (use_lio) summary.odometry_imu_gaps = odometry.stats().imu_gaps;
  summary.scans_dropped_no_imu = scans_dropped_no_imu;
  if (log.estimated.size() >= 2) {
    try {
      const io::EvalResult e = io::evaluate_trajectory(log.estimated, log.ground_truth);
      summary.ate_rmse_m = e.ate_rmse_m;
      summary.z_drift_max_m = e.z_drift_max_m;
    } catch (const Error& e) {
      event(t, std::string("evaluation: ") + e.what());
    }
  }
  if (use_lio) {
    for (const auto& p : odometry.global_map_points()) {
      log.map_points_world.push_back((p + p_world_odom).cast<float>());
    }
  }
  return summary;
}

}  // namespace earol::app
