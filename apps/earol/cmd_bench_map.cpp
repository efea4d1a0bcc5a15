// `earol bench map --json F`: micro-experiments of the planning maps and the ring detector
// (issue 6). On simulated MID360 scans (tilted mount, 20,000 points per frame) in the `maze`
// and `outdoor` worlds:
//   occupancy_insert_ms_median  one scan into the rolling local window at 0.1 m cells
//   esdf_update_ms_median       the incremental ESDF update after each scan
//   esdf_rebuild_ms_median      a full ESDF recomputation of the same grid, timed alongside
//   moving.*                    the same while flying at 2 m/s: the window recenters every scan
//   entropy_update_ms_median    recomputing the sector table around the vehicle
//   sector_entropy_us_median    one sector query (what the yaw planner asks)
//   ring_detect_ms_median       RingDetector on frames of the moving ring
// Timing is wall clock on whatever machine runs it; the JSON says where the scans came from.
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "app_common.hpp"
#include "earol/core/error.hpp"
#include "earol/core/platform.hpp"
#include "earol/mapping/entropy_map.hpp"
#include "earol/mapping/esdf.hpp"
#include "earol/mapping/occupancy_grid.hpp"
#include "earol/sim/mid360.hpp"
#include "earol/sim/world.hpp"
#include "earol/tracking/ring_detector.hpp"

namespace earol::app {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

struct Scan {
  Eigen::Vector3d origin_world;
  std::vector<Eigen::Vector3d> points_world;
};

/// Frames from a MID360 at p_world + v_world·(t − t0) with heading yaw_rad, every 0.1 s from t0.
std::vector<Scan> simulate_scans(const sim::World& world, const Eigen::Vector3d& p_world, double yaw_rad,
                                 int frames, double t0, std::uint64_t seed, bool crop,
                                 const Eigen::Vector3d& v_world = Eigen::Vector3d::Zero()) {
  LidarParams lidar;
  lidar.mount = LidarMount::kTilted;
  sim::Mid360Config mc;
  mc.seed = seed;
  const sim::Mid360 sensor(lidar, mc);
  std::vector<Scan> out;
  for (int f = 0; f < frames; ++f) {
    Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
    T_world_body.translation() = p_world + 0.1 * f * v_world;
    T_world_body.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Isometry3d T_world_lidar = T_world_body * lidar.T_body_lidar();
    const LidarScan scan = sensor.scan(world, [&](double) { return T_world_lidar; }, t0 + 0.1 * f,
                                       crop ? world.info().crop_above_m : 0.0);
    Scan s;
    s.origin_world = T_world_lidar.translation();
    s.points_world.reserve(scan.points.size());
    for (const LidarPoint& p : scan.points) s.points_world.push_back(T_world_lidar * p.position());
    out.push_back(std::move(s));
  }
  return out;
}

/// Insertion and ESDF timings over `scans`; with `follow`, the window recenters on every scan
/// (as in flight). Each incremental ESDF update is timed next to a full recomputation of the
/// same grid, so their ratio is measured side by side.
nlohmann::json map_timings(const std::vector<Scan>& scans, const Eigen::Vector3i& size_cells, bool follow,
                           const std::string& world_name, const char* label, Progress& progress) {
  mapping::OccupancyGridConfig gcfg;
  gcfg.resolution_m = 0.1;
  gcfg.size_cells = size_cells;
  mapping::OccupancyGrid grid(gcfg);
  grid.recenter(scans.front().origin_world);
  mapping::Esdf esdf, reference;
  std::vector<double> insert_ms, esdf_ms, rebuild_ms, changed, distance_changed;
  double esdf_full_ms = 0.0;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    if (follow) grid.recenter(scans[i].origin_world);
    auto t0 = Clock::now();
    const mapping::InsertResult r = grid.insert_scan(scans[i].origin_world, scans[i].points_world);
    insert_ms.push_back(ms_since(t0));
    EAROL_CHECK(r.ok(), "bench map: insert failed in " << world_name << ": " << r.message);
    t0 = Clock::now();
    const mapping::EsdfUpdateResult er = esdf.update(grid);
    const double e_ms = ms_since(t0);
    if (er.status == mapping::EsdfUpdateResult::Status::kFull) {
      esdf_full_ms = e_ms;
    } else {
      esdf_ms.push_back(e_ms);
      changed.push_back(er.cells_changed);
      distance_changed.push_back(er.cells_distance_changed);
      t0 = Clock::now();
      reference.rebuild(grid);
      rebuild_ms.push_back(ms_since(t0));
    }
    progress.update(static_cast<double>(i + 1) / static_cast<double>(scans.size()), world_name + label);
  }
  nlohmann::json j;
  j["occupancy_insert_ms_median"] = median(insert_ms);
  j["esdf_update_ms_median"] = median(esdf_ms);
  j["esdf_rebuild_ms_median"] = median(rebuild_ms);
  j["esdf_update_speedup_vs_rebuild"] = median(rebuild_ms) / std::max(1e-9, median(esdf_ms));
  j["esdf_full_ms"] = esdf_full_ms;
  j["esdf_cells_flipped_median"] = median(changed);
  j["esdf_cells_distance_changed_median"] = median(distance_changed);
  return j;
}

