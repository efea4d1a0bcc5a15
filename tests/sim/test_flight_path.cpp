// Flight paths: rest at both ends, clearance in the built-in worlds, TUM trajectories, errors.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "common/data_dir.hpp"
#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/platform.hpp"
#include "earol/sim/flight_path.hpp"

namespace earol::sim {
namespace {

std::vector<StampedPose> read_tum_file(const std::string& path) {
  std::ifstream in(path);
  std::vector<StampedPose> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double t, x, y, z, qx, qy, qz, qw;
    ss >> t >> x >> y >> z >> qx >> qy >> qz >> qw;
    StampedPose p;
    p.stamp_s = t;
    p.T_world_body.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    p.T_world_body.translation() = Eigen::Vector3d(x, y, z);
    out.push_back(p);
  }
  return out;
}

TEST(FlightPath, BuiltinPathsStartAndEndAtRestAndStayClear) {
  const PlatformParams platform;
  for (const std::string& name : FlightPath::builtin_names()) {
    const World world = World::builtin(name);
    for (std::uint64_t seed : {0u, 1u, 2u}) {
      const FlightPath path = FlightPath::builtin(name, seed);
      const KinematicState a = path.evaluate(0.0), b = path.evaluate(path.duration_s());
      const FlightPathConfig defaults;
      for (const KinematicState& k : {a, b}) {
        EXPECT_NEAR(k.p_world.z(), world.ground().height_at(k.p_world.x(), k.p_world.y()) +
                                       defaults.gear_height_m, 1e-9) << name;
        EXPECT_LT(k.v_world.norm(), 1e-12);
        EXPECT_LT(k.a_world.norm(), 1e-12);
        EXPECT_LT(k.omega_body.norm(), 1e-12);
        EXPECT_NEAR(k.R_world_body(2, 2), 1.0, 1e-12);  // level
      }
      // Airborne part: clear of every obstacle by the airframe's collision radius.
      double min_clearance = 1e9, max_speed = 0.0, max_tilt = 0.0;
      for (double t = 0.0; t <= path.duration_s(); t += 0.05) {
        const KinematicState k = path.evaluate(t);
        max_speed = std::max(max_speed, k.v_world.norm());
        max_tilt = std::max(max_tilt, std::acos(std::clamp(k.R_world_body(2, 2), -1.0, 1.0)));
        if (k.p_world.z() < 0.5) continue;  // take-off and landing legs
        min_clearance = std::min(min_clearance, world.distance(k.p_world));
      }
      EXPECT_GT(min_clearance, platform.collision_radius_m) << name << " seed " << seed;
      EXPECT_LT(max_speed, 3.0) << name;
      EXPECT_LT(max_tilt, deg_to_rad(35.0)) << name;
      EXPECT_GT(path.duration_s(), 30.0) << name;
    }
  }
  // The seed perturbs: different start, different duration.
  const FlightPath p1 = FlightPath::builtin("maze", 1), p2 = FlightPath::builtin("maze", 2);
  EXPECT_GT((p1.evaluate(0).p_world - p2.evaluate(0).p_world).norm(), 1e-3);
  EXPECT_NE(p1.duration_s(), p2.duration_s());
  EXPECT_THROW(FlightPath::builtin("moon"), Error);
}

TEST(FlightPath, SplineIsSmoothAcrossKnots) {
  // C³: position, velocity, acceleration and jerk continuous at every piece boundary.
  const FlightPath path = FlightPath::builtin("maze", 0);
  const Trajectory& traj = path.position();
  double t = 0.0;
  for (std::size_t i = 0; i + 1 < traj.piece_count(); ++i) {
    t += traj.piece(i).duration_s;
    for (int order = 0; order <= 3; ++order) {
      const Eigen::Vector3d l = traj.derivative(t - 1e-9, order);
      const Eigen::Vector3d r = traj.derivative(t + 1e-9, order);
      EXPECT_LT((l - r).norm(), 1e-5 * (1.0 + l.norm())) << "knot " << i << " order " << order;
    }
  }
}

TEST(FlightPath, FliesARealTumTrajectory) {
  EAROL_REQUIRE_DATA("trajectories", dir);
  const std::vector<StampedPose> poses = read_tum_file(dir + "/euroc_V1_02_medium.tum");
  ASSERT_GT(poses.size(), 1000u);
  const Eigen::Vector3d start(0, 0, 0);
  const FlightPath path = FlightPath::from_poses(poses, start);
  const FlightPathConfig cfg;
  const double span = poses.back().stamp_s - poses.front().stamp_s;
  EXPECT_NEAR(path.duration_s(), span + cfg.takeoff_s + cfg.landing_s, cfg.knot_interval_s + 1e-9);
  // Shape preserved: the flown positions follow the (shifted) recording within a few cm.
  const Eigen::Vector3d p0 = poses.front().T_world_body.translation();
  double z_min = 1e9;
  for (const StampedPose& p : poses) z_min = std::min(z_min, p.T_world_body.translation().z());
  const Eigen::Vector3d shift(start.x() - p0.x(), start.y() - p0.y(), cfg.min_altitude_m - z_min);
  double worst = 0.0, max_speed = 0.0;
  for (std::size_t i = 50; i + 50 < poses.size(); i += 7) {
    const double t = poses[i].stamp_s - poses.front().stamp_s + cfg.takeoff_s;
    const KinematicState k = path.evaluate(t);
    worst = std::max(worst, (k.p_world - (poses[i].T_world_body.translation() + shift)).norm());
    max_speed = std::max(max_speed, k.v_world.norm());
  }
  std::printf("V1_02_medium flown: max deviation %.1f mm, max speed %.2f m/s\n", 1e3 * worst, max_speed);
  EXPECT_LT(worst, 0.05);
  EXPECT_GT(max_speed, 1.0);
  EXPECT_LT(max_speed, 4.0);
  // Starts and ends on the ground at rest.
  EXPECT_NEAR(path.evaluate(0).p_world.z(), cfg.gear_height_m, 1e-9);
  EXPECT_LT(path.evaluate(path.duration_s()).v_world.norm(), 1e-12);
}

TEST(FlightPath, BadTrajectoriesAreErrors) {
  std::vector<StampedPose> poses(10);
  for (int i = 0; i < 10; ++i) {
    poses[i].stamp_s = 0.1 * i;
    poses[i].T_world_body.translation() = Eigen::Vector3d(0.1 * i, 0, 1);
  }
  EXPECT_NO_THROW(FlightPath::from_poses(poses, Eigen::Vector3d::Zero()));
  auto back = poses;
  back[6].stamp_s = 0.45;  // time goes backwards
  try {
    FlightPath::from_poses(back, Eigen::Vector3d::Zero());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("backwards at pose 6"), std::string::npos) << e.what();
  }
  auto dup = poses;
  dup[3].stamp_s = dup[2].stamp_s;
  EXPECT_THROW(FlightPath::from_poses(dup, Eigen::Vector3d::Zero()), Error);
  auto nan = poses;
  nan[4].T_world_body.translation().x() = std::nan("");
  EXPECT_THROW(FlightPath::from_poses(nan, Eigen::Vector3d::Zero()), Error);
  EXPECT_THROW(FlightPath::from_poses({poses[0]}, Eigen::Vector3d::Zero()), Error);
  EXPECT_THROW(FlightPath::from_waypoints({}), Error);
  EXPECT_THROW(FlightPath::from_waypoints({Eigen::Vector3d(0, 0, -1)}), Error);
}

}  // namespace
}  // namespace earol::sim
