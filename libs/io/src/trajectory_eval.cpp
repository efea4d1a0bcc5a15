// Trajectory accuracy metrics of `earol eval` (docs/design.md; see trajectory_eval.hpp).
#include "earol/io/trajectory_eval.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"

namespace earol::io {

void EvalConfig::validate() const {
  EAROL_CHECK(std::isfinite(max_dt_s) && max_dt_s > 0.0,
              "eval: max_dt_s must be positive, got " << max_dt_s);
  EAROL_CHECK(std::isfinite(segment_m) && segment_m > 0.0,
              "eval: segment_m must be positive, got " << segment_m);
  EAROL_CHECK(std::isfinite(rest_s) && rest_s >= 0.0, "eval: rest_s must be >= 0, got " << rest_s);
  EAROL_CHECK(!std::isinf(reference_start_s), "eval: reference_start_s must be finite or NaN");
}

namespace {

void check_trajectory(const std::vector<TumPose>& poses, const char* name) {
  EAROL_CHECK(!poses.empty(), "eval: the " << name << " trajectory is empty");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EAROL_CHECK(std::isfinite(poses[i].stamp_s) && poses[i].T.matrix().allFinite(),
                "eval: " << name << " pose " << i << " is not finite");
    EAROL_CHECK(i == 0 || poses[i].stamp_s > poses[i - 1].stamp_s,
                "eval: " << name << " stamps must increase, pose " << i << " at "
                         << poses[i].stamp_s << " s follows " << poses[i - 1].stamp_s << " s");
  }
}

double yaw_of(const Eigen::Matrix3d& R) {
  // Heading of the body x axis projected on the horizontal plane.
  return std::atan2(R(1, 0), R(0, 0));
}

double rotation_angle_rad(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle(); }

/// Index of the gravity stamp nearest to t (gravity sorted, not empty).
std::size_t nearest_gravity(const std::vector<StampedGravity>& gravity, double t) {
  const auto it = std::lower_bound(gravity.begin(), gravity.end(), t,
                                   [](const StampedGravity& g, double s) { return g.stamp_s < s; });
  if (it == gravity.end()) return gravity.size() - 1;
  const std::size_t k = static_cast<std::size_t>(it - gravity.begin());
  if (k > 0 && std::abs(gravity[k - 1].stamp_s - t) <= std::abs(gravity[k].stamp_s - t)) return k - 1;
  return k;
}

}  // namespace

Eigen::Matrix3d levelling_rotation(const Eigen::Vector3d& gravity) {
  const double norm = gravity.norm();
  EAROL_CHECK(gravity.allFinite() && norm > 0.0,
              "levelling: gravity must be finite and non-zero, got " << gravity.transpose());
  const Eigen::Vector3d down = gravity / norm;
  const Eigen::Vector3d axis = down.cross(-Eigen::Vector3d::UnitZ());
  const double s = axis.norm();
  const double c = -down.z();
  EAROL_CHECK(s > 1e-12 || c > 0.0,
              "levelling: gravity points up (" << gravity.transpose() << "): no unique levelling");
  if (s <= 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(std::atan2(s, c), axis / s).toRotationMatrix();
}

std::vector<StampedGravity> parse_gravity(const std::string& text, const std::string& origin) {
  std::vector<StampedGravity> out;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    StampedGravity g;
    std::string extra;
    const bool ok = static_cast<bool>(fields >> g.stamp_s >> g.gravity.x() >> g.gravity.y() >>
                                      g.gravity.z()) &&
                    !(fields >> extra);
    EAROL_CHECK(ok, origin << ":" << line_no << ": expected 't gx gy gz', got '" << line << "'");
    EAROL_CHECK(std::isfinite(g.stamp_s) && g.gravity.allFinite() && g.gravity.norm() > 0.0,
                origin << ":" << line_no << ": gravity must be finite and non-zero");
    EAROL_CHECK(out.empty() || g.stamp_s > out.back().stamp_s,
                origin << ":" << line_no << ": stamp " << g.stamp_s << " s does not follow "
                       << out.back().stamp_s << " s");
    out.push_back(g);
  }
  return out;
}

std::vector<StampedGravity> read_gravity(const std::string& path) {
  std::ifstream in(path);
  EAROL_CHECK(in.good(), "cannot open gravity file '" << path << "'");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_gravity(text.str(), path);
}