nlohmann::json map_case(const std::string& world_name, const Eigen::Vector3i& size_cells, int frames, std::uint64_t seed,
                        Progress& progress) {
  const sim::World world = sim::World::builtin(world_name);
  const sim::WorldInfo& info = world.info();
  const Eigen::Vector3d p = info.start_p_world + Eigen::Vector3d(1.0, 0.0, info.flight_altitude_m);
  const std::vector<Scan> scans = simulate_scans(world, p, info.start_yaw_rad, frames, 0.0, seed, true);
  nlohmann::json j = map_timings(scans, size_cells, false, world_name, "", progress);

  // Entropy on the hovering scans.
  mapping::OccupancyGridConfig gcfg;
  gcfg.resolution_m = 0.1;
  gcfg.size_cells = size_cells;
  mapping::OccupancyGrid grid(gcfg);
  grid.recenter(p);
  mapping::EntropyMap entropy;
  std::vector<double> entropy_ms, sector_us, points;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    points.push_back(static_cast<double>(scans[i].points_world.size()));
    grid.insert_scan(scans[i].origin_world, scans[i].points_world);
    auto t0 = Clock::now();
    entropy.update(grid, p + Eigen::Vector3d(0.001 * static_cast<double>(i), 0.0, 0.0));  // force a recompute
    entropy_ms.push_back(ms_since(t0));
    // Sector queries: 360 yaws, timed together (one query is far below the clock's resolution).
    double sink = 0.0;
    t0 = Clock::now();
    for (int k = 0; k < 360; ++k) sink += entropy.sector_entropy(deg_to_rad(k - 180.0));
    sector_us.push_back(1000.0 * ms_since(t0) / 360.0);
    EAROL_CHECK(std::isfinite(sink), "bench map: non-finite sector entropy");
  }

  // Flying along the heading at 2 m/s: the window follows the vehicle on every scan.
  constexpr double kSpeedMps = 2.0;
  const Eigen::Vector3d v_world = kSpeedMps * Eigen::Vector3d(std::cos(info.start_yaw_rad), std::sin(info.start_yaw_rad), 0.0);
  const std::vector<Scan> moving_scans = simulate_scans(world, p, info.start_yaw_rad, frames, 0.0, seed, true, v_world);
  nlohmann::json moving = map_timings(moving_scans, size_cells, true, world_name, " (moving)", progress);
  moving["speed_mps"] = kSpeedMps;

  j["world"] = world_name;
  j["scan_source"] = "sim";
  j["scans"] = scans.size();
  j["points_per_scan_median"] = median(points);
  j["resolution_m"] = gcfg.resolution_m;
  j["window_cells"] = {size_cells.x(), size_cells.y(), size_cells.z()};
  j["entropy_update_ms_median"] = median(entropy_ms);
  j["sector_entropy_us_median"] = median(sector_us);
  j["moving"] = moving;
  return j;
}

