// `earol bench reloc --world maze|outdoor --seed N --json F`: relocalization in a mapped site
// (issue 21). On simulated MID360 scans (tilted mount) of a built-in world:
//   1. a mapping run: the world's built-in path is flown with ground truth; a keyframe is
//      taken every `--keyframe-m` metres or `--keyframe-deg` degrees of yaw, its cloud being
//      `--frames` MID360 frames rendered at the keyframe pose (the ground-truth poses make
//      deskewing exact, so the frames are rendered at rest), and every keyframe cloud goes
//      into one voxel map in the world frame; views of that map are rendered at
//      `--virtual-headings` headings from every keyframe position (lio::render_virtual_keyframes
//      through yaw::MountVisibility) and join the database;
//   2. `--restarts` restarts from random poses inside the mapped area: a point of the path's
//      flight phase, moved by up to `--offset-m` horizontally and ±0.2 m vertically (kept
//      0.4 m clear of every surface), any yaw, roll and pitch of a hovering vehicle
//      (σ = 2°); the drone hovers for `--frames` frames (a fresh filter knows nothing but
//      gravity, here the true one tilted by 0.3°, an accelerometer bias of 5 mg), and
//      lio::Relocalizer gets that cloud and gravity.
// A restart succeeds when it is accepted within 0.2 m and 2° of the truth; an accepted
// restart outside that is a false accept. Descriptor recall@1 counts the restarts whose
// nearest keyframe by the descriptor lies within 2 m of the true position, for the
// spherical-harmonic descriptor and for Scan Context, on the same restarts. Timing is the wall
// clock and the thread CPU time of relocalize() on one thread, on whatever machine runs it.
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "app_common.hpp"
#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/platform.hpp"
#include "earol/core/so3.hpp"
#include "earol/lio/keyframe_db.hpp"
#include "earol/lio/relocalizer.hpp"
#include "earol/lio/virtual_views.hpp"
#include "earol/mapping/voxel_map.hpp"
#include "earol/sim/flight_path.hpp"
#include "earol/sim/mid360.hpp"
#include "earol/sim/world.hpp"
#include "earol/yaw/visibility.hpp"