std::string format_gravity(const std::vector<StampedGravity>& gravity) {
  std::ostringstream out;
  out << "# t gx gy gz: gravity estimate in the trajectory's frame [s, m/s^2]\n";
  out << std::setprecision(17);
  for (const StampedGravity& g : gravity) {
    EAROL_CHECK(std::isfinite(g.stamp_s) && g.gravity.allFinite(),
                "gravity at " << g.stamp_s << " s is not finite");
    out << g.stamp_s << ' ' << g.gravity.x() << ' ' << g.gravity.y() << ' ' << g.gravity.z()
        << '\n';
  }
  return out.str();
}

void write_gravity(const std::string& path, const std::vector<StampedGravity>& gravity) {
  const std::string text = format_gravity(gravity);
  std::ofstream out(path);
  EAROL_CHECK(out.good(), "cannot write gravity file '" << path << "'");
  out << text;
  out.flush();
  EAROL_CHECK(out.good(), "writing gravity file '" << path << "' failed");
}

std::vector<std::pair<std::size_t, std::size_t>> associate_poses(const std::vector<TumPose>& est,
                                                                 const std::vector<TumPose>& ref,
                                                                 double max_dt_s) {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  std::vector<bool> used(ref.size(), false);
  std::size_t j = 0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const double t = est[i].stamp_s;
    // Both are sorted: the nearest reference is at j or j + 1 after advancing past t.
    while (j + 1 < ref.size() && ref[j + 1].stamp_s <= t) ++j;
    std::size_t best = j;
    if (j + 1 < ref.size() && std::abs(ref[j + 1].stamp_s - t) < std::abs(ref[j].stamp_s - t)) {
      best = j + 1;
    }
    if (ref.empty() || used[best] || std::abs(ref[best].stamp_s - t) > max_dt_s) continue;
    used[best] = true;
    pairs.emplace_back(i, best);
  }
  return pairs;
}

ReferenceSelector::ReferenceSelector(double max_dt_s) : max_dt_s_(max_dt_s) {
  EAROL_CHECK(std::isfinite(max_dt_s) && max_dt_s > 0.0,
              "ReferenceSelector: max_dt_s must be positive, got " << max_dt_s);
}

void ReferenceSelector::add_reference(const TumPose& pose) {
  EAROL_CHECK(std::isfinite(pose.stamp_s), "ReferenceSelector: reference stamp is not finite");
  EAROL_CHECK(window_.empty() || pose.stamp_s > window_.back().pose.stamp_s,
              "ReferenceSelector: reference stamp " << pose.stamp_s << " s after "
                                                    << window_.back().pose.stamp_s << " s");
  window_.push_back({next_index_++, pose});
  resolve(false);
}

void ReferenceSelector::add_estimate_stamp(double stamp_s) {
  EAROL_CHECK(std::isfinite(stamp_s) && stamp_s >= last_estimate_s_,
              "ReferenceSelector: estimate stamp " << stamp_s << " s after " << last_estimate_s_
                                                   << " s");
  last_estimate_s_ = stamp_s;
  pending_.push_back(stamp_s);
  resolve(false);
}

const std::vector<TumPose>& ReferenceSelector::finish() {
  resolve(true);
  return kept_;
}

std::size_t ReferenceSelector::last_at_or_before(double t_s) const {
  std::size_t j = 0;
  while (j + 1 < window_.size() && window_[j + 1].pose.stamp_s <= t_s) ++j;
  return j;
}

void ReferenceSelector::resolve(bool final) {
  // associate_poses(): j = the last reference at or before t (the first one if none is), the
  // candidate j + 1 wins only if strictly nearer; a reference is used at most once.
  while (!pending_.empty() && !window_.empty()) {
    const double t = pending_.front();
    const std::size_t j = last_at_or_before(t);
    const bool has_next = j + 1 < window_.size();
    if (!has_next && !final && window_[j].pose.stamp_s <= t) return;  // j + 1 not arrived yet
    std::size_t best = j;
    if (has_next && std::abs(window_[j + 1].pose.stamp_s - t) < std::abs(window_[j].pose.stamp_s - t)) {
      best = j + 1;
    }
    const Sample& b = window_[best];
    if (b.index != last_kept_index_ && std::abs(b.pose.stamp_s - t) <= max_dt_s_) {
      kept_.push_back(b.pose);
      last_kept_index_ = b.index;
    }
    pending_.pop_front();
    // Later stamps are ≥ t: their j is at or after this one, so what precedes it is not needed.
    for (std::size_t k = 0; k < j; ++k) window_.pop_front();
  }
  // Every later stamp is ≥ the last one: its j is at or after the last reference at or before
  // it, so the references before that one are not needed.
  if (pending_.empty()) {
    const std::size_t j = last_at_or_before(last_estimate_s_);
    if (!window_.empty() && window_[j].pose.stamp_s <= last_estimate_s_) {
      for (std::size_t k = 0; k < j; ++k) window_.pop_front();
    }
  }
}

