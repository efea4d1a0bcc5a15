#pragma once
/// \file
/// `RingTracker`: a small multi-hypothesis tracker of the ring on the ground vehicle, producing
/// core's `TargetEstimate` (what the yaw planner's tracking term T(ψ) and the state machine
/// read; EAROL section V-B).
///
/// Why several tracks: a static clutter phantom that the detector reports twice in a row used
/// to be confirmed at once and then owned the tracker while the true ring was elsewhere. Now
/// every detection of a frame is considered, every unassociated detection starts a tentative
/// track, and the reported track is the confirmed one with the highest score, so a wrong lock
/// is recovered from as soon as the evidence says so.
///
/// Per track:
///  - state x = [p; v] in the world frame, a constant-velocity Kalman filter with
///    white-acceleration process noise of spectral density q [m²/s³] per axis (q_z ≪ q_xy:
///    a ground vehicle keeps its ring's height): Q = [dt³/3 D, dt²/2 D; dt²/2 D, dt D],
///    D = diag(q_xy, q_xy, q_z); measurement z = p + noise, H = [I 0];
///  - association by a χ² gate on the innovation, greedy global nearest neighbour over all
///    (track, detection) pairs in order of the negative log-likelihood;
///  - confirmation by M-of-N: at least `confirm_hits` associated detections in the last
///    `confirm_window` frames in which the track was expected to be detectable (p_D > 0);
///  - a sequential log-likelihood-ratio score of "target" against "clutter" (Blackman &
///    Popoli, *Design and Analysis of Modern Tracking Systems*, 1999):
///      associated detection z:  ΔL = ln(P_D · N(z; ẑ, S) / λ)
///      missed detection:        ΔL = ln(1 − P_D)
///    with λ the clutter density [1/(m³ · frame)]. The score fades by `score_forgetting` per
///    expected frame (L ← α L + ΔL): with α = 1 it is the plain Blackman score, which grows
///    without bound, so a phantom confirmed for a minute could not be overtaken by the true
///    target for tens of seconds; α < 1 keeps it a likelihood ratio over the last ≈ 1/(1 − α)
///    frames. A frame with P_D = 0 (track outside the sensor's view) leaves the score, its
///    fading and the M-of-N window untouched.
///
/// The confidence handed to the planner is 1 − exp(−L / confidence_scale) for L > 0 and 0
/// otherwise (0 also when nothing is confirmed). It is a monotone map of the score, not a
/// probability: the Bayesian posterior 1/(1 + e^−L) is already 1.0 in double after three
/// detections (L ≈ 30) and would tell the planner nothing.
///
/// Static-clutter prior: the caller may flag detections as lying on an already mapped surface
/// (clutter phantoms are parts of the static world; the target moves, though it may stop). A
/// flagged detection is scored against a clutter density `mapped_clutter_factor` times higher,
/// and with `confirm_requires_unmapped` a track is confirmed only once at least one of its
/// detections was not flagged. Static tracks as such are not penalised.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "earol/core/target_estimate.hpp"
#include "earol/core/time.hpp"
#include "earol/tracking/ring_detector.hpp"

