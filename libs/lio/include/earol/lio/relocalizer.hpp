#pragma once
/// \file
/// Relocalization in a mapped site (EAROL section IV, "Relocalization Module"; issue 21): a
/// query cloud of unknown pose is matched to keyframes by its place descriptors, and a
/// candidate is accepted only when registration against the map around it verifies it.
///
/// Pipeline of `Relocalizer::relocalize(points_body, gravity_body)`:
///  1. level the query with the gravity estimate (a fresh filter's rest initialisation gives
///     it; the yaw stays unknown); downsample it for registration and find its structure
///     points: those on a local plane (in the query) that is not horizontal; cap the
///     registration points, structure first (`structure_first`);
///  2. descriptors: spherical-harmonic energies (rotation-invariant) and Scan Context;
///  3. candidates: the `sh_candidates` nearest keyframes by the spherical-harmonic distance
///     and the `scan_context_candidates` nearest by Scan Context, interleaved by rank,
///     duplicates dropped;
///  4. per candidate, the yaw: Scan Context's column shift against that keyframe (for the
///     yaw-invariant spherical-harmonic candidates this is the yaw search; optionally also the
///     opposite heading, `search_flipped_yaw`, off: in the maze it cost time and gained
///     nothing), then a coarse
///     correlative search over horizontal offsets and yaws around it, then heights, scored
///     by the fraction of structure points with a map point within `score_radius_m`;
///  5. registration of the best-scoring starts (at most `max_registrations`, within
///     `register_score_margin` of the best score): the LIO's point-to-plane residuals
///     (linearize_point_to_plane, EAROL Eq. (9)) in its iterated update (iterated_update, with
///     a flat prior: Gauss–Newton on the pose); one that after `abandon_after_iterations`
///     still has under `abandon_inlier_fraction` of the inliers the rule needs is stopped
///     there and counts as failing the inlier check;
///  6. verification, the acceptance rule: a registered start passes when all of
///       - the registration converged (step below `convergence_eps` within `max_iterations`);
///       - at least `min_inliers` points, a fraction `min_inlier_ratio` of the registration
///         points, and `min_structure_inliers` and a fraction `min_structure_inlier_ratio` of
///         the structure points lie within `inlier_distance_m` of their matched plane (the
///         floor matches anywhere);
///       - the mean |residual| of the matches is at most `max_mean_residual_m`;
///       - the matched normals constrain every translation direction: the smallest
///         eigenvalue of Σ w n nᵀ / Σ w is at least `min_constraint`;
///       - the pose is consistent: its gravity direction agrees with the query's estimate
///         within `max_tilt_deg`, and registration moved the start by at most
///         `max_correction_m` and `max_correction_deg`;
///       - free space: at most `max_free_space_violation` of the rays from the LiDAR to the
///         structure points cross a mapped surface before their end;
///     and the best passing pose (highest structure inlier ratio; with
///     `rank_by_view_coverage`, highest ratio + view coverage) is accepted when it is
///     unique: every other passing pose farther than `distinct_m` or `distinct_deg` has a
///     score lower by at least `ambiguity_margin`; otherwise the query is
///     refused as ambiguous (a symmetric place is refused rather than guessed); and it must
///     agree with place recognition: lie within `descriptor_agreement_m` of one of the
///     `descriptor_agreement_rank` first-ranked keyframes of either descriptor; and, when the
///     relocalizer has the sensor's field of view, its view coverage must be at least
///     `min_view_coverage`: of the map's non-horizontal points in view at the pose, the
///     fraction with a query point near them.
/// `earol bench reloc` measures the false accepts of this rule (accepted but wrong).

#include <Eigen/Geometry>
#include <functional>
#include <vector>

#include "earol/lio/keyframe_db.hpp"
#include "earol/lio/place_descriptor.hpp"
#include "earol/lio/scan_context.hpp"
#include "earol/mapping/voxel_map.hpp"

