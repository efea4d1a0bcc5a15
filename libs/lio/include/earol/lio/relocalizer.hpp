#pragma once
/// \file
/// Relocalization in a mapped site (EAROL section IV, "Relocalization Module"; issue 21): a
/// query cloud of unknown pose is matched to keyframes by its place descriptors, and a
/// candidate is accepted only when registration against the map around it verifies it.
///
/// Pipeline of `Relocalizer::relocalize(points_body, gravity_body)`:
///  1. level the query with the gravity estimate (a fresh filter's rest initialisation gives
///     it; the yaw stays unknown);
///  2. descriptors: spherical-harmonic energies (rotation-invariant) and Scan Context;
///  3. candidates: the `sh_candidates` nearest keyframes by the spherical-harmonic distance
///     and the `scan_context_candidates` nearest by Scan Context, interleaved by rank,
///     duplicates dropped;
///  4. per candidate, the yaw: Scan Context's column shift against that keyframe (for the
///     yaw-invariant spherical-harmonic candidates this is the yaw search), then a coarse
///     correlative search over position offsets and yaws around it, scored by the fraction of
///     query points with a map point within `score_radius_m`, in two levels;
///  5. registration from the best hypotheses: the LIO's point-to-plane residuals
///     (linearize_point_to_plane, EAROL Eq. (9)) in its iterated update (iterated_update, with
///     a flat prior: Gauss–Newton on the pose);
///  6. verification, the acceptance rule: a candidate is accepted when all of
///       - the registration converged (step below `convergence_eps` within `max_iterations`);
///       - at least `min_inliers` points, and a fraction `min_inlier_ratio` of the
///         registration points, lie within `inlier_distance_m` of their matched plane;
///       - the mean |residual| of the matches is at most `max_mean_residual_m`;
///       - the matched normals constrain every translation direction: the smallest
///         eigenvalue of Σ w n nᵀ / Σ w is at least `min_constraint` (a corridor that leaves
///         one axis free is refused);
///       - the pose is consistent: its gravity direction agrees with the query's estimate
///         within `max_tilt_deg`, and registration moved the best hypothesis by at most
///         `max_correction_m` and `max_correction_deg`.
///     Candidates are tried in order and the first accepted one is returned; when none is,
///     the result is kRejected and says why the best-scoring candidate failed.
/// `earol bench reloc` measures the false accepts of this rule (accepted but wrong).

#include <Eigen/Geometry>
#include <vector>

#include "earol/lio/keyframe_db.hpp"
#include "earol/lio/place_descriptor.hpp"
#include "earol/lio/scan_context.hpp"
#include "earol/mapping/voxel_map.hpp"

namespace earol::lio {

/// Parameters of relocalization.
struct RelocalizerConfig {
  SphericalHarmonicConfig sh;
  ScanContextConfig scan_context;
  double min_range_m = 0.5;  ///< nearer points are the airframe: left out everywhere [m]
  int sh_candidates = 3;            ///< keyframes taken from the spherical-harmonic search
  int scan_context_candidates = 3;  ///< keyframes taken from the Scan Context search
  int ring_key_candidates = 25;     ///< Scan Context's ring-key preselection

  double scan_voxel_m = 0.25;         ///< downsampling of the query for registration [m]
  int max_registration_points = 1500; ///< at most this many registration points (uniform stride)
  int max_score_points = 150;         ///< points scored per coarse hypothesis

  /// Coarse search around the candidate keyframe (level 1; level 2 halves every step
  /// around the best of level 1).
  double search_radius_m = 1.0;   ///< horizontal offsets within ±this [m]
  double search_step_m = 0.5;     ///< horizontal step [m]
  double search_z_m = 0.3;        ///< vertical offsets −this, 0, +this [m]
  double search_yaw_deg = 4.0;    ///< yaw offsets −this, 0, +this around the descriptor's [deg]
  double score_radius_m = 0.35;   ///< a point scores when a map point is this near (level 2: half) [m]
  int refine_hypotheses = 2;      ///< best coarse hypotheses registered per candidate

