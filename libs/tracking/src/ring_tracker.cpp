// RingTracker: constant-velocity Kalman filters, one per hypothesis, with χ² gating, greedy
// global-nearest-neighbour association, M-of-N confirmation and a sequential log-likelihood
// ratio track score (Blackman & Popoli 1999).
#include "earol/tracking/ring_tracker.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <bitset>
#include <cmath>
#include <limits>

#include "earol/core/error.hpp"

namespace earol::tracking {

void RingTrackerConfig::validate() const {
  EAROL_CHECK(prior_min_radius_m > 0.0 && prior_max_radius_m >= prior_min_radius_m &&
                  std::isfinite(prior_max_radius_m),
              "ring_tracker: need 0 < prior_min_radius_m <= prior_max_radius_m, got "
                  << prior_min_radius_m << ", " << prior_max_radius_m);
  EAROL_CHECK(accel_noise_psd > 0.0 && std::isfinite(accel_noise_psd),
              "ring_tracker.accel_noise_psd must be positive, got " << accel_noise_psd);
  EAROL_CHECK(measurement_sigma_m > 0.0 && std::isfinite(measurement_sigma_m),
              "ring_tracker.measurement_sigma_m must be positive, got " << measurement_sigma_m);
  EAROL_CHECK(vertical_accel_noise_psd > 0.0 && std::isfinite(vertical_accel_noise_psd),
              "ring_tracker.vertical_accel_noise_psd must be positive, got "
                  << vertical_accel_noise_psd);
  EAROL_CHECK(initial_vertical_velocity_sigma_mps > 0.0 &&
                  std::isfinite(initial_vertical_velocity_sigma_mps),
              "ring_tracker.initial_vertical_velocity_sigma_mps must be positive, got "
                  << initial_vertical_velocity_sigma_mps);
  EAROL_CHECK(initial_velocity_sigma_mps > 0.0 && std::isfinite(initial_velocity_sigma_mps),
              "ring_tracker.initial_velocity_sigma_mps must be positive, got "
                  << initial_velocity_sigma_mps);
  EAROL_CHECK(gate_chi2 > 0.0 && std::isfinite(gate_chi2),
              "ring_tracker.gate_chi2 must be positive, got " << gate_chi2);
  EAROL_CHECK(max_tracks >= 1 && max_tracks <= 64,
              "ring_tracker.max_tracks must be in [1, 64], got " << max_tracks);
  EAROL_CHECK(confirm_window >= 1 && confirm_window <= 32,
              "ring_tracker.confirm_window must be in [1, 32], got " << confirm_window);
  EAROL_CHECK(confirm_hits >= 1 && confirm_hits <= confirm_window,
              "ring_tracker.confirm_hits must be in [1, confirm_window = "
                  << confirm_window << "], got " << confirm_hits);
  EAROL_CHECK(p_detect > 0.0 && p_detect < 1.0,
              "ring_tracker.p_detect must be in (0, 1), got " << p_detect);
  EAROL_CHECK(
      clutter_density_per_m3 > 0.0 && std::isfinite(clutter_density_per_m3),
      "ring_tracker.clutter_density_per_m3 must be positive, got " << clutter_density_per_m3);
  EAROL_CHECK(score_forgetting > 0.0 && score_forgetting <= 1.0,
              "ring_tracker.score_forgetting must be in (0, 1], got " << score_forgetting);
  EAROL_CHECK(std::isfinite(birth_score), "ring_tracker.birth_score must be finite");
  EAROL_CHECK(std::isfinite(delete_score) && delete_score < birth_score,
              "ring_tracker.delete_score must be finite and below birth_score = "
                  << birth_score << ", got " << delete_score);
  EAROL_CHECK(replace_margin >= 0.0 && std::isfinite(replace_margin),
              "ring_tracker.replace_margin must be >= 0, got " << replace_margin);
  EAROL_CHECK(confidence_scale > 0.0 && std::isfinite(confidence_scale),
              "ring_tracker.confidence_scale must be positive, got " << confidence_scale);
  EAROL_CHECK(lost_after_s > 0.0 && std::isfinite(lost_after_s),
              "ring_tracker.lost_after_s must be positive, got " << lost_after_s);
  EAROL_CHECK(max_coast_s >= lost_after_s && std::isfinite(max_coast_s),
              "ring_tracker.max_coast_s must be >= lost_after_s = " << lost_after_s << ", got "
                                                                    << max_coast_s);
  EAROL_CHECK(merge_distance_m >= 0.0 && std::isfinite(merge_distance_m),
              "ring_tracker.merge_distance_m must be >= 0, got " << merge_distance_m);
  EAROL_CHECK(mapped_clutter_factor >= 1.0 && std::isfinite(mapped_clutter_factor),
              "ring_tracker.mapped_clutter_factor must be >= 1, got " << mapped_clutter_factor);
}

const char* to_string(TrackerUpdate::Status status) {
  switch (status) {
    case TrackerUpdate::Status::kNoTrack:
      return "no track";
    case TrackerUpdate::Status::kAcquired:
      return "acquired";
    case TrackerUpdate::Status::kUpdated:
      return "updated";
    case TrackerUpdate::Status::kGated:
      return "gated";
    case TrackerUpdate::Status::kCoasting:
      return "coasting";
    case TrackerUpdate::Status::kLost:
      return "lost";
  }
  return "unknown";
}

namespace {
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

/// A miss is never impossible (an occlusion the caller's view model did not know of), so the
/// miss term ln(1 − P_D) stays finite.
constexpr double kMaxDetectProbability = 0.999;
/// Sums of frame intervals (0.1 + 0.1 + ...) must not expire a track one frame early.
constexpr double kTimeEpsilonS = 1e-9;
constexpr double kLog2Pi = 1.8378770664093454836;  // ln(2π)

/// Constant-velocity transition and white-acceleration process noise over dt.
void cv_model(double dt, double q_xy, double q_z, Mat6& F, Mat6& Q) {
  F.setIdentity();
  F.block<3, 3>(0, 3) = dt * Eigen::Matrix3d::Identity();
  // Per axis: the horizontal axes with q_xy, the vertical one with q_z (a ground vehicle's ring
  // keeps its height).
  const Eigen::Vector3d q(q_xy, q_xy, q_z);
  Q.setZero();
  Q.block<3, 3>(0, 0) = (q * dt * dt * dt / 3.0).asDiagonal();
  Q.block<3, 3>(0, 3) = (q * dt * dt / 2.0).asDiagonal();
  Q.block<3, 3>(3, 0) = Q.block<3, 3>(0, 3);
  Q.block<3, 3>(3, 3) = (q * dt).asDiagonal();
}

/// Kalman update with H = [I 0] in Joseph form (kept symmetric positive definite).
void kalman_update(const Eigen::Vector3d& z, const Eigen::Matrix3d& R,
                   const Eigen::LLT<Eigen::Matrix3d>& S_llt, Vec6& x, Mat6& P) {
  const Eigen::Vector3d y = z - x.head<3>();
  const Eigen::Matrix<double, 6, 3> K = P.leftCols<3>() * S_llt.solve(Eigen::Matrix3d::Identity());
  x += K * y;
  Mat6 I_KH = Mat6::Identity();
  I_KH.leftCols<3>() -= K;
  P = I_KH * P * I_KH.transpose() + K * R * K.transpose();
  P = 0.5 * (P + P.transpose());
}

/// Confidence of the file comment: monotone in the score, 0 for L ≤ 0.
double confidence_of(double score, double scale) {
  return score > 0.0 ? 1.0 - std::exp(-score / scale) : 0.0;
}

/// Records one expected frame (hit or miss) in the M-of-N window.
void push_history(Track& t, bool hit, int window) {
  const std::uint32_t mask = window >= 32 ? 0xFFFFFFFFu : ((1u << window) - 1u);
  t.hit_history = ((t.hit_history << 1) | (hit ? 1u : 0u)) & mask;
  t.history_frames = std::min(t.history_frames + 1, window);
}

int hits_in_window(const Track& t) {
  return static_cast<int>(std::bitset<32>(t.hit_history).count());
}

/// Of two tracks describing one object, the one to keep: confirmed, then higher score, then older.
bool stronger(const Track& a, const Track& b) {
  if (a.confirmed != b.confirmed) return a.confirmed;
  if (a.score != b.score) return a.score > b.score;
  return a.id < b.id;
}

struct Pair {
  double cost;  ///< −2 ln N(z; ẑ, S) up to a constant: m² + ln det S
  double m2;
  std::size_t track;
  std::size_t candidate;
};
}  // namespace

RingTracker::RingTracker(const RingTrackerConfig& config) : config_(config) {
  config_.validate();
  tracks_.reserve(static_cast<std::size_t>(config_.max_tracks));
}

void RingTracker::reset() {
  tracks_.clear();
  reported_id_ = -1;
  estimate_ = TargetEstimate();
  estimate_.stamp_s = last_stamp_s_;
}

void RingTracker::predict_tracks(Seconds stamp_s) {
  const double dt = has_stamp_ ? stamp_s - last_stamp_s_ : 0.0;
  if (dt <= 0.0) return;
  Mat6 F, Q;
  cv_model(dt, config_.accel_noise_psd, config_.vertical_accel_noise_psd, F, Q);
  for (Track& t : tracks_) {
    t.x = F * t.x;
    t.P = F * t.P * F.transpose() + Q;
  }
}

TrackerUpdate RingTracker::update(Seconds stamp_s, const RingDetectionResult& detections) {
  return update(stamp_s, detections, FrameContext());
}

TrackerUpdate RingTracker::update(Seconds stamp_s, const RingDetectionResult& detections,
                                  double p_detect) {
  EAROL_CHECK(p_detect >= 0.0 && p_detect <= 1.0,
              "RingTracker::update: p_detect must be in [0, 1], got " << p_detect);
  FrameContext context;
  context.p_detect = [p_detect](const Eigen::Vector3d&) { return p_detect; };
  return update(stamp_s, detections, context);
}

TrackerUpdate RingTracker::update(Seconds stamp_s,
                                  const std::optional<Eigen::Vector3d>& center_world) {
  RingDetectionResult r;
  if (center_world) {
    RingDetection d;
    d.center_world = *center_world;
    r.rings.push_back(d);
    r.status = RingDetectionResult::Status::kDetected;
  }
  return update(stamp_s, r);
}

TrackerUpdate RingTracker::update(Seconds stamp_s, const RingDetectionResult& detections,
                                  const FrameContext& context) {
  EAROL_CHECK(std::isfinite(stamp_s), "RingTracker::update: stamp is not finite");
  EAROL_CHECK(!has_stamp_ || stamp_s >= last_stamp_s_,
              "RingTracker::update: stamps must not decrease (" << stamp_s << " s after "
                                                                << last_stamp_s_ << " s)");
  const std::vector<RingDetection>& rings = detections.rings;
  EAROL_CHECK(context.on_mapped_surface.empty() || context.on_mapped_surface.size() == rings.size(),
              "RingTracker::update: on_mapped_surface has " << context.on_mapped_surface.size()
                                                            << " flags for " << rings.size()
                                                            << " detections");
  const double dt = has_stamp_ ? stamp_s - last_stamp_s_ : 0.0;
  TrackerUpdate out;
  const int previous_id = reported_id_;

  // 1. Expected detection probability of each track at its predicted position (checked before
  // anything changes, so that a bad value leaves the tracker as it was).
  p_detect_.resize(tracks_.size());
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    double p = config_.p_detect;
    if (context.p_detect) {
      const Eigen::Vector3d p_world = tracks_[i].x.head<3>() + dt * tracks_[i].x.tail<3>();
      p = context.p_detect(p_world);
      EAROL_CHECK(p >= 0.0 && p <= 1.0, "RingTracker::update: the p_detect callable returned "
                                            << p << " (must be in [0, 1]) for track "
                                            << tracks_[i].id);
    }
    p_detect_[i] = std::min(p, kMaxDetectProbability);
  }