namespace earol::app {
namespace {

using Clock = std::chrono::steady_clock;

struct RelocOptions {
  std::string world = "outdoor";
  unsigned seed = 1;
  int restarts = 50;
  int frames = 3;
  double keyframe_m = 1.0;
  double keyframe_deg = 15.0;
  double offset_m = 0.5;
  int virtual_headings = lio::VirtualViewConfig{}.headings;
  std::string json_path;
};

// CPU time of this thread [ms]: unlike the wall clock, not inflated by other jobs on a
// shared machine.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

constexpr double kSuccessM = 0.2;
constexpr double kSuccessDeg = 2.0;
constexpr double kRecallRadiusM = 2.0;

// `frames` frames of the sensor at rest at T_world_body from t0_s, in the body frame.
std::vector<Eigen::Vector3d> render_cloud(const sim::World& world, const sim::Mid360& sensor,
                                          const Eigen::Isometry3d& T_body_lidar,
                                          const Eigen::Isometry3d& T_world_body, double t0_s,
                                          int frames, double crop_above_m) {
  const Eigen::Isometry3d T_world_lidar = T_world_body * T_body_lidar;
  std::vector<Eigen::Vector3d> out;
  for (int f = 0; f < frames; ++f) {
    const LidarScan scan = sensor.scan(
        world, [&](double) { return T_world_lidar; }, t0_s + f * sensor.frame_duration_s(),
        crop_above_m);
    for (const LidarPoint& p : scan.points) out.push_back(T_body_lidar * p.position());
  }
  return out;
}

double rotation_error_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return rad_to_deg(so3::log(a.transpose() * b).norm());
}

nlohmann::json run_reloc(const RelocOptions& o, Progress& progress) {
  const sim::World world = sim::World::builtin(o.world, /*with_moving_target=*/false);
  const sim::FlightPath path = sim::FlightPath::builtin(o.world, o.seed);
  const double crop = world.info().crop_above_m;
  LidarParams lidar;
  lidar.mount = LidarMount::kTilted;
  sim::Mid360Config mc;
  mc.seed = o.seed;
  const sim::Mid360 sensor(lidar, mc);
  const Eigen::Isometry3d T_body_lidar = lidar.T_body_lidar();
  lio::RelocalizerConfig cfg;
  cfg.lidar_origin_body = T_body_lidar.translation();

  // 1. Mapping run along the path with ground truth.
  lio::KeyframeDatabase db;
  mapping::VoxelMapConfig map_cfg;
  map_cfg.view_directions = true;  // the two faces of the maze's thin walls stay apart
  mapping::VoxelHashMap map(map_cfg);
  const sim::FlightPathConfig pcfg;
  const double t_end = path.duration_s();
  Eigen::Isometry3d last = Eigen::Isometry3d::Identity();
  bool have_last = false;
  for (double t = 0.0; t <= t_end; t += 0.05) {
    const Eigen::Isometry3d T = path.evaluate(t).T_world_body();
    if (have_last) {
      const double moved = (T.translation() - last.translation()).norm();
      const double turned = rotation_error_deg(T.linear(), last.linear());
      if (moved < o.keyframe_m && turned < o.keyframe_deg) continue;
    }
    last = T;
    have_last = true;
    const std::vector<Eigen::Vector3d> cloud_body =
        render_cloud(world, sensor, T_body_lidar, T, t, o.frames, crop);
    db.add(lio::make_keyframe(cloud_body, T, cfg));
    std::vector<Eigen::Vector3d> cloud_world, views_world;
    cloud_world.reserve(cloud_body.size());
    views_world.reserve(cloud_body.size());
    const Eigen::Vector3d origin_world = T * cfg.lidar_origin_body;
    for (const Eigen::Vector3d& p : cloud_body) {
      if (p.norm() < cfg.min_range_m) continue;  // the airframe
      cloud_world.push_back(T * p);
      views_world.push_back((origin_world - cloud_world.back()).normalized());
    }
    map.insert(cloud_world, views_world);
    progress.update(0.5 * t / t_end,
                    o.world + ": mapping, " + std::to_string(db.size()) + " keyframes");
  }
  EAROL_CHECK(db.size() >= 2, "bench reloc: the mapping run of " << o.world << " took " << db.size()
                                                                 << " keyframes");
  // The mount's field of view (level flight), for the rendered views and the view coverage.
  const yaw::MountVisibility visibility(lidar);
  const lio::FieldOfView fov = [&visibility](const Eigen::Vector3d& p_rel, double yaw_rad) {
    return visibility.is_visible(p_rel, yaw_rad);
  };
  // Views of the map at other headings from the keyframe positions (one per 0.5 m).
  const std::size_t real_keyframes = db.size();
  double virtual_ms = 0.0;
  {
    const auto t0 = Clock::now();
    std::vector<Eigen::Vector3d> positions;
    for (const lio::Keyframe& kf : db.keyframes()) {
      const Eigen::Vector3d p = kf.T_world_body.translation();
      if (std::none_of(positions.begin(), positions.end(),
                       [&](const Eigen::Vector3d& q) { return (q - p).norm() < 0.5; })) {
        positions.push_back(p);
      }
    }
    lio::VirtualViewConfig vcfg;
    vcfg.headings = o.virtual_headings;
    vcfg.sensor_height_m = cfg.lidar_origin_body.z();
    const std::vector<lio::Keyframe> views =
        lio::render_virtual_keyframes(map.points(), positions, fov, vcfg, cfg);
    for (const lio::Keyframe& kf : views) db.add(kf);
    virtual_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }

  // 2. Restarts.
  const lio::Relocalizer reloc(cfg, db, map, fov);
  std::mt19937_64 rng(0x5eed0000ULL + o.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> tilt(0.0, deg_to_rad(2.0));
  const double t_fly0 = pcfg.takeoff_s, t_fly1 = std::max(pcfg.takeoff_s, t_end - pcfg.landing_s);
  std::vector<double> ms, cpu_ms, err_m, err_deg, descriptor_ms, search_ms, registration_ms;
  int success = 0, false_accept = 0, refused = 0, recall_sh = 0, recall_sc = 0;
  int recall_any_sh = 0, recall_any_sc = 0;
  nlohmann::json reasons = nlohmann::json::object();
  nlohmann::json per_restart = nlohmann::json::array();
  for (int i = 0; i < o.restarts; ++i) {
    // A pose inside the mapped area, clear of the surfaces.
    Eigen::Isometry3d T_true = Eigen::Isometry3d::Identity();
    for (int attempt = 0;; ++attempt) {
      const double t = t_fly0 + uni(rng) * (t_fly1 - t_fly0);
      const double r = o.offset_m * std::sqrt(uni(rng)), a = 2.0 * kPi * uni(rng);
      Eigen::Vector3d p = path.evaluate(t).p_world;
      if (attempt < 200)
        p += Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.4 * (uni(rng) - 0.5));
      if (attempt >= 200 || world.distance(p) > 0.4) {
        T_true.translation() = p;
        break;
      }
    }
    const double roll = std::clamp(tilt(rng), -0.1, 0.1), pitch = std::clamp(tilt(rng), -0.1, 0.1);
    T_true.linear() = so3::from_roll_pitch_yaw(roll, pitch, kPi * (2.0 * uni(rng) - 1.0));
    const std::vector<Eigen::Vector3d> cloud =
        render_cloud(world, sensor, T_body_lidar, T_true, 10000.0 + 10.0 * i, o.frames, crop);
    // The fresh filter's gravity: the true one tilted by 0.3° about a random horizontal axis.
    const Eigen::Vector3d g_true_body = T_true.linear().transpose() * Eigen::Vector3d(0, 0, -1);
    const double axis = 2.0 * kPi * uni(rng);
    const Eigen::Vector3d g_body =
        so3::exp(deg_to_rad(0.3) * Eigen::Vector3d(std::cos(axis), std::sin(axis), 0.0)) *
        g_true_body;

    const auto t0 = Clock::now();
    const double cpu0 = thread_cpu_ms();
    const lio::RelocalizationResult res = reloc.relocalize(cloud, g_body);
    cpu_ms.push_back(thread_cpu_ms() - cpu0);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    descriptor_ms.push_back(res.descriptor_ms);
    search_ms.push_back(res.search_ms);
    registration_ms.push_back(res.registration_ms);

    const auto near_truth = [&](const std::vector<lio::KeyframeCandidate>& c) {
      return !c.empty() &&
             (db[static_cast<std::size_t>(c.front().index)].T_world_body.translation() -
              T_true.translation())
                     .norm() <= kRecallRadiusM;
    };
    recall_sh += near_truth(res.sh_candidates);
    recall_sc += near_truth(res.scan_context_candidates);
    // The rank of the first candidate near the truth (−1: none among those searched).
    const auto rank_near = [&](const std::vector<lio::KeyframeCandidate>& c) {
      for (std::size_t k = 0; k < c.size(); ++k) {
        if ((db[static_cast<std::size_t>(c[k].index)].T_world_body.translation() -
             T_true.translation())
                .norm() <= kRecallRadiusM) {
          return static_cast<int>(k);
        }
      }
      return -1;
    };
    const int rank_sh = rank_near(res.sh_candidates),
              rank_sc = rank_near(res.scan_context_candidates);
    recall_any_sh += rank_sh >= 0;
    recall_any_sc += rank_sc >= 0;
    nlohmann::json rj;
    rj["accepted"] = res.accepted();
    rj["ms"] = ms.back();
    rj["keyframe"] = res.keyframe;
    rj["rank_near_truth_sh"] = rank_sh;
    rj["rank_near_truth_scancontext"] = rank_sc;
    rj["inlier_ratio"] = res.inlier_ratio;
    rj["structure_inlier_ratio"] = res.structure_inlier_ratio;
    rj["structure_inliers"] = res.structure_inliers;
    rj["free_space_violation"] = res.free_space_violation;
    rj["view_coverage"] = res.view_coverage;
    rj["candidates_tried"] = res.candidates_tried;
    rj["hypotheses_passed"] = res.hypotheses_passed;
    const double e_m = (res.T_world_body.translation() - T_true.translation()).norm();
    const double e_deg = rotation_error_deg(res.T_world_body.linear(), T_true.linear());
    if (res.status == lio::RelocalizationResult::Status::kRejected) {
      rj["best_hypothesis_error_m"] = e_m;  // diagnosis: was the refused pose right?
      rj["best_hypothesis_error_deg"] = e_deg;
    }
    if (res.accepted()) {
      err_m.push_back(e_m);
      err_deg.push_back(e_deg);
      rj["error_m"] = e_m;
      rj["error_deg"] = e_deg;
      const Eigen::Vector3d e_xyz = res.T_world_body.translation() - T_true.translation();
      rj["error_xyz_m"] = {e_xyz.x(), e_xyz.y(), e_xyz.z()};
      if (e_m <= kSuccessM && e_deg <= kSuccessDeg) {
        ++success;
      } else {
        ++false_accept;
      }
    } else {
      ++refused;
      const std::string why = res.status == lio::RelocalizationResult::Status::kRejected
                                  ? lio::to_string(res.reason)
                                  : "no_candidates";
      reasons[why] = reasons.value(why, 0) + 1;
      rj["reason"] = why;
    }
    per_restart.push_back(rj);
    progress.update(0.5 + 0.5 * (i + 1) / o.restarts, o.world + ": restarts");
  }

  const double n = std::max(1, o.restarts);
  nlohmann::json j;
  j["world"] = o.world;
  j["seed"] = o.seed;
  j["restarts"] = o.restarts;
  j["keyframes"] = real_keyframes;
  j["virtual_keyframes"] = db.size() - real_keyframes;
  j["virtual_keyframes_ms"] = virtual_ms;
  j["map_points"] = map.num_points();
  j["frames_per_cloud"] = o.frames;
  j["reloc_success_pct"] = 100.0 * success / n;
  j["reloc_false_accept_pct"] = 100.0 * false_accept / n;
  j["reloc_refused_pct"] = 100.0 * refused / n;
  j["reloc_error_m_median"] = median(err_m);
  j["reloc_error_deg_median"] = median(err_deg);
  j["reloc_ms_median"] = median(ms);
  j["reloc_cpu_ms_median"] = median(cpu_ms);
  j["reloc_descriptor_ms_median"] = median(descriptor_ms);
  j["reloc_search_ms_median"] = median(search_ms);
  j["reloc_registration_ms_median"] = median(registration_ms);
  j["reloc_ms_max"] = ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end());
  j["descriptor_recall_at1_pct_sh"] = 100.0 * recall_sh / n;
  j["descriptor_recall_at1_pct_scancontext"] = 100.0 * recall_sc / n;
  j["descriptor_recall_at_candidates_pct_sh"] = 100.0 * recall_any_sh / n;
  j["descriptor_recall_at_candidates_pct_scancontext"] = 100.0 * recall_any_sc / n;
  j["sh_candidates"] = cfg.sh_candidates;
  j["scan_context_candidates"] = cfg.scan_context_candidates;
  j["refusal_reasons"] = reasons;
  j["success_rule"] = "accepted within 0.2 m and 2 deg of the true pose";
  j["recall_rule"] = "nearest keyframe by the descriptor within 2 m of the true position";
  j["timing"] =
      "wall clock (reloc_ms_*) and thread CPU time (reloc_cpu_ms_median) of "
      "Relocalizer::relocalize on one thread";
  j["per_restart"] = per_restart;
  return j;
}

}  // namespace

