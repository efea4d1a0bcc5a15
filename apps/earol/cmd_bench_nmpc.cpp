// `earol bench nmpc --json F`: closed-loop tracking of the NMPC and the geometric baseline
// against the simulator's quadrotor with model mismatch (+10 % mass, unmodelled linear drag,
// motor lag, body-rate inner loop), controller at 50 Hz, simulator at 1 kHz. References: a
// figure-8 at 3 m/s peak, every real flown EuRoC trajectory found under
// $EAROL_DATA_DIR/trajectories (fitted with a smoothing quintic B-spline; skipped, saying
// so, without it), and a climb that asks for more than the thrust limit.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <vector>

#include "app_common.hpp"
#include "earol/core/so3.hpp"
#include "earol/io/tum.hpp"
#include "earol/nmpc/geometric_controller.hpp"
#include "earol/nmpc/nmpc_controller.hpp"
#include "earol/nmpc/reference_trajectories.hpp"
#include "earol/sim/quadrotor.hpp"

namespace earol::app {
namespace {

struct BenchOptions {
  std::string json_path;
  double control_rate_hz = 50.0;
  double mass_scale = 1.1;
  bool drag = true;
  bool motor_lag = true;
  double pos_noise_m = 0.0;
  double vel_noise_mps = 0.0;
  double max_euroc_s = 0.0;  // 0 = whole file
  int max_iterations = 0;    // 0 = config default
  unsigned seed = 1;
};

struct Case {
  std::string name;
  Trajectory trajectory;
  nmpc::YawProfile yaw;
  double eval_end_s = 0.0;  // evaluate over [start, start + eval_end_s]
};

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

nlohmann::json run_case(const Case& c, nmpc::Controller& controller, const PlatformParams& pf,
                        const BenchOptions& opt) {
  sim::QuadrotorConfig qc;
  qc.mass_scale = opt.mass_scale;
  qc.drag = opt.drag;
  qc.motor_lag = opt.motor_lag;
  qc.seed = opt.seed;
  sim::Quadrotor quad(pf, qc);

  // Start on the reference: position, velocity and the flat attitude, rotors at the thrust
  // the true (heavier) vehicle needs there, so both controllers start alike.
  const double t0 = c.trajectory.start_time_s();
  const nmpc::ReferencePoint r0 = nmpc::sample_reference(c.trajectory, c.yaw, t0);
  nmpc::ModelParams true_model;
  true_model.mass_kg = pf.mass_kg * opt.mass_scale;
  const nmpc::FlatState fs0 = nmpc::flat_state(r0, true_model);
  sim::QuadrotorState s0;
  s0.t_s = t0;
  s0.p_world = r0.p_world;
  s0.v_world = r0.v_world;
  s0.R_world_body = fs0.q_world_body.toRotationMatrix();
  s0.rotor_thrust_n.setConstant(std::min(fs0.thrust_n, pf.max_thrust_n) / 4.0);
  quad.reset(s0);
  controller.reset();

  std::mt19937 rng(opt.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double dt_ctl = 1.0 / opt.control_rate_hz;
  const int sim_per_ctl = std::max(1, static_cast<int>(std::lround(dt_ctl / qc.step_s)));
  std::vector<double> solve_ms, solve_cpu_ms;
  double sq_err = 0.0, max_err = 0.0, sum_iter = 0.0;
  long samples = 0, calls = 0, thrust_sat = 0, any_sat = 0, non_finite = 0;
  const double t_end = t0 + c.eval_end_s;
  while (quad.state().t_s < t_end - 1e-9) {
    const sim::QuadrotorState& s = quad.state();
    OdometryState odo;
    odo.stamp_s = s.t_s;
    odo.T_world_body.linear() = s.R_world_body;
    odo.T_world_body.translation() =
        s.p_world + opt.pos_noise_m * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    odo.v_world =
        s.v_world + opt.vel_noise_mps * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    odo.omega_body = s.omega_body;
    odo.health = OdometryHealth::kOk;
    const double cpu0 = thread_cpu_ms();
    const nmpc::SolveResult r = controller.track(odo, c.trajectory, c.yaw);
    solve_cpu_ms.push_back(thread_cpu_ms() - cpu0);
    solve_ms.push_back(r.solve_ms);
    ++calls;
    sum_iter += r.iterations;
    if (r.saturated) ++any_sat;
    if (r.command.thrust_n <= 1e-9 || r.command.thrust_n >= pf.max_thrust_n - 1e-9) ++thrust_sat;
    if (!std::isfinite(r.command.thrust_n) || !r.command.body_rate_rads.allFinite()) ++non_finite;
    for (int i = 0; i < sim_per_ctl; ++i) {
      quad.step(r.command, qc.step_s);
      const double e = (quad.state().p_world - c.trajectory.position(quad.state().t_s - t0)).norm();
      sq_err += e * e;
      max_err = std::max(max_err, std::isfinite(e) ? e : 1e9);
      ++samples;
    }
  }
  nlohmann::json j;
  j["rmse_pos_m"] = std::sqrt(sq_err / std::max<long>(1, samples));
  j["max_pos_err_m"] = max_err;
  j["solve_ms_median"] = percentile(solve_ms, 0.5);
  j["solve_ms_p99"] = percentile(solve_ms, 0.99);
  j["solve_cpu_ms_median"] = percentile(solve_cpu_ms, 0.5);
  j["solve_cpu_ms_p99"] = percentile(solve_cpu_ms, 0.99);
  j["thrust_saturation_pct"] = 100.0 * thrust_sat / std::max<long>(1, calls);
  j["input_saturation_pct"] = 100.0 * any_sat / std::max<long>(1, calls);
  j["non_finite_commands"] = non_finite;
  j["iterations_mean"] = sum_iter / std::max<long>(1, calls);
  j["control_steps"] = calls;
  j["duration_s"] = c.eval_end_s;
  j["estimated_thrust_scale_error"] = controller.estimator().thrust_scale_error();
  const Eigen::Vector3d d = controller.estimator().accel_disturbance_world();
  j["estimated_accel_disturbance_world"] = {d.x(), d.y(), d.z()};
  return j;
}

/// A real flown trajectory: positions shifted so the lowest point is 1 m above the
/// simulator's ground, yaw unwrapped; both fitted with the smoothing spline.
Case euroc_case(const std::string& path, double max_s) {
  const std::vector<io::TumPose> poses = io::read_tum(path);
  EAROL_CHECK(poses.size() >= 100, "'" << path << "' holds only " << poses.size() << " poses");
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p, yaw;
  double min_z = 1e300, prev_yaw = 0.0, unwrapped = 0.0;
  for (std::size_t i = 0; i < poses.size(); i += 4) {  // 50 Hz is plenty for the fit
    if (max_s > 0.0 && poses[i].stamp_s - poses.front().stamp_s > max_s) break;
    t.push_back(poses[i].stamp_s);
    p.push_back(poses[i].T.translation());
    min_z = std::min(min_z, p.back().z());
    // Heading of the body x axis (the IMU frame of EuRoC has x roughly forward).
    const Eigen::Matrix3d R = poses[i].T.linear();
    const double y = std::atan2(R(1, 0), R(0, 0));
    if (t.size() == 1) {
      unwrapped = y;
    } else {
      unwrapped += so3::wrap_angle(y - prev_yaw);
    }
    prev_yaw = y;
    yaw.push_back(Eigen::Vector3d(unwrapped, 0.0, 0.0));
  }
  for (Eigen::Vector3d& q : p) q.z() += 1.0 - min_z;
  Case c;
  const std::string stem = std::filesystem::path(path).stem().string();
  c.name = stem.rfind("euroc_", 0) == 0 ? stem : "euroc_" + stem;
  c.trajectory = nmpc::fit_trajectory(t, p);
  const Trajectory yaw_fit = nmpc::fit_trajectory(t, yaw);
  c.yaw = [yaw_fit](double ts) {
    const double tau = ts - yaw_fit.start_time_s();
    return nmpc::YawSample{yaw_fit.position(tau).x(),
                           tau < yaw_fit.duration() ? yaw_fit.velocity(tau).x() : 0.0};
  };
  c.eval_end_s = c.trajectory.duration() - 1.0;
  return c;
}

int run_bench(const BenchOptions& opt) {
  EAROL_CHECK(opt.control_rate_hz > 0.0 && opt.control_rate_hz <= 1000.0,
              "--rate-hz must be in (0, 1000], got " << opt.control_rate_hz);
  EAROL_CHECK(opt.mass_scale > 0.0, "--mass-scale must be positive, got " << opt.mass_scale);
  const PlatformParams pf;
  nmpc::Config cfg;
  if (opt.max_iterations > 0) cfg.max_iterations = opt.max_iterations;
  cfg.validate();

  std::vector<Case> cases;
  {
    nmpc::FigureEight f8;  // 3 m × 1.5 m half-axes, 3 m/s at the crossing
    f8.laps = 2.0;
    Case c;
    c.name = "figure8";
    c.trajectory = f8.trajectory();
    c.yaw = nmpc::constant_yaw(0.0);
    c.eval_end_s = c.trajectory.duration() - cfg.horizon_s;  // the end stops abruptly
    cases.push_back(std::move(c));
  }
  nlohmann::json skipped = nlohmann::json::array();
  const char* data_root = std::getenv("EAROL_DATA_DIR");
  const std::filesystem::path traj_dir =
      data_root && *data_root ? std::filesystem::path(data_root) / "trajectories" : "";
  if (traj_dir.empty() || !std::filesystem::is_directory(traj_dir)) {
    const std::string why = "EuRoC trajectories skipped: EAROL_DATA_DIR/trajectories not found";
    std::fprintf(stderr, "%s\n", why.c_str());
    skipped.push_back(why);
  } else {
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(traj_dir)) {
      if (e.path().extension() == ".tum") files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    for (const std::string& f : files) cases.push_back(euroc_case(f, opt.max_euroc_s));
    if (files.empty()) skipped.push_back("no .tum files in " + traj_dir.string());
  }
  {
    // Straight up at 3 g for 2 s: needs about 4 × the weight, more than the 2.67 the
    // airframe has. Tracked as well as possible within bounds.
    Trajectory::Coefficients co = Trajectory::Coefficients::Zero(3, 3);
    co.col(0) = Eigen::Vector3d(0, 0, 1.5);
    co.col(2) = Eigen::Vector3d(0, 0, 0.5 * 3.0 * kGravity);
    Case c;
    c.name = "climb_beyond_thrust_limit";
    c.trajectory.add_piece(2.0, co);
    c.yaw = nmpc::constant_yaw(0.0);
    c.eval_end_s = 1.5;
    cases.push_back(std::move(c));
  }

  nlohmann::json results = nlohmann::json::object();
  Progress progress("bench nmpc");
  const std::size_t total = cases.size() * 2;
  std::size_t done = 0;
  for (const Case& c : cases) {
    nmpc::NmpcController nmpc_ctl(cfg, pf);
    nmpc::GeometricController geo_ctl(cfg, pf);
    for (nmpc::Controller* ctl :
         {static_cast<nmpc::Controller*>(&nmpc_ctl), static_cast<nmpc::Controller*>(&geo_ctl)}) {
      progress.update(static_cast<double>(done) / total, c.name + " / " + ctl->name());
      results[c.name][ctl->name()] = run_case(c, *ctl, pf, opt);
      ++done;
    }
  }
  progress.done();

  const nlohmann::json& f8 = results["figure8"];
  nlohmann::json goals;
  goals["nmpc_solve_ms_median_le_1"] = f8["nmpc"]["solve_ms_median"].get<double>() <= 1.0;
  goals["nmpc_solve_ms_p99_le_2"] = f8["nmpc"]["solve_ms_p99"].get<double>() <= 2.0;
  goals["figure8_nmpc_rmse_le_0.05"] = f8["nmpc"]["rmse_pos_m"].get<double>() <= 0.05;
  bool better_everywhere = true;
  for (const Case& c : cases) {
    if (c.name == "climb_beyond_thrust_limit") continue;
    better_everywhere =
        better_everywhere && results[c.name]["nmpc"]["rmse_pos_m"].get<double>() <
                                 results[c.name]["geometric"]["rmse_pos_m"].get<double>();
  }
  goals["nmpc_better_than_geometric_on_all_references"] = better_everywhere;
  const nlohmann::json& climb = results["climb_beyond_thrust_limit"]["nmpc"];
  goals["over_limit_reference_saturates_without_nan"] =
      climb["thrust_saturation_pct"].get<double>() > 0.0 && climb["non_finite_commands"] == 0;

  nlohmann::json out;
  out["results"] = results;
  out["goals"] = goals;
  out["skipped"] = skipped;
  out["setup"] = {{"control_rate_hz", opt.control_rate_hz},
                  {"horizon_steps", nmpc::kHorizonSteps},
                  {"horizon_s", cfg.horizon_s},
                  {"max_iterations", cfg.max_iterations},
                  {"sim_step_s", 1e-3},
                  {"mass_scale", opt.mass_scale},
                  {"drag", opt.drag},
                  {"motor_lag", opt.motor_lag},
                  {"pos_noise_m", opt.pos_noise_m},
                  {"vel_noise_mps", opt.vel_noise_mps},
                  {"seed", opt.seed}};
  for (auto it = results.begin(); it != results.end(); ++it) {
    for (const char* name : {"nmpc", "geometric"}) {
      const nlohmann::json& r = it.value()[name];
      std::printf(
          "%-28s %-9s rmse %.4f m  max %.4f m  solve median %.3f ms  p99 %.3f ms  "
          "thrust sat %.1f %%\n",
          it.key().c_str(), name, r["rmse_pos_m"].get<double>(), r["max_pos_err_m"].get<double>(),
          r["solve_ms_median"].get<double>(), r["solve_ms_p99"].get<double>(),
          r["thrust_saturation_pct"].get<double>());
    }
  }
  if (!opt.json_path.empty()) write_json(opt.json_path, out);
  return kExitOk;
}

}  // namespace

void add_bench_nmpc_command(CLI::App& app, CommandRunner& runner) {
  CLI::App* bench = subcommand_group(app, "bench", "Benchmarks and experiments");
  CLI::App* cmd = bench->add_subcommand(
      "nmpc",
      "Closed-loop NMPC vs geometric SE(3) tracking against the simulated quadrotor "
      "with model mismatch (figure-8, real EuRoC flights, an over-limit climb)");
  auto opt = std::make_shared<BenchOptions>();
  cmd->add_option("--json", opt->json_path, "write the results as one JSON object");
  cmd->add_option("--rate-hz", opt->control_rate_hz, "controller rate [Hz]")->capture_default_str();
  cmd->add_option("--mass-scale", opt->mass_scale, "true mass / nominal mass")
      ->capture_default_str();
  cmd->add_option("--pos-noise-m", opt->pos_noise_m, "odometry position noise std [m]")
      ->capture_default_str();
  cmd->add_option("--vel-noise-mps", opt->vel_noise_mps, "odometry velocity noise std [m/s]")
      ->capture_default_str();
  cmd->add_option("--max-euroc-s", opt->max_euroc_s,
                  "use at most this much of each EuRoC file "
                  "[s] (0 = all)")
      ->capture_default_str();
  cmd->add_option("--iterations", opt->max_iterations, "NMPC iterations per call (0 = default)");
  cmd->add_option("--seed", opt->seed, "seed of the odometry noise")->capture_default_str();
  auto no_drag = std::make_shared<bool>(false);
  auto no_lag = std::make_shared<bool>(false);
  cmd->add_flag("--no-drag", *no_drag, "switch the simulator's drag off");
  cmd->add_flag("--no-motor-lag", *no_lag, "switch the simulator's motor lag off");
  cmd->callback([&runner, opt, no_drag, no_lag] {
    runner.run = [opt, no_drag, no_lag] {
      BenchOptions o = *opt;
      o.drag = !*no_drag;
      o.motor_lag = !*no_lag;
      return run_bench(o);
    };
  });
}

}  // namespace earol::app
