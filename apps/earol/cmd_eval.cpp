// `earol eval --est A.tum --ref B.tum [--est-gravity G.txt] --json F`: trajectory accuracy
// (docs/design.md contract).
#include <cstdio>
#include <memory>

#include "app_common.hpp"
#include "eval_json.hpp"
#include "earol/io/trajectory_eval.hpp"
#include "earol/io/tum.hpp"

namespace earol::app {

void add_eval_command(CLI::App& app, CommandRunner& runner) {
  struct Options {
    std::string est, ref, json, est_gravity;
    io::EvalConfig config;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Compare an estimated TUM trajectory with a reference: ATE (SE(3) Umeyama), z "
      "drift (first-pose position+yaw alignment; levelled by the estimate's own gravity after "
      "the rest), RPE over travelled-distance segments");
  cmd->add_option("--est", opt->est, "estimated trajectory (TUM: t x y z qx qy qz qw)")->required();
  cmd->add_option("--ref", opt->ref, "reference trajectory (TUM)")->required();
  cmd->add_option("--est-gravity", opt->est_gravity,
                  "the estimator's gravity in the frame of --est ('t gx gy gz' lines; earol lio "
                  "writes trajectory_map.tum and its gravity_map.txt) for z_drift_max_m_levelled; default: --est is levelled");
  cmd->add_option("--rest-s", opt->config.rest_s,
                  "resting start after the reference's first stamp: the levelled z drift aligns "
                  "at the first pose after it [s]")
      ->capture_default_str();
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
      const std::vector<io::StampedGravity> gravity =
          opt->est_gravity.empty() ? std::vector<io::StampedGravity>{}
                                   : io::read_gravity(opt->est_gravity);
      const io::EvalResult r = io::evaluate_trajectory(est, ref, opt->config, gravity);
      std::printf(
          "matched %zu poses over %.1f s, %.1f m: ATE rmse %.4f m (max %.4f m), z drift max "
          "%.4f m (levelled, from %.1f s: %.4f m, by the last gravity %.4f m), RPE %.3f %% / %.4f deg/m (%zu segments of "
          "%.0f m)\n",
          r.matched_poses, r.duration_s, r.ref_length_m, r.ate_rmse_m, r.ate_max_m, r.z_drift_max_m,
          r.levelled_alignment_stamp_s, r.z_drift_max_m_levelled, r.z_drift_max_m_levelled_final,
          r.rpe_trans_pct, r.rpe_rot_deg_per_m, r.rpe_segments, opt->config.segment_m);
      if (!opt->json.empty()) {
        nlohmann::json j = eval_json(r);
        j["est"] = opt->est;
        j["ref"] = opt->ref;
        j["est_poses"] = est.size();
        j["ref_poses"] = ref.size();
        j["segment_m"] = opt->config.segment_m;
        j["max_dt_s"] = opt->config.max_dt_s;
        j["rest_s"] = opt->config.rest_s;
        j["est_gravity"] = opt->est_gravity;
        write_json(opt->json, j);
      }
      return kExitOk;
    };
  });
}

}  // namespace earol::app