void add_bench_reloc_command(CLI::App& app, CommandRunner& runner) {
  CLI::App* bench = subcommand_group(app, "bench", "Benchmarks and experiments");
  CLI::App* cmd = bench->add_subcommand(
      "reloc", "Relocalization: map a built-in world, then restart from random poses in it");
  auto o = std::make_shared<RelocOptions>();
  cmd->add_option("--world", o->world, "built-in world: maze or outdoor")
      ->check(CLI::IsMember({"maze", "outdoor"}));
  cmd->add_option("--seed", o->seed, "seed of the path, the sensor and the restart poses");
  cmd->add_option("--restarts", o->restarts, "restarts from random poses")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--frames", o->frames, "MID360 frames per keyframe and per restart cloud")
      ->check(CLI::Range(1, 50));
  cmd->add_option("--keyframe-m", o->keyframe_m, "keyframe spacing along the path [m]")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--keyframe-deg", o->keyframe_deg, "keyframe spacing in heading [deg]")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--offset-m", o->offset_m,
                  "largest horizontal offset of a restart from the path [m]")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--virtual-headings", o->virtual_headings,
                  "views of the map rendered per keyframe position (0 = none)")
      ->check(CLI::Range(0, 360));
  cmd->add_option("--json", o->json_path, "write the results to this JSON file")->required();
  cmd->callback([&runner, o] {
    runner.run = [o] {
      Progress progress("bench reloc");
      const nlohmann::json j = run_reloc(*o, progress);
      write_json(o->json_path, j);
      progress.done(o->world + ": success " + std::to_string(j["reloc_success_pct"].get<double>()) +
                    " %");
      return kExitOk;
    };
  });
}

}  // namespace earol::app