std::size_t ReferenceSelector::memory_bytes() const {
  return kept_.capacity() * sizeof(TumPose) + window_.size() * sizeof(Sample) +
         pending_.size() * sizeof(double);
}

Eigen::Isometry3d umeyama_se3(const std::vector<Eigen::Vector3d>& est,
                              const std::vector<Eigen::Vector3d>& ref) {
  EAROL_CHECK(est.size() == ref.size() && est.size() >= 2,
              "umeyama: needs ≥ 2 point pairs, got " << est.size() << " and " << ref.size());
  const double n = static_cast<double>(est.size());
  Eigen::Vector3d mean_est = Eigen::Vector3d::Zero(), mean_ref = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < est.size(); ++i) {
    mean_est += est[i];
    mean_ref += ref[i];
  }
  mean_est /= n;
  mean_ref /= n;
  // Umeyama (1991) Eq. (38)–(40) without scale: Σ = 1/n Σ (ref − μ_ref)(est − μ_est)ᵀ = U D Vᵀ,
  // R = U S Vᵀ with S = diag(1, 1, det(U)det(V)), t = μ_ref − R μ_est.
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < est.size(); ++i) {
    sigma += (ref[i] - mean_ref) * (est[i] - mean_est).transpose();
  }
  sigma /= n;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) S(2, 2) = -1.0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = svd.matrixU() * S * svd.matrixV().transpose();
  T.translation() = mean_ref - T.linear() * mean_est;
  return T;
}