namespace earol::lio {

/// Is the point at `p_rel_world` (world-frame offset from the body origin) seen by a level
/// vehicle at yaw `yaw_rad`? E.g. yaw::MountVisibility::is_visible (the mount model lives in
/// earol::yaw; earol::lio does not depend on it).
using FieldOfView = std::function<bool(const Vec3& p_rel_world, double yaw_rad)>;

/// Parameters of relocalization.
struct RelocalizerConfig {
  SphericalHarmonicConfig sh;
  ScanContextConfig scan_context;
  double min_range_m = 0.5;  ///< nearer points are the airframe: left out everywhere [m]
  /// The LiDAR's origin in the body frame [m]: with a map that keeps view directions
  /// (mapping::VoxelMapConfig::view_directions), matching and scoring use only map points
  /// seen from the same side as the query's, so that the two faces of a thin wall stay apart.
  Vec3 lidar_origin_body = Vec3::Zero();
  int sh_candidates = 4;             ///< keyframes taken from the spherical-harmonic search
  int scan_context_candidates = 10;  ///< keyframes taken from the Scan Context search
  int ring_key_candidates = 200;     ///< Scan Context's ring-key preselection

  double descriptor_voxel_m = 0.1;  ///< downsampling before the descriptors (0 = none) [m]
  /// The spherical-harmonic descriptor leaves out points on horizontal local planes (the
  /// ground looks the same at every place and would dominate the energies).
  bool sh_without_ground = true;
  double scan_voxel_m = 0.25;          ///< downsampling of the query for registration [m]
  int max_registration_points = 1000;  ///< at most this many registration points
  /// Capping the registration points keeps every structure point (up to half the cap) and
  /// strides the others (ground), instead of one stride over all: outdoors a restart's cloud
  /// is mostly ground, and its few structure points are what constrain the horizontal pose.
  bool structure_first = true;
  int max_score_points = 100;  ///< points scored per coarse hypothesis
  /// A query point whose local plane (in the query) has |n_z| above this lies on a
  /// horizontal surface; the others are the structure that scoring and uniqueness use.
  double horizontal_normal_cos = 0.9;

  /// Coarse search around the candidate keyframe, scored on structure points. Level 1:
  /// horizontal offsets and yaws; level 2 around its best: half the steps, and heights.
  double search_radius_m = 1.0;  ///< horizontal offsets within ±this [m]
  double search_step_m = 0.5;    ///< horizontal step [m]
  double search_z_m = 0.15;      ///< level 2 vertical offsets −this, 0, +this [m]
  double search_yaw_deg = 4.0;   ///< yaw offsets −this, 0, +this around the descriptor's [deg]
  double score_radius_m =
      0.35;  ///< a point scores when a map point is this near (level 2: half) [m]
  bool search_flipped_yaw = false;      ///< also search the heading opposite the column shift's
  int max_registrations = 6;            ///< candidates registered, best coarse score first
  double register_score_margin = 0.25;  ///< only those within this score of the best

  int max_iterations = 20;  ///< registration iterations
  /// From this iteration on, a registration with fewer than `abandon_inlier_fraction` of the
  /// inliers (all, or on structure) that the acceptance rule needs is stopped and refused
  /// as too few inliers (0 = never).
  int abandon_after_iterations = 3;
  double abandon_inlier_fraction = 0.5;
  double convergence_eps = 1e-3;  ///< converged when every pose step entry is below this [m, rad]
  int num_neighbors = 5;          ///< plane fit neighbours (as the LIO)
  double max_neighbor_dist_m = 1.0;  ///< farthest neighbour [m]
  double plane_thickness_m = 0.1;    ///< plane acceptance (as the LIO) [m]
  double robust_scale_m = 0.05;      ///< Cauchy scale of the residuals [m]