  // 2. Predict every hypothesis to this frame.
  predict_tracks(stamp_s);
  last_stamp_s_ = stamp_s;
  has_stamp_ = true;

  // 3. All finite detections of the frame, not only the best.
  candidates_.clear();
  for (std::size_t j = 0; j < rings.size(); ++j) {
    if (!rings[j].center_world.allFinite()) {
      ++out.non_finite_detections;
      continue;
    }
    const bool mapped = !context.on_mapped_surface.empty() && context.on_mapped_surface[j];
    candidates_.push_back({rings[j].center_world, mapped});
  }

  // 4. Association: χ² gate per pair, then greedy global nearest neighbour in order of the
  // negative log-likelihood (the tracks are few and gates rarely overlap, so greedy is what an
  // optimal assignment would give in practice).
  const Eigen::Matrix3d R = std::pow(config_.measurement_sigma_m, 2) * Eigen::Matrix3d::Identity();
  std::vector<Eigen::LLT<Eigen::Matrix3d>> S_llt;
  std::vector<double> log_det_S;
  S_llt.reserve(tracks_.size());
  log_det_S.reserve(tracks_.size());
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    Track& t = tracks_[i];
    S_llt.emplace_back(t.P.block<3, 3>(0, 0) + R);
    const Eigen::Matrix3d L = S_llt.back().matrixL();
    log_det_S.push_back(2.0 * L.diagonal().array().log().sum());
    t.mahalanobis2 = std::numeric_limits<double>::infinity();
    t.detected_last = false;
    for (std::size_t j = 0; j < candidates_.size(); ++j) {
      const Eigen::Vector3d y = candidates_[j].z - t.x.head<3>();
      const double m2 = y.dot(S_llt.back().solve(y));
      t.mahalanobis2 = std::min(t.mahalanobis2, m2);
      if (m2 <= config_.gate_chi2) pairs.push_back({m2 + log_det_S.back(), m2, i, j});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    if (a.cost != b.cost) return a.cost < b.cost;
    return a.track != b.track ? a.track < b.track : a.candidate < b.candidate;
  });
  std::vector<int> track_to_candidate(tracks_.size(), -1);
  std::vector<bool> candidate_used(candidates_.size(), false);
  for (const Pair& pr : pairs) {
    if (track_to_candidate[pr.track] >= 0 || candidate_used[pr.candidate]) continue;
    track_to_candidate[pr.track] = static_cast<int>(pr.candidate);
    candidate_used[pr.candidate] = true;
    tracks_[pr.track].mahalanobis2 = pr.m2;
    ++out.associated;
  }

  // 5. Filter and score update per track.
  const double alpha = config_.score_forgetting;
  const double log_clutter = std::log(config_.clutter_density_per_m3);
  const double log_mapped_factor = std::log(config_.mapped_clutter_factor);
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    Track& t = tracks_[i];
    const double p = p_detect_[i];
    if (track_to_candidate[i] >= 0) {
      const Candidate& c = candidates_[static_cast<std::size_t>(track_to_candidate[i])];
      // ΔL = ln(P_D N(z; ẑ, S) / λ). A track the caller deemed out of view (P_D = 0) but
      // detected anyway was in view after all: it is scored with the nominal P_D.
      const double p_hit = p > 0.0 ? p : config_.p_detect;
      const double log_likelihood = -0.5 * (t.mahalanobis2 + log_det_S[i] + 3.0 * kLog2Pi);
      const double log_lambda = log_clutter + (c.on_mapped_surface ? log_mapped_factor : 0.0);
      t.score = alpha * t.score + std::log(p_hit) + log_likelihood - log_lambda;
      kalman_update(c.z, R, S_llt[i], t.x, t.P);
      push_history(t, true, config_.confirm_window);
      ++t.detections;
      t.unmapped_detections += c.on_mapped_surface ? 0 : 1;
      t.last_detection_s = stamp_s;
      t.in_view_miss_s = 0.0;
      t.detected_last = true;
    } else if (p > 0.0) {
      // Missed although expected: ΔL = ln(1 − P_D).
      t.score = alpha * t.score + std::log1p(-p);
      push_history(t, false, config_.confirm_window);
      t.in_view_miss_s += dt;
    }
    // P_D = 0 and no detection: no evidence either way, the score and the window stay.
    if (!t.confirmed && hits_in_window(t) >= config_.confirm_hits &&
        (!config_.confirm_requires_unmapped || t.unmapped_detections > 0)) {
      t.confirmed = true;
      ++out.confirmations;
    }
  }

  // 6. Deletion: low score (tentative or confirmed), or no detection for too long.
  const auto expired = [&](const Track& t) {
    return t.score < config_.delete_score ||
           t.in_view_miss_s > config_.lost_after_s + kTimeEpsilonS ||
           stamp_s - t.last_detection_s > config_.max_coast_s + kTimeEpsilonS;
  };
  const std::size_t before = tracks_.size();
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(), expired), tracks_.end());
  out.deletions += static_cast<int>(before - tracks_.size());

  // 7. Births: every unassociated detection starts a tentative track. With all slots taken the
  // weakest tentative track from an earlier frame makes room; confirmed tracks are never evicted.
  for (std::size_t j = 0; j < candidates_.size(); ++j) {
    if (candidate_used[j]) continue;
    if (static_cast<int>(tracks_.size()) >= config_.max_tracks) {
      auto weakest = tracks_.end();
      for (auto it = tracks_.begin(); it != tracks_.end(); ++it) {
        if (it->confirmed || it->born_s == stamp_s) continue;
        if (weakest == tracks_.end() || it->score < weakest->score) weakest = it;
      }
      if (weakest == tracks_.end()) {
        ++out.births_dropped;
        continue;
      }
      tracks_.erase(weakest);
      ++out.deletions;
    }
    Track t;
    t.id = next_id_++;
    t.score = config_.birth_score;
    t.x.head<3>() = candidates_[j].z;
    t.P.setZero();
    t.P.block<3, 3>(0, 0) = R;
    t.P.block<3, 3>(3, 3) = Eigen::Vector3d(std::pow(config_.initial_velocity_sigma_mps, 2),
                                             std::pow(config_.initial_velocity_sigma_mps, 2),
                                             std::pow(config_.initial_vertical_velocity_sigma_mps, 2))
                                 .asDiagonal();
    t.born_s = stamp_s;
    t.last_detection_s = stamp_s;
    t.detections = 1;
    t.unmapped_detections = candidates_[j].on_mapped_surface ? 0 : 1;
    t.detected_last = true;
    t.mahalanobis2 = 0.0;
    push_history(t, true, config_.confirm_window);
    if (hits_in_window(t) >= config_.confirm_hits &&
        (!config_.confirm_requires_unmapped || t.unmapped_detections > 0)) {
      t.confirmed = true;  // only with confirm_hits = 1
      ++out.confirmations;
    }
    tracks_.push_back(t);
    ++out.births;
  }

  // 8. Two tracks on one object (a birth next to a track whose gate it just missed): keep the
  // stronger one.
  for (std::size_t a = 0; a < tracks_.size(); ++a) {
    for (std::size_t b = a + 1; b < tracks_.size();) {
      if ((tracks_[a].x.head<3>() - tracks_[b].x.head<3>()).norm() >= config_.merge_distance_m) {
        ++b;
        continue;
      }
      if (stronger(tracks_[b], tracks_[a])) std::swap(tracks_[a], tracks_[b]);
      tracks_.erase(tracks_.begin() + static_cast<std::ptrdiff_t>(b));
      ++out.deletions;
    }
  }
  std::sort(tracks_.begin(), tracks_.end(),
            [](const Track& a, const Track& b) { return a.id < b.id; });

  // 9. The reported track, with hysteresis.
  select_reported(out);
  out.confirmed_id = reported_id_;
  out.tracks_alive = static_cast<int>(tracks_.size());
  out.tracks_confirmed = static_cast<int>(
      std::count_if(tracks_.begin(), tracks_.end(), [](const Track& t) { return t.confirmed; }));
  if (reported_id_ < 0) {
    out.status = previous_id >= 0 ? TrackerUpdate::Status::kLost : TrackerUpdate::Status::kNoTrack;
  } else {
    const Track& r = *std::find_if(tracks_.begin(), tracks_.end(),
                                   [&](const Track& t) { return t.id == reported_id_; });
    out.mahalanobis2 = std::isfinite(r.mahalanobis2) ? r.mahalanobis2 : 0.0;
    if (reported_id_ != previous_id) {
      out.status = TrackerUpdate::Status::kAcquired;
    } else if (r.detected_last) {
      out.status = TrackerUpdate::Status::kUpdated;
    } else {
      out.status =
          candidates_.empty() ? TrackerUpdate::Status::kCoasting : TrackerUpdate::Status::kGated;
    }
  }
  publish();
  return out;
}