namespace earol::tracking {

/// Parameters of `RingTracker`.
struct RingTrackerConfig {
  double accel_noise_psd = 1.0;             ///< q of the horizontal white acceleration [m²/s³]
  /// q of the vertical white acceleration [m²/s³]: the ring rides on a ground vehicle at a
  /// fixed height, so its height changes only with the terrain; with the horizontal q the
  /// filter read the detector's centre noise as vertical motion (maze tracks up to z 1.9 m
  /// for a ring at 1.3 m).
  double vertical_accel_noise_psd = 0.01;
  double initial_vertical_velocity_sigma_mps = 0.05;  ///< prior on v_z at birth [m/s]
  double measurement_sigma_m = 0.04;        ///< detection centre noise, per axis [m]
  double initial_velocity_sigma_mps = 1.5;  ///< prior on v at birth (UGV max 1.5 m/s) [m/s]
  double gate_chi2 = 16.27;                 ///< Mahalanobis² association gate, 3 dof (99.9 %)
  int max_tracks = 8;                       ///< tracks alive at once (tentative + confirmed)
  int confirm_hits = 3;                     ///< M of M-of-N confirmation
  int confirm_window = 5;  ///< N of M-of-N: frames with p_D > 0 looked back on (≤ 32)
  double p_detect = 0.9;   ///< detection probability of a track in view, default of update()
  /// Clutter (false ring) density [1/(m³ · frame)]: 1e-3 ≈ one false ring per frame in a
  /// 20 m × 20 m × 2.5 m volume around the drone.
  double clutter_density_per_m3 = 1e-3;
  double score_forgetting = 0.9;   ///< α of L ← α L + ΔL per expected frame, in (0, 1]
  double birth_score = 0.0;        ///< score of a new track: ln prior odds target : clutter
  double delete_score = -5.0;      ///< a track whose score falls below this is deleted
  double replace_margin = 10.0;    ///< hysteresis: score lead needed to replace the reported track
  double confidence_scale = 30.0;  ///< L of confidence 1 − e⁻¹ (≈ three detections)
  /// A confirmed track with no associated detection for this long, counted over frames in
  /// which it was expected to be detectable (p_D > 0), is lost [s].
  double lost_after_s = 1.0;
  /// A confirmed track with no associated detection for this long is lost even when it was
  /// out of view (its prediction is no longer worth steering at) [s].
  double max_coast_s = 3.0;
  double merge_distance_m =
      0.3;  ///< two tracks closer than this are one: the weaker is deleted [m]
  double mapped_clutter_factor =
      100.0;  ///< λ multiplier for detections flagged on a mapped surface (≥ 1)
  bool confirm_requires_unmapped =
      true;  ///< confirm only after ≥ 1 detection not on a mapped surface
  /// Gates handed to the detector (detection_priors): the χ² gate of the predicted position
  /// (innovation covariance P_pp + R at gate_chi2, largest axis), clamped to this band [m].
  double prior_min_radius_m = 0.25;
  double prior_max_radius_m = 0.8;

  void validate() const;
};

/// Expected detection probability of a target at p_world in this frame, in [0, 1]: 0 outside
/// the sensor's field of view or behind a wall.
using DetectionProbability = std::function<double(const Eigen::Vector3d& p_world)>;

/// What the caller knows about a frame besides the detections.
struct FrameContext {
  /// Evaluated at each track's prediction; empty = `RingTrackerConfig::p_detect` everywhere.
  DetectionProbability p_detect;
  /// Per detection (same order as `RingDetectionResult::rings`): true when it lies on an
  /// already mapped surface. Empty = none flagged; otherwise its size must match.
  std::vector<bool> on_mapped_surface;
};

/// One hypothesis of the tracker, exposed for callers that want more than the reported track
/// (logging, tests).
struct Track {
  int id = 0;  ///< unique over the tracker's life, increasing
  bool confirmed = false;
  double score = 0.0;  ///< log-likelihood ratio target : clutter (see file comment)
  Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();  ///< [p; v] world
  Eigen::Matrix<double, 6, 6> P = Eigen::Matrix<double, 6, 6>::Identity();
  Seconds born_s = 0.0;
  Seconds last_detection_s = 0.0;
  double in_view_miss_s = 0.0;    ///< time without detection over frames with p_D > 0 [s]
  int detections = 0;             ///< associated detections since birth (including the birth)
  int unmapped_detections = 0;    ///< of these, not flagged as on a mapped surface
  std::uint32_t hit_history = 0;  ///< bit i: hit i expected frames ago
  int history_frames = 0;         ///< expected frames in hit_history (≤ confirm_window)
  bool detected_last = false;     ///< a detection was associated (or started it) in the last frame
  double mahalanobis2 = 0.0;      ///< of the last frame's associated (or closest) detection
};

/// Outcome of one tracker step. Status refers to the reported (confirmed, best) track.
struct TrackerUpdate {
  enum class Status {
    kNoTrack,   ///< no confirmed track (tentative ones may exist)
    kAcquired,  ///< the reported track is new this frame (first confirmed, or took over)
    kUpdated,   ///< a detection was fused into the reported track
    kGated,     ///< detections came but none was associated to the reported track
    kCoasting,  ///< no detection; the reported track was predicted only
    kLost,      ///< the reported track was deleted and no other confirmed track exists
  };
  Status status = Status::kNoTrack;
  double mahalanobis2 = 0.0;      ///< of the reported track's fused (or best rejected) detection
  int confirmed_id = -1;          ///< id of the reported track, −1 when none
  int tracks_alive = 0;           ///< after this step
  int tracks_confirmed = 0;       ///< after this step
  int births = 0;                 ///< tentative tracks started this step
  int births_dropped = 0;         ///< unassociated detections without a free slot (all confirmed)
  int deletions = 0;              ///< tracks deleted this step (score, timeout, merge, eviction)
  int confirmations = 0;          ///< tentative tracks confirmed this step
  int replacements = 0;           ///< 1 when a stronger confirmed track replaced the reported one
  int associated = 0;             ///< detections associated to some track
  int non_finite_detections = 0;  ///< NaN/inf detections ignored
};

const char* to_string(TrackerUpdate::Status status);

class RingTracker {
 public:
  explicit RingTracker(const RingTrackerConfig& config = RingTrackerConfig());