nlohmann::json ring_case(int frames, std::uint64_t seed, Progress& progress) {
  // The outdoor world's moving ring passes south of (0, −8.3) between t ≈ 3 s and 11 s.
  const sim::World world = sim::World::builtin("outdoor");
  const std::vector<Scan> scans = simulate_scans(world, Eigen::Vector3d(0.0, -8.3, 1.5), -0.5 * kPi, frames, 3.0, seed, false);
  const tracking::RingDetector detector;
  std::vector<double> ms;
  int detected = 0;
  std::vector<double> points;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const auto t0 = Clock::now();
    const tracking::RingDetectionResult r = detector.detect(scans[i].points_world, scans[i].origin_world);
    ms.push_back(ms_since(t0));
    detected += r.detected();
    points.push_back(static_cast<double>(scans[i].points_world.size()));
    progress.update(static_cast<double>(i + 1) / static_cast<double>(scans.size()), "ring");
  }
  nlohmann::json j;
  j["scan_source"] = "sim";
  j["world"] = "outdoor";
  j["frames"] = scans.size();
  j["points_per_scan_median"] = median(points);
  j["frames_with_detection"] = detected;
  j["ring_detect_ms_median"] = median(ms);
  return j;
}

}  // namespace

void add_bench_map_command(CLI::App& app, CommandRunner& runner) {
  CLI::App* bench = subcommand_group(app, "bench", "Benchmarks and experiments");
  CLI::App* cmd = bench->add_subcommand("map", "Planning maps and ring detection speed on simulated MID360 scans");
  auto json_path = std::make_shared<std::string>();
  auto frames = std::make_shared<int>(20);
  auto seed = std::make_shared<std::uint64_t>(1);
  cmd->add_option("--json", *json_path, "Write the results to this JSON file")->required();
  cmd->add_option("--frames", *frames, "Scans per case (default 20)")->check(CLI::Range(2, 1000));
  cmd->add_option("--seed", *seed, "Seed of the scan pattern and noise");
  cmd->callback([&runner, json_path, frames, seed] {
    runner.run = [json_path, frames, seed] {
      Progress progress("bench map");
      nlohmann::json out;
      const nlohmann::json maze = map_case("maze", Eigen::Vector3i(100, 100, 40), *frames, *seed, progress);
      const nlohmann::json outdoor = map_case("outdoor", Eigen::Vector3i(200, 200, 60), *frames, *seed, progress);
      const nlohmann::json ring = ring_case(*frames, *seed, progress);
      progress.done();
      out["maze"] = maze;
      out["outdoor"] = outdoor;
      out["ring"] = ring;
      // Headline fields (issue 6): the maze for the map kernels, the outdoor ring frames.
      out["occupancy_insert_ms_median"] = maze["occupancy_insert_ms_median"];
      out["occupancy_insert_ms_median_outdoor"] = outdoor["occupancy_insert_ms_median"];
      out["esdf_update_ms_median"] = maze["esdf_update_ms_median"];
      out["esdf_update_ms_median_outdoor"] = outdoor["esdf_update_ms_median"];
      out["sector_entropy_us_median"] = maze["sector_entropy_us_median"];
      out["ring_detect_ms_median"] = ring["ring_detect_ms_median"];
      out["scan_source"] = "sim";
      write_json(*json_path, out);
      std::printf("occupancy insert: maze %.2f ms, outdoor %.2f ms; esdf update: maze %.2f ms (rebuild %.2f), "
                  "outdoor %.2f ms (rebuild %.2f), moving maze %.2f ms (rebuild %.2f); sector entropy %.3f us; "
                  "ring detect %.2f ms\n",
                  maze["occupancy_insert_ms_median"].get<double>(), outdoor["occupancy_insert_ms_median"].get<double>(),
                  maze["esdf_update_ms_median"].get<double>(), maze["esdf_rebuild_ms_median"].get<double>(),
                  outdoor["esdf_update_ms_median"].get<double>(), outdoor["esdf_rebuild_ms_median"].get<double>(),
                  maze["moving"]["esdf_update_ms_median"].get<double>(),
                  maze["moving"]["esdf_rebuild_ms_median"].get<double>(), maze["sector_entropy_us_median"].get<double>(),
                  ring["ring_detect_ms_median"].get<double>());
      return kExitOk;
    };
  });
}

}  // namespace earol::app