  // The acceptance rule (see the file comment).
  double inlier_distance_m = 0.1;  ///< [m]
  int min_inliers = 300;
  double min_inlier_ratio = 0.5;
  double min_structure_inlier_ratio = 0.5;  ///< of the structure points (not floor)
  int min_structure_inliers = 0;      ///< structure inliers needed (0: off; outdoor queries of the
                                      ///< tilted MID360 hold only 1-31, seen from the ground)
  double max_mean_residual_m = 0.05;  ///< [m]
  double min_constraint = 0.02;
  double max_tilt_deg = 3.0;        ///< [deg]
  double max_correction_m = 0.6;    ///< [m]
  double max_correction_deg = 8.0;  ///< [deg]
  /// Free space: rays from the LiDAR to structure points must not cross mapped surfaces.
  int max_free_space_rays = 150;
  double free_space_step_m = 0.08;         ///< march step along a ray [m]
  double free_space_radius_m = 0.08;       ///< a map point this near the ray blocks it [m]
  double free_space_end_margin_m = 0.5;    ///< at least the ray's last this is not checked [m]
  double max_free_space_violation = 0.15;  ///< largest fraction of blocked rays
  /// Uniqueness: when hypotheses farther apart than distinct_m or distinct_deg both pass,
  /// the best is accepted only if its inlier ratio beats every other by this much.
  double ambiguity_margin = 0.08;
  double distinct_m = 1.0;     ///< [m]
  double distinct_deg = 10.0;  ///< [deg]
  /// View coverage (with a field of view given to the Relocalizer): of the map's non-horizontal
  /// points the sensor would see at the pose (occlusion applied), within
  /// view_coverage_range_m, the fraction with a query point within view_coverage_radius_m
  /// must be at least min_view_coverage (0 = computed, not checked).
  double min_view_coverage = 0.7;
  double view_coverage_range_m = 12.0;  ///< [m]
  double view_coverage_radius_m = 0.3;  ///< [m]
  int view_coverage_points = 300;       ///< map points checked at most
  /// Rank passing poses, and decide their uniqueness, by structure inlier ratio + view
  /// coverage instead of the ratio alone (with a field of view). Off: in the maze (seeds 1-4)
  /// it accepted more restarts, wrong ones among them (8 of 200 false accepts against 5).
  bool rank_by_view_coverage = false;
  /// Agreement: the accepted pose lies within this of one of the `descriptor_agreement_rank`
  /// first-ranked keyframes of Scan Context or of the spherical harmonics (0 = off) [m].
  double descriptor_agreement_m = 2.0;
  /// With the rendered views a place has several entries at several headings, and the first
  /// one is less often the nearest: 3 first-ranked of each list.
  int descriptor_agreement_rank = 3;

  /// Throws earol::Error naming the offending field.
  void validate() const;
};

/// What relocalize() found.
struct RelocalizationResult {
  enum class Status {
    kAccepted,      ///< a candidate passed verification: T_world_body is the pose
    kRejected,      ///< candidates were found, none passed (reason says why the best failed)
    kNoKeyframes,   ///< the database is empty
    kTooFewPoints,  ///< the query has fewer usable points than min_inliers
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
    kFreeSpaceViolated,
    kViewNotCovered,
    kAmbiguous,
    kDisagreesWithDescriptors,
  };
  Status status = Status::kNoKeyframes;
  Reason reason = Reason::kNone;
  /// The pose when accepted; otherwise that of the best hypothesis, for diagnosis only.
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  int keyframe = -1;         ///< the candidate keyframe accepted (or best rejected)
  int candidates_tried = 0;  ///< registrations run
  int inliers = 0;
  double inlier_ratio = 0.0;
  double structure_inlier_ratio = 0.0;  ///< inliers among the structure points
  int structure_inliers = 0;
  double free_space_violation = 0.0;  ///< fraction of rays crossing mapped surfaces
  double view_coverage = -1.0;  ///< map structure in view that the query saw (-1: not computed)
  double mean_abs_residual_m = 0.0;
  double constraint = 0.0;  ///< smallest eigenvalue of Σ w n nᵀ / Σ w
  int iterations = 0;
  int hypotheses_passed = 0;     ///< registrations that passed every check but uniqueness
  double descriptor_ms = 0.0;    ///< wall time of levelling, descriptors and search [ms]
  double search_ms = 0.0;        ///< of the coarse correlative searches [ms]
  double registration_ms = 0.0;  ///< of the registrations and checks [ms]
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
  /// `fov` (optional): the sensor's field of view, for the view-coverage check.
  Relocalizer(const RelocalizerConfig& config, const KeyframeDatabase& keyframes,
              const mapping::VoxelHashMap& map, FieldOfView fov = {});

  /// The pose of a query cloud `points_body` (body frame, origin at the body) given the
  /// gravity direction in the body frame (any length > 0). Non-finite points are skipped.
  RelocalizationResult relocalize(const std::vector<Vec3>& points_body,
                                  const Vec3& gravity_body) const;

  const RelocalizerConfig& config() const { return config_; }

 private:
  RelocalizerConfig config_;
  const KeyframeDatabase* keyframes_;
  const mapping::VoxelHashMap* map_;
  FieldOfView fov_;
};

}  // namespace earol::lio
