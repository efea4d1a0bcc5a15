// `earol eval --est A.tum --ref B.tum --json F`: trajectory accuracy (DESIGN.md contract).
#include <cstdio>
#include <memory>

#include "app_common.hpp"
#include "eval_json.hpp"
#include "earol/io/trajectory_eval.hpp"
#include "earol/io/tum.hpp"

namespace earol::app {

void add_eval_command(CLI::App& app, CommandRunner& runner) {
  struct Options {
    std::string est, ref, json;
    io::EvalConfig config;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Compare an estimated TUM trajectory with a reference: ATE (SE(3) Umeyama), z "
      "drift (first-pose position+yaw alignment), RPE over travelled-distance segments");
  cmd->add_option("--est", opt->est, "estimated trajectory (TUM: t x y z qx qy qz qw)")->required();
  cmd->add_option("--ref", opt->ref, "reference trajectory (TUM)")->required();
  cmd->add_option("--json", opt->json, "write the metrics as one JSON object to this file");
  cmd->add_option("--max-dt", opt->config.max_dt_s, "association tolerance between stamps [s]")
      ->capture_default_str();
  cmd->add_option("--segment-m", opt->config.segment_m, "RPE segment length [m]")
      ->capture_default_str();
  cmd->callback([&runner, opt] {
    runner.run = [opt] {
      opt->config.validate();
      const std::vector<io::TumPose> est = io::read_tum(opt->est);
      const std::vector<io::TumPose> ref = io::read_tum(opt->ref);
      const io::EvalResult r = io::evaluate_trajectory(est, ref, opt->config);
      std::printf(
          "matched %zu poses over %.1f s, %.1f m: ATE rmse %.4f m (max %.4f m), z drift max "
          "%.4f m, RPE %.3f %% / %.4f deg/m (%zu segments of %.0f m)\n",
          r.matched_poses, r.duration_s, r.ref_length_m, r.ate_rmse_m, r.ate_max_m, r.z_drift_max_m,
          r.rpe_trans_pct, r.rpe_rot_deg_per_m, r.rpe_segments, opt->config.segment_m);
      if (!opt->json.empty()) {
        nlohmann::json j = eval_json(r);
        j["est"] = opt->est;
        j["ref"] = opt->ref;
        j["est_poses"] = est.size();
        j["ref_poses"] = ref.size();
        j["segment_m"] = opt->config.segment_m;
        j["max_dt_s"] = opt->config.max_dt_s;
        write_json(opt->json, j);
      }
      return kExitOk;
    };
  });
}

}  // namespace earol::app