  int max_iterations = 30;          ///< registration iterations
  double convergence_eps = 1e-3;    ///< converged when every pose step entry is below this [m, rad]
  int num_neighbors = 5;            ///< plane fit neighbours (as the LIO)
  double max_neighbor_dist_m = 1.0; ///< farthest neighbour [m]
  double plane_thickness_m = 0.1;   ///< plane acceptance (as the LIO) [m]
  double robust_scale_m = 0.05;     ///< Cauchy scale of the residuals [m]

  // The acceptance rule (see the file comment).
  double inlier_distance_m = 0.1;    ///< [m]
  int min_inliers = 300;
  double min_inlier_ratio = 0.5;
  double max_mean_residual_m = 0.05; ///< [m]
  double min_constraint = 0.03;
  double max_tilt_deg = 3.0;         ///< [deg]
  double max_correction_m = 0.6;     ///< [m]
  double max_correction_deg = 8.0;   ///< [deg]

  /// Throws earol::Error naming the offending field.
  void validate() const;
};

/// What relocalize() found.
struct RelocalizationResult {
  enum class Status {
    kAccepted,       ///< a candidate passed verification: T_world_body is the pose
    kRejected,       ///< candidates were found, none passed (reason says why the best failed)
    kNoKeyframes,    ///< the database is empty
    kTooFewPoints,   ///< the query has fewer usable points than min_inliers
  };
  /// Why a candidate failed verification.
  enum class Reason {
    kNone,
    kNotConverged,
    kTooFewInliers,
    kLargeResidual,
    kUnconstrained,
    kInconsistentTilt,
    kLargeCorrection,
  };
  Status status = Status::kNoKeyframes;
  Reason reason = Reason::kNone;
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();  ///< when accepted
  int keyframe = -1;          ///< the candidate keyframe accepted (or best rejected)
  int candidates_tried = 0;   ///< registrations run
  int inliers = 0;
  double inlier_ratio = 0.0;
  double mean_abs_residual_m = 0.0;
  double constraint = 0.0;    ///< smallest eigenvalue of Σ w n nᵀ / Σ w
  int iterations = 0;
  /// The descriptor searches, nearest first (for recall figures).
  std::vector<KeyframeCandidate> sh_candidates;
  std::vector<KeyframeCandidate> scan_context_candidates;

  bool accepted() const { return status == Status::kAccepted; }
};

const char* to_string(RelocalizationResult::Reason reason);

/// Levelling rotation from a gravity estimate in the body frame: the smallest rotation R
/// with R·ĝ = −ẑ (p_level = R·p_body). Throws earol::Error for a zero or non-finite vector.
Mat3 level_from_gravity(const Vec3& gravity_body);

/// A keyframe of the cloud `points_body` (body frame) seen at `T_world_body`; levelled by
/// that pose's own attitude.
Keyframe make_keyframe(const std::vector<Vec3>& points_body, const Eigen::Isometry3d& T_world_body,
                       const RelocalizerConfig& config);

class Relocalizer {
 public:
  /// Non-owning: `keyframes` and `map` (world frame, e.g. every keyframe's cloud) must outlive
  /// the relocalizer and not change while it is used. Throws on an invalid config.
  Relocalizer(const RelocalizerConfig& config, const KeyframeDatabase& keyframes,
              const mapping::VoxelHashMap& map);

  /// The pose of a query cloud `points_body` (body frame, origin at the body) given the
  /// gravity direction in the body frame (any length > 0). Non-finite points are skipped.
  RelocalizationResult relocalize(const std::vector<Vec3>& points_body, const Vec3& gravity_body) const;

  const RelocalizerConfig& config() const { return config_; }

 private:
  RelocalizerConfig config_;
  const KeyframeDatabase* keyframes_;
  const mapping::VoxelHashMap* map_;
};

}  // namespace earol::lio
