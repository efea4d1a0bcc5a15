#pragma once
/// \file
/// The trajectory-accuracy fields of `earol eval` and `earol bench localization` (docs/design.md
/// names), written once so that both commands report the same contract.

#include <nlohmann/json.hpp>

#include "earol/io/trajectory_eval.hpp"

namespace earol::app {

inline nlohmann::json eval_json(const io::EvalResult& r) {
  nlohmann::json j;
  j["matched_poses"] = r.matched_poses;
  j["ate_rmse_m"] = r.ate_rmse_m;
  j["ate_max_m"] = r.ate_max_m;
  j["ate_mean_m"] = r.ate_mean_m;
  j["z_drift_max_m"] = r.z_drift_max_m;
  j["z_drift_max_m_levelled"] = r.z_drift_max_m_levelled;
  j["z_drift_max_m_levelled_final"] = r.z_drift_max_m_levelled_final;
  j["levelled_alignment_stamp_s"] = r.levelled_alignment_stamp_s;
  j["rpe_trans_pct"] = r.rpe_trans_pct;
  j["rpe_rot_deg_per_m"] = r.rpe_rot_deg_per_m;
  j["rpe_segments"] = r.rpe_segments;
  j["ref_length_m"] = r.ref_length_m;
  j["duration_s"] = r.duration_s;
  return j;
}

}  // namespace earol::app
