#pragma once
/// \file
/// The one planning scene that the yaw timings are measured on, shared by the Google
/// Benchmark kernels (benchmarks/yaw/bench_yaw.cpp) and `earol bench yaw`, so that both time
/// the same thing: a drone at (0, 0, 1) that has scanned only the front half of a 3 m ring of
/// walls (part of the local map known, part unknown), a 4 s rest-to-rest flight to (3, 1, 1),
/// a tracked target at (2, 3, 0.5) driving along +x at 0.5 m/s, current yaw 0.3 rad.
/// Header-only, like entropy_map_source.hpp (links earol::mapping).

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "earol/core/math.hpp"
#include "earol/core/target_estimate.hpp"
#include "earol/core/trajectory.hpp"
#include "earol/mapping/entropy_map.hpp"
#include "earol/mapping/occupancy_grid.hpp"
#include "earol/yaw/entropy_map_source.hpp"
#include "earol/yaw/yaw_planner.hpp"

namespace earol::yaw {

/// An occupancy grid (default config, 0.1 m cells) after three scans from (0, 0, 1) of a
/// 3 m-radius wall over azimuths [−90°, 90°], heights 0…2 m.
inline mapping::OccupancyGrid benchmark_scanned_grid() {
  mapping::OccupancyGrid grid;
  const Eigen::Vector3d origin_world(0, 0, 1);
  std::vector<Eigen::Vector3d> points_world;
  for (double a = -0.5 * kPi; a <= 0.5 * kPi; a += deg_to_rad(1.0)) {
    for (double z = 0.0; z <= 2.0; z += 0.05) {
      points_world.emplace_back(3.0 * std::cos(a), 3.0 * std::sin(a), z);
    }
  }
  for (int s = 0; s < 3; ++s) grid.insert_scan(origin_world, points_world);
  return grid;
}

/// The planner configuration of a timing case: `layers` × `yaws` over a 2 s horizon, paper
/// weights otherwise.
inline Config benchmark_config(int layers, int yaws) {
  Config cfg;
  cfg.layers = layers;
  cfg.yaw_resolution_deg = 360.0 / yaws;
  cfg.layer_dt_s = 2.0 / layers;
  return cfg;
}

/// The scene of one receding-horizon step. `request()` points into this object, which is
/// therefore neither copied nor moved.
struct BenchmarkScenario {
  mapping::OccupancyGrid grid = benchmark_scanned_grid();
  mapping::EntropyMap entropy_map = updated_map(grid);
  EntropyMapSource entropy{entropy_map, grid.resolution()};
  Trajectory trajectory =
      Trajectory::rest_to_rest(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(3, 1, 1), 4.0);
  TargetEstimate target = moving_target();
  double yaw_rad = 0.3;  ///< current yaw (the anchor) [rad]

  BenchmarkScenario() = default;
  BenchmarkScenario(const BenchmarkScenario&) = delete;
  BenchmarkScenario& operator=(const BenchmarkScenario&) = delete;

  /// The planning request at t = 0 with the target and the entropy map.
  YawRequest request() const {
    YawRequest req;
    req.trajectory = &trajectory;
    req.yaw_rad = yaw_rad;
    req.target = &target;
    req.entropy = &entropy;
    return req;
  }

 private:
  static mapping::EntropyMap updated_map(const mapping::OccupancyGrid& g) {
    mapping::EntropyMap map;
    map.update(g, Eigen::Vector3d(0, 0, 1));
    return map;
  }
  static TargetEstimate moving_target() {
    TargetEstimate t;
    t.p_world = Eigen::Vector3d(2, 3, 0.5);
    t.v_world = Eigen::Vector3d(0.5, 0, 0);
    t.tracked = true;
    t.confidence = 1.0;
    return t;
  }
};

}  // namespace earol::yaw
