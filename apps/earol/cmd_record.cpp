// `earol record`: fly a path through a world with the simulated MID360 and IMU and write a
// ROS 1 bag or an MCAP file (ROS 2: /livox/imu, /livox/lidar, /ground_truth; the same
// messages either way) plus X.gt.tum (docs/design.md contract).
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>

#include "app_common.hpp"
#include "earol/core/error.hpp"
#include "earol/io/mcap.hpp"
#include "earol/io/rosbag.hpp"
#include "earol/io/tum.hpp"
#include "earol/io/vehicle_config.hpp"
#include "earol/io/world_yaml.hpp"
#include "earol/sim/flight_path.hpp"
#include "earol/sim/recording.hpp"
#include "world_loading.hpp"

namespace earol::app {

namespace {

struct RecordOptions {
  WorldOptions world_options;
  std::string path;
  std::string path_anchor = "none";
  std::string mount = "tilted";
  std::string config;
  std::string out;
  std::string json;
  std::string format = "ros1";
  std::string compression = "none";
  std::uint64_t seed = 0;
  double rest_s = 2.0;
  double crop_above_m = std::numeric_limits<double>::quiet_NaN();
  double duration_s = 0.0;
  double mount_error_deg = 0.0;
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string gt_path_for(const std::string& bag) {
  std::string stem = bag;
  for (const char* ext : {".bag", ".mcap"}) {
    if (ends_with(bag, ext)) stem = bag.substr(0, bag.size() - std::string(ext).size());
  }
  return stem + ".gt.tum";
}

/// The messages of a recording, interleaved by time as a recorder would have received them
/// (a LiDAR frame completes at its end; the bag's message time is the header stamp, the
/// frame's start). `Writer` is io::BagWriter or io::McapWriter: the same calls either way.
template <typename Writer>
std::size_t write_recording(Writer& bag, const sim::Recording& rec, bool acc_in_g) {
  std::size_t points = 0;
  std::size_t i = 0, j = 0, k = 0;
  while (i < rec.imu.size() || j < rec.scans.size() || k < rec.ground_truth.size()) {
    const double ti = i < rec.imu.size() ? rec.imu[i].stamp_s : 1e300;
    const double tj = j < rec.scans.size() ? rec.scans[j].stamp_s : 1e300;
    const double tk = k < rec.ground_truth.size() ? rec.ground_truth[k].stamp_s : 1e300;
    if (ti <= tj && ti <= tk) {
      bag.write_imu("/livox/imu", rec.imu[i++], acc_in_g);
    } else if (tj <= tk) {
      points += rec.scans[j].points.size();
      bag.write_livox("/livox/lidar", rec.scans[j++]);
    } else {
      const sim::GroundTruthPose& g = rec.ground_truth[k++];
      bag.write_pose("/ground_truth", g.stamp_s, g.T_world_body);
    }
  }
  bag.close();
  return points;
}

int run_record(const RecordOptions& o) {
  const auto t_begin = std::chrono::steady_clock::now();
  const std::clock_t cpu_begin = std::clock();
  EAROL_CHECK(!o.out.empty(), "--out is required");
  EAROL_CHECK(std::isfinite(o.mount_error_deg) && std::abs(o.mount_error_deg) <= 10.0,
              "--mount-error-deg must be finite and within [-10, 10] deg, got " << o.mount_error_deg);
  VehicleConfig vehicle = o.config.empty() ? VehicleConfig{} : io::load_vehicle_config(o.config);
  vehicle.lidar.mount = lidar_mount_from_string(o.mount);
  vehicle.validate();
  EAROL_CHECK(o.format == "ros1" || o.format == "mcap",
              "--format must be ros1 or mcap, got '" << o.format << "'");
  EAROL_CHECK(o.format == "mcap" || o.compression == "none",
              "--compression applies to --format mcap only (ROS 1 bags are written uncompressed)");
  const io::LoadedWorld loaded = load_user_world(o.world_options);
  const sim::FlightPath path =
      flight_path_for(loaded, o.world_options.world, o.path, o.path_anchor, o.seed, vehicle);

  sim::RecordConfig rc;
  rc.seed = o.seed;
  rc.rest_s = o.rest_s;
  rc.crop_above_m = o.crop_above_m;
  rc.max_duration_s = o.duration_s;
  rc.mount_error_deg = o.mount_error_deg;
  Progress progress("record " + loaded.world.info().name);
  rc.progress = [&progress](double f) { progress.update(0.9 * f, "simulating"); };
  rc.validate();
  const sim::Recording rec = sim::record_flight(loaded.world, path, vehicle, rc);

  progress.update(0.9, "writing bag");
  std::size_t points = 0;
  if (o.format == "mcap") {
    io::McapWriterOptions mo;
    mo.compression = o.compression == "none" ? "" : o.compression;
    io::McapWriter bag(o.out, mo);
    points = write_recording(bag, rec, vehicle.imu.acc_in_g);
  } else {
    io::BagWriter bag(o.out);
    points = write_recording(bag, rec, vehicle.imu.acc_in_g);
  }
  std::vector<io::TumPose> tum;
  tum.reserve(rec.ground_truth.size());
  for (const sim::GroundTruthPose& g : rec.ground_truth) tum.push_back(io::TumPose{g.stamp_s, g.T_world_body});
  const std::string gt = gt_path_for(o.out);
  io::write_tum(gt, tum);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  const double cpu_s = static_cast<double>(std::clock() - cpu_begin) / CLOCKS_PER_SEC;
  const double sim_s = rec.imu.empty() ? 0.0 : rec.imu.back().stamp_s - rec.imu.front().stamp_s;
  progress.done(std::to_string(rec.scans.size()) + " scans");
  std::printf("%s: %.1f s of %s (%zu IMU samples, %zu scans, %zu points), %s; %.1fx real time\n",
              o.out.c_str(), sim_s, loaded.world.info().name.c_str(), rec.imu.size(),
              rec.scans.size(), points, gt.c_str(), wall_s > 0 ? sim_s / wall_s : 0.0);
  if (!o.json.empty()) {
    nlohmann::json j;
    j["bag"] = o.out;
    j["format"] = o.format;
    j["gt_tum"] = gt;
    j["world"] = loaded.world.info().name;
    j["world_outliers_removed"] = loaded.outliers_removed;
    j["mount"] = o.mount;
    j["mount_error_deg"] = o.mount_error_deg;
    j["seed"] = o.seed;
    j["duration_s"] = sim_s;
    j["rest_s"] = rec.rest_s;
    j["imu_samples"] = rec.imu.size();
    j["scans"] = rec.scans.size();
    j["points"] = points;
    j["ground_truth_poses"] = rec.ground_truth.size();
    j["wall_time_s"] = wall_s;
    j["realtime_factor"] = wall_s > 0 ? sim_s / wall_s : 0.0;
    j["cpu_time_s"] = cpu_s;
    j["realtime_factor_cpu"] = cpu_s > 0 ? sim_s / cpu_s : 0.0;
    j["crop_above_m"] = std::isnan(o.crop_above_m) ? loaded.world.info().crop_above_m : o.crop_above_m;
    write_json(o.json, j);
  }
  return kExitOk;
}

}  // namespace

void add_record_command(CLI::App& app, CommandRunner& runner) {
  auto o = std::make_shared<RecordOptions>();
  CLI::App* cmd = app.add_subcommand(
      "record",
      "Fly a simulated MID360 + IMU through a world and write a ROS 1 bag or MCAP file and X.gt.tum");
  cmd->add_option("--world", o->world_options.world,
                  "maze | outdoor | open_field | FILE.yaml | FILE.pcd")
      ->capture_default_str();
  add_world_file_options(cmd, o->world_options);
  cmd->add_option("--path", o->path,
                  "flight path: a built-in name or a TUM file (default: the world's own path)");
  cmd->add_option("--path-anchor", o->path_anchor,
                  "TUM paths: none flies the poses where they are (world frame); start moves the "
                  "first pose above the world's start and lifts the path clear of the ground")
      ->check(CLI::IsMember({"none", "start"}))
      ->capture_default_str();
  cmd->add_option("--mount", o->mount, "LiDAR mount: tilted | upright")
      ->check(CLI::IsMember({"tilted", "upright"}))
      ->capture_default_str();
  cmd->add_option("--mount-error-deg", o->mount_error_deg,
                  "mount the LiDAR this much further tilted (about the nominal tilt's axis) than "
                  "the config says; the recording's config stays nominal [deg, |X| <= 10]")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "drives noise, biases, scan phase and path perturbation")
      ->capture_default_str();
  cmd->add_option("--out", o->out,
                  "output recording (X.bag or X.mcap; ground truth goes to X.gt.tum)")
      ->required();
  cmd->add_option("--format", o->format,
                  "ros1 (ROS 1 bag) or mcap (ROS 2: CDR messages, as rosbag2 records them)")
      ->check(CLI::IsMember({"ros1", "mcap"}))
      ->capture_default_str();
  cmd->add_option("--compression", o->compression, "MCAP chunk compression: none | zstd | lz4")
      ->check(CLI::IsMember({"none", "zstd", "lz4"}))
      ->capture_default_str();
  cmd->add_option("--config", o->config, "platform YAML (default: built-in config/platform.yaml values)");
  cmd->add_option("--rest-s", o->rest_s, "time at rest on level ground before take-off [s]")
      ->capture_default_str();
  cmd->add_option("--crop-above-m", o->crop_above_m,
                  "remove returns above this world z (default: the world's setting; 0 = off)");
  cmd->add_option("--duration-s", o->duration_s, "stop after this many seconds (0 = whole path)")
      ->capture_default_str();
  cmd->add_option("--json", o->json, "write a JSON summary to FILE");
  cmd->callback([&runner, o] { runner.run = [o] { return run_record(*o); }; });
}

}  // namespace earol::app