EvalResult evaluate_trajectory(const std::vector<TumPose>& est, const std::vector<TumPose>& ref,
                               const EvalConfig& config,
                               const std::vector<StampedGravity>& est_gravity) {
  config.validate();
  check_trajectory(est, "estimated");
  check_trajectory(ref, "reference");
  for (std::size_t i = 0; i < est_gravity.size(); ++i) {
    EAROL_CHECK(std::isfinite(est_gravity[i].stamp_s) && est_gravity[i].gravity.allFinite() &&
                    est_gravity[i].gravity.norm() > 0.0,
                "eval: gravity " << i << " is not finite or zero");
    EAROL_CHECK(i == 0 || est_gravity[i].stamp_s > est_gravity[i - 1].stamp_s,
                "eval: gravity stamps must increase, " << i << " at " << est_gravity[i].stamp_s
                                                      << " s");
  }
  const auto pairs = associate_poses(est, ref, config.max_dt_s);
  EAROL_CHECK(pairs.size() >= 2,
              "eval: only " << pairs.size() << " pose(s) match within " << config.max_dt_s
                            << " s (estimate " << est.front().stamp_s << "–" << est.back().stamp_s
                            << " s, reference " << ref.front().stamp_s << "–" << ref.back().stamp_s
                            << " s); check the clocks or --max-dt");
  const std::size_t n = pairs.size();
  std::vector<Eigen::Isometry3d> T_est(n), T_ref(n);
  std::vector<Eigen::Vector3d> p_est(n), p_ref(n);
  for (std::size_t k = 0; k < n; ++k) {
    T_est[k] = est[pairs[k].first].T;
    T_ref[k] = ref[pairs[k].second].T;
    p_est[k] = T_est[k].translation();
    p_ref[k] = T_ref[k].translation();
  }

  EvalResult result;
  result.matched_poses = n;
  result.duration_s = ref[pairs.back().second].stamp_s - ref[pairs.front().second].stamp_s;

  // ATE: rigid alignment of all matched positions, then position error per pose.
  result.T_ref_est = umeyama_se3(p_est, p_ref);
  double sum_sq = 0.0, sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double e = (p_ref[k] - result.T_ref_est * p_est[k]).norm();
    sum_sq += e * e;
    sum += e;
    result.ate_max_m = std::max(result.ate_max_m, e);
  }
  result.ate_rmse_m = std::sqrt(sum_sq / static_cast<double>(n));
  result.ate_mean_m = sum / static_cast<double>(n);

  // z drift: align the first pose in position and yaw only. Both frames are gravity-aligned,
  // so an initial tilt error shows up as drift, as it should (docs/design.md).
  const double dyaw = yaw_of(T_ref[0].linear()) - yaw_of(T_est[0].linear());
  const Eigen::Matrix3d R_yaw =
      Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d p_aligned = R_yaw * (p_est[k] - p_est[0]) + p_ref[0];
    result.z_drift_max_m = std::max(result.z_drift_max_m, std::abs(p_aligned.z() - p_ref[k].z()));
  }

  // Levelled z drift (issue 20): every estimated pose levelled by the estimator's own gravity
  // at that pose, about the alignment pose's position, then aligned in position and yaw at
  // the first matched pose after the resting start. An estimator whose frame is the tilted
  // first IMU frame and one that outputs a levelled frame are then measured alike.
  const double t_start =
      std::isnan(config.reference_start_s) ? ref.front().stamp_s : config.reference_start_s;
  std::size_t k0 = 0;
  while (k0 + 1 < n && ref[pairs[k0].second].stamp_s < t_start + config.rest_s) ++k0;
  result.levelled_alignment_stamp_s = est[pairs[k0].first].stamp_s;
  std::vector<Eigen::Matrix3d> R_level(n, Eigen::Matrix3d::Identity());
  if (!est_gravity.empty()) {
    for (std::size_t k = k0; k < n; ++k) {
      const double t = est[pairs[k].first].stamp_s;
      const StampedGravity& g = est_gravity[nearest_gravity(est_gravity, t)];
      EAROL_CHECK(std::abs(g.stamp_s - t) <= config.max_dt_s,
                  "eval: no gravity estimate within " << config.max_dt_s << " s of the pose at " << t
                                                      << " s (nearest " << g.stamp_s << " s)");
      R_level[k] = levelling_rotation(g.gravity);
    }
  }
  const double dyaw_level = yaw_of(T_ref[k0].linear()) - yaw_of(R_level[k0] * T_est[k0].linear());
  const Eigen::Matrix3d R_yaw_level =
      Eigen::AngleAxisd(dyaw_level, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (std::size_t k = k0; k < n; ++k) {
    const Eigen::Vector3d p_aligned = R_yaw_level * R_level[k] * (p_est[k] - p_est[k0]) + p_ref[k0];
    result.z_drift_max_m_levelled =
        std::max(result.z_drift_max_m_levelled, std::abs(p_aligned.z() - p_ref[k].z()));
  }
  // Every pose levelled by the last gravity estimate (one rotation for the whole trajectory).
  const Eigen::Matrix3d& R_final = R_level[n - 1];
  const double dyaw_final = yaw_of(T_ref[k0].linear()) - yaw_of(R_final * T_est[k0].linear());
  const Eigen::Matrix3d R_yaw_final =
      Eigen::AngleAxisd(dyaw_final, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (std::size_t k = k0; k < n; ++k) {
    const Eigen::Vector3d p_aligned = R_yaw_final * R_final * (p_est[k] - p_est[k0]) + p_ref[k0];
    result.z_drift_max_m_levelled_final =
        std::max(result.z_drift_max_m_levelled_final, std::abs(p_aligned.z() - p_ref[k].z()));
  }

  // RPE: every matched pose starts a segment ending at the first pose ≥ segment_m further along
  // the reference path; errors are divided by that segment's travelled length.
  std::vector<double> dist(n, 0.0);
  for (std::size_t k = 1; k < n; ++k) dist[k] = dist[k - 1] + (p_ref[k] - p_ref[k - 1]).norm();
  result.ref_length_m = dist.back();
  double trans_sum = 0.0, rot_sum = 0.0;
  std::size_t end = 0;
  for (std::size_t start = 0; start < n; ++start) {
    end = std::max(end, start + 1);
    while (end < n && dist[end] - dist[start] < config.segment_m) ++end;
    if (end >= n) break;
    const double length = dist[end] - dist[start];
    const Eigen::Isometry3d d_ref = T_ref[start].inverse() * T_ref[end];
    const Eigen::Isometry3d d_est = T_est[start].inverse() * T_est[end];
    const Eigen::Isometry3d error = d_ref.inverse() * d_est;
    trans_sum += error.translation().norm() / length;
    rot_sum += rotation_angle_rad(error.linear()) * 180.0 / kPi / length;
    ++result.rpe_segments;
  }
  if (result.rpe_segments > 0) {
    result.rpe_trans_pct = 100.0 * trans_sum / static_cast<double>(result.rpe_segments);
    result.rpe_rot_deg_per_m = rot_sum / static_cast<double>(result.rpe_segments);
  }
  return result;
}

namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

}  // namespace