void RingTracker::select_reported(TrackerUpdate& out) {
  const Track* best = nullptr;
  const Track* current = nullptr;
  for (const Track& t : tracks_) {
    if (!t.confirmed) continue;
    if (t.id == reported_id_) current = &t;
    if (best == nullptr || t.score > best->score) best = &t;
  }
  if (best == nullptr) {
    reported_id_ = -1;
  } else if (current == nullptr) {
    reported_id_ = best->id;
  } else if (best != current && best->score > current->score + config_.replace_margin) {
    reported_id_ = best->id;
    out.replacements = 1;
  }
}

void RingTracker::publish() {
  estimate_ = TargetEstimate();
  estimate_.stamp_s = last_stamp_s_;
  for (const Track& t : tracks_) {
    if (t.id != reported_id_) continue;
    estimate_.p_world = t.x.head<3>();
    estimate_.v_world = t.x.tail<3>();
    estimate_.covariance = t.P;
    estimate_.tracked = true;
    estimate_.detections = t.detections;
    estimate_.confidence = confidence_of(t.score, config_.confidence_scale);
  }
}

TargetEstimate RingTracker::predict(Seconds stamp_s) const {
  TargetEstimate e = estimate_;
  if (!e.tracked || stamp_s <= last_stamp_s_) return e;
  Mat6 F, Q;
  cv_model(stamp_s - last_stamp_s_, config_.accel_noise_psd, config_.vertical_accel_noise_psd, F,
           Q);
  Vec6 x;
  x << e.p_world, e.v_world;
  x = F * x;
  e.stamp_s = stamp_s;
  e.p_world = x.head<3>();
  e.v_world = x.tail<3>();
  e.covariance = F * e.covariance * F.transpose() + Q;
  return e;
}