  const RingTrackerConfig& config() const { return config_; }

  /// One step at stamp_s with all detections of the frame (empty = none), every track expected
  /// to be detectable with `RingTrackerConfig::p_detect`. Stamps must not decrease (throws
  /// earol::Error otherwise); non-finite detections are ignored and counted.
  TrackerUpdate update(Seconds stamp_s, const RingDetectionResult& detections);
  /// Same with one detection probability in [0, 1] for every track this frame (0: out of view).
  TrackerUpdate update(Seconds stamp_s, const RingDetectionResult& detections, double p_detect);
  /// Same with a per-track detection probability and mapped-surface flags.
  TrackerUpdate update(Seconds stamp_s, const RingDetectionResult& detections,
                       const FrameContext& context);
  /// Same with at most one measured centre.
  TrackerUpdate update(Seconds stamp_s, const std::optional<Eigen::Vector3d>& center_world);

  /// The reported estimate predicted to stamp_s (does not change the filter).
  TargetEstimate predict(Seconds stamp_s) const;
  /// The reported estimate at the last update: the best confirmed track, `tracked` false and
  /// `confidence` 0 when none is confirmed.
  const TargetEstimate& estimate() const { return estimate_; }
  /// A confirmed track is reported.
  bool has_track() const { return reported_id_ >= 0; }
  /// Id of the reported track, −1 when none.
  int reported_id() const { return reported_id_; }
  /// All tracks alive, tentative and confirmed, in order of id.
  const std::vector<Track>& tracks() const { return tracks_; }
  /// Region around the reported track's prediction at stamp_s (nullopt without one). For
  /// callers that want to look closer; detection should still run on the full frame, or a
  /// wrong lock could never be corrected.
  std::optional<RegionOfInterest> region_of_interest(Seconds stamp_s, double radius_m = 2.0) const;

  /// Where the confirmed tracks predict the ring at stamp_s, each with its association gate
  /// (see prior_min_radius_m): the detector's priors for track-before-detect. Empty without a
  /// confirmed track; tentative tracks get none, so clutter cannot lower its own bar.
  std::vector<DetectionPrior> detection_priors(Seconds stamp_s) const;

  /// Drops every track (the stamp order is kept).
  void reset();

 private:
  struct Candidate {
    Eigen::Vector3d z;
    bool on_mapped_surface;
  };

  void predict_tracks(Seconds stamp_s);
  void select_reported(TrackerUpdate& out);
  void publish();

  RingTrackerConfig config_;
  std::vector<Track> tracks_;
  int next_id_ = 0;
  int reported_id_ = -1;
  Seconds last_stamp_s_ = 0.0;
  bool has_stamp_ = false;
  TargetEstimate estimate_;
  // Per-frame buffers, reused across calls.
  std::vector<Candidate> candidates_;
  std::vector<double> p_detect_;
};

}  // namespace earol::tracking