NeesResult evaluate_nees(const std::vector<TumPose>& est,
                         const std::vector<StampedPoseCovariance>& est_cov,
                         const std::vector<TumPose>& ref, const EvalConfig& config) {
  config.validate();
  const std::vector<std::pair<std::size_t, std::size_t>> pairs =
      associate_poses(est, ref, config.max_dt_s);
  EAROL_CHECK(pairs.size() >= 2, "nees: " << pairs.size() << " matched poses, need at least 2");
  EAROL_CHECK(!est_cov.empty(), "nees: no pose covariances");
  const auto cov_at = [&](double t) -> const Eigen::Matrix<double, 6, 6>& {
    const auto it = std::lower_bound(
        est_cov.begin(), est_cov.end(), t,
        [](const StampedPoseCovariance& c, double s) { return c.stamp_s < s; });
    std::size_t k = it == est_cov.end() ? est_cov.size() - 1
                                        : static_cast<std::size_t>(it - est_cov.begin());
    if (k > 0 && std::abs(est_cov[k - 1].stamp_s - t) <= std::abs(est_cov[k].stamp_s - t)) --k;
    EAROL_CHECK(std::abs(est_cov[k].stamp_s - t) <= config.max_dt_s,
                "nees: no covariance within " << config.max_dt_s << " s of the pose at " << t
                                              << " s (nearest " << est_cov[k].stamp_s << " s)");
    return est_cov[k].covariance;
  };

  // The alignment pose: the first matched pose after the resting start (as the levelled z
  // drift), in position and yaw.
  const double t_start =
      std::isnan(config.reference_start_s) ? ref.front().stamp_s : config.reference_start_s;
  std::size_t k0 = 0;
  while (k0 + 1 < pairs.size() && ref[pairs[k0].second].stamp_s < t_start + config.rest_s) ++k0;
  const Eigen::Isometry3d& E0 = est[pairs[k0].first].T;
  const Eigen::Isometry3d& G0 = ref[pairs[k0].second].T;
  const Eigen::Matrix3d R_yaw =
      Eigen::AngleAxisd(yaw_of(G0.linear()) - yaw_of(E0.linear()), Eigen::Vector3d::UnitZ())
          .toRotationMatrix();

  NeesResult result;
  std::vector<double> eps_p, eps_r;
  for (std::size_t k = k0 + 1; k < pairs.size(); ++k) {
    const TumPose& e = est[pairs[k].first];
    const TumPose& g = ref[pairs[k].second];
    const Eigen::Matrix<double, 6, 6>& cov = cov_at(e.stamp_s);
    const Eigen::Vector3d dp =
        R_yaw * (e.T.translation() - E0.translation()) + G0.translation() - g.T.translation();
    const Eigen::Matrix3d R_est = R_yaw * e.T.linear();
    const Eigen::Vector3d dtheta = so3::log(R_est.transpose() * g.T.linear());
    const Eigen::Matrix3d cov_p = R_yaw * cov.topLeftCorner<3, 3>() * R_yaw.transpose();
    const Eigen::Matrix3d cov_r = cov.bottomRightCorner<3, 3>();
    const Eigen::LLT<Eigen::Matrix3d> llt_p(0.5 * (cov_p + cov_p.transpose()));
    const Eigen::LLT<Eigen::Matrix3d> llt_r(0.5 * (cov_r + cov_r.transpose()));
    EAROL_CHECK(llt_p.info() == Eigen::Success && llt_r.info() == Eigen::Success,
                "nees: the covariance at " << e.stamp_s << " s is not positive definite");
    // The error with the sign of the covariance's convention (estimate minus truth for the
    // position, truth relative to the estimate for the attitude); ε does not depend on it.
    eps_p.push_back(dp.dot(llt_p.solve(dp)));
    eps_r.push_back(dtheta.dot(llt_r.solve(dtheta)));
  }
  result.poses = eps_p.size();
  if (result.poses == 0) return result;
  const double n = static_cast<double>(result.poses);
  for (std::size_t i = 0; i < eps_p.size(); ++i) {
    result.position_mean += eps_p[i] / n;
    result.rotation_mean += eps_r[i] / n;
    result.position_over_chi2_99_pct += (eps_p[i] > kChi2Dof3Quantile99) * 100.0 / n;
    result.rotation_over_chi2_99_pct += (eps_r[i] > kChi2Dof3Quantile99) * 100.0 / n;
  }
  result.position_median = median_of(eps_p);
  result.rotation_median = median_of(eps_r);
  return result;
}

}  // namespace earol::io