std::vector<DetectionPrior> RingTracker::detection_priors(Seconds stamp_s) const {
  std::vector<DetectionPrior> out;
  const double dt = has_stamp_ ? std::max(0.0, stamp_s - last_stamp_s_) : 0.0;
  Mat6 F, Q;
  cv_model(dt, config_.accel_noise_psd, config_.vertical_accel_noise_psd, F, Q);
  const Eigen::Matrix3d R =
      config_.measurement_sigma_m * config_.measurement_sigma_m * Eigen::Matrix3d::Identity();
  for (const Track& t : tracks_) {
    if (!t.confirmed) continue;
    const Vec6 x = F * t.x;
    const Mat6 P = F * t.P * F.transpose() + Q;
    const Eigen::Matrix3d S = P.topLeftCorner<3, 3>() + R;
    const double largest =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S, Eigen::EigenvaluesOnly).eigenvalues()(2);
    DetectionPrior g;
    g.center_world = x.head<3>();
    g.speed_mps = x.segment<2>(3).norm();
    g.radius_m = std::clamp(std::sqrt(config_.gate_chi2 * std::max(0.0, largest)),
                            config_.prior_min_radius_m, config_.prior_max_radius_m);
    out.push_back(g);
  }
  return out;
}

std::optional<RegionOfInterest> RingTracker::region_of_interest(Seconds stamp_s,
                                                                double radius_m) const {
  if (!has_track()) return std::nullopt;
  RegionOfInterest roi;
  const TargetEstimate e = predict(stamp_s);
  roi.center_world = e.p_world;
  // Widen with the predicted position uncertainty (3σ of the largest axis).
  const double sigma = std::sqrt(e.covariance.block<3, 3>(0, 0).diagonal().maxCoeff());
  roi.radius_m = radius_m + 3.0 * sigma;
  return roi;
}

}  // namespace earol::tracking
