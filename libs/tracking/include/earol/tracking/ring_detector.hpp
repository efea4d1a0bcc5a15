#pragma once
/// \file
/// `RingDetector`: finds the target ring (EAROL section VII: "the ring can be easily recognized
/// using RANSAC") in a LiDAR scan given in world coordinates.
///
/// Pipeline (`detect`):
///  1. crop by range (the model's usable range, and the tracker's region of interest), drop
///     NaN/inf points (counted);
///  2. ground removal (points near the lowest point of their 2-D grid cell);
///  3. Euclidean clustering with a tolerance wider than the gaps of the MID360's sparse
///     zig-zag on the ring, so that one ring is one cluster;
///  4. clusters larger than a ring (the ring merged with a wall it passes) lose their large
///     planar structures: plane RANSAC, and the inliers' connected patches larger than the
///     ring are removed; the rest is re-clustered, with the fine tolerance if still too large;
///  5. per candidate cluster, on a voxel-downsampled copy, RANSAC of a 3-D circle (the model
///     of PCL's SACMODEL_CIRCLE3D: centre, normal, radius) from minimal samples no farther
///     apart than the ring's diameter: 3-point circles with the radius within a tolerance of
///     the known ring, alternating with 2-point circles of the known radius with an upright
///     axis (all-inlier with probability w² instead of w³); samples are drawn mostly from
///     points off 2-D surfaces (guided sampling). The score counts inliers per angular bin
///     (inlier count and arc coverage together) minus the points inside the hole and in the
///     shell around the band: a ring is a thin hollow band in free space, a circle drawn
///     across a wall, crate or chassis face is not;
///  6. Levenberg–Marquardt refinement of centre and normal with the known radius on the
///     inliers (twice, re-selecting inliers), then the ring's band: visible returns lie on
///     the surfaces facing the sensor, so the centre is moved to half a band behind the
///     front face along the normal;
///  7. checks of axis tilt, inlier count, arc coverage, in-plane spread, RMS, measured radius,
///     hole and shell; then the sensor model (`RingSensorModel`): the centre within the usable
///     range, the returns within two thresholds of the circle at least min_return_share of the
///     returns the ring gives at its range and aspect, the arc coverage a share of what those
///     returns would cover, no empty arc wider than max_arc_gap_deg; and the scene's free space
///     (all returns of the frame): rays through the hole must not end on a surface within
///     hole_front_m / hole_behind_m of the plane (a circle drawn on a wall, crate, pilaster),
///     and rays crossing the band's place must not return from behind it (a circle continued
///     past a trunk or a wall's end); the frame's returns in the circle's plane around it must
///     not outnumber its inliers (a circle drawn on a wall seen obliquely: the wall's scan
///     curves continue past it); detections of one ring from two candidates are merged.
///  8. track-before-detect (optional `priors`, a confirmed track's gates): circles centred
///     inside a gate need less of the band (the gated_* bar: fewer inliers, a longer empty
///     arc, a smaller share of the model's returns), the prediction is a circle hypothesis of
///     its own, and a moving track's trail on the map is not held against it; every test that
///     tells a ring from a surface stays. Tentative tracks get no gate.
///
/// Measured on labelled simulator frames (tests/tracking/test_ring_detector_labels.cpp, the
/// flight stack's configuration, full frames, no priors): precision 99.2 % (maze) and 100 %
/// (outdoor), nothing on target-free frames; recall 76.4 % (maze) and 70.7 % (outdoor) over the
/// frames where the model expects the ring to be detectable.
///
/// Why (per-frame diagnosis on the simulator's MID360 scans, benchmarks/RESULTS.md): a 0.1 s
/// frame puts 12–40 returns on the ring at 4–5 m, in fragments up to a diameter apart; in the
/// maze the ring's cluster merges with walls and crates, and everywhere with its own mast and
/// chassis, whose dense faces near the sensor outnumber the thin band 30:1.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "earol/core/distance_field.hpp"
#include "earol/core/platform.hpp"

namespace earol::tracking {

/// How densely the LiDAR samples the scene in one frame, for the expected number of returns
/// on the ring. The MID360 spreads points_per_second · frame_duration_s shots over 360° of
/// azimuth and the elevation band; the model takes the density as uniform over that band's
/// solid angle, 2π (sin θ_max − sin θ_min) (earol's pattern is uniform in elevation, so the
/// true density varies as 1/cos θ: −12 % at the horizon, +44 % at 52°; the ring ahead of the
/// tilted mount sits near θ ≈ 20°, where the mean is 6 % high).
struct RingSensorModel {
  double points_per_second = 200000.0;  ///< shots per second [1/s]
  double frame_duration_s = 0.1;        ///< duration of one scan given to detect() [s]
  double min_elevation_deg = -7.0;      ///< lower edge of the elevation band [deg]
  double max_elevation_deg = 52.0;      ///< upper edge of the elevation band [deg]
  int lines = 4;  ///< laser channels (they share the shots: the density does not depend on it)

  /// The model of a LiDAR described by `lidar` (frame = 1 / frame_rate_hz).
  static RingSensorModel from_lidar(const LidarParams& lidar);
  /// Shots per steradian in one frame [1/sr].
  double shots_per_steradian() const;
  /// Range at which a ring of this outer radius spans half the elevation band; closer, the
  /// band cuts it off and the model stops growing its return count [m].
  double full_view_range_m(double outer_radius_m) const;
  void validate() const;
};

/// Projected (silhouette) area of a ring band seen from far away at `aspect_rad` between the
/// line of sight and the ring's axis (0: face-on): the solid tube of outer radius R and length
/// b projects to πR²|cos α| + 2R·b·sin α; the see-through part is the overlap of the front
/// and back rims' inner ellipses (semi-axes r_in, r_in |cos α|, offset b sin α) [m²].
double ring_projected_area(double outer_radius_m, double inner_radius_m, double band_m,
                           double aspect_rad);

/// Parameters of `RingDetector`. Defaults fit the paper's target: a 1 m ring with a 5–10 cm
/// band seen by a MID360 (2 cm range noise) within about 10 m.
struct RingDetectorConfig {
  double ring_radius_m =
      0.485;  ///< radius of the band's mid-line: 1 m outer diameter, 3 cm radial thickness [m]
  double radius_tolerance_m = 0.08;  ///< accepted |r − ring_radius_m| of samples and of the fit [m]
  double ring_band_m = 0.08;         ///< band width along the ring axis; the centre is placed
                                     ///< half a band behind the visible face (0: no correction) [m]
  double max_range_m = 12.0;         ///< ignore points farther from the sensor [m]
  double min_range_m = 0.3;          ///< ignore points closer (airframe) [m]
  double ground_cell_m = 1.0;        ///< ground-removal grid cell [m]
  double ground_height_m =
      0.15;  ///< points this close above the cell's lowest point are ground [m]
  double cluster_tolerance_m =
      0.9;  ///< coarse Euclidean clustering distance: one 0.1 s MID360 frame may hit
            ///< a ring at 4–5 m only in fragments up to a diameter apart [m]
  double fine_cluster_tolerance_m =
      0.4;  ///< oversized clusters (after wall removal) are split again with this [m]
  int min_cluster_points = 6;      ///< smaller clusters are ignored
  int max_cluster_points = 20000;  ///< larger clusters are ignored
  double min_cluster_extent_m =
      0.45;  ///< smaller bounding-box side: too small for a visible ring arc [m]
  double max_cluster_extent_m =
      2.5;  ///< larger bounding-box side: planes are removed and the rest re-clustered [m]
  double plane_threshold_m = 0.06;  ///< plane RANSAC inlier distance (wall removal) [m]
  double plane_min_extent_m =
      1.8;  ///< a plane patch larger than this (ring + mast ≤ 1.45 m) is removed [m]
  int plane_min_points = 30;  ///< smaller planes are not removed
  int max_planes = 10;        ///< planes removed per oversized cluster
  int plane_iterations = 60;  ///< plane RANSAC iterations per plane
  double ransac_threshold_m =
      0.05;                     ///< inlier distance to the circle: half the band (4 cm) + noise [m]
  int ransac_iterations = 1200;  ///< maximum RANSAC iterations per cluster (adaptive, 99 %)
  int ransac_hypotheses = 1;     ///< best distinct circles per cluster refined and tested
  double ransac_voxel_m =
      0.06;  ///< hypotheses are sampled and scored on a voxel-downsampled cluster, so
             ///< that a dense chassis face near the sensor does not outnumber the thin ring [m]
  double min_sample_spacing_m = 0.15;  ///< sampled points closer than this are ill-conditioned [m]
  double hole_weight =
      1.0;  ///< score penalty per point inside the hole (in the ring's plane, ρ < 0.6 r)
  double shell_weight =
      0.5;  ///< score penalty per point 1.5–3 thresholds from the circle (a surface, not a band)
  int min_inliers = 6;  ///< fewer inliers: no ring (3 for the sample + 3 that confirm it)
  double min_inlier_ratio =
      0.0;  ///< inliers / cluster points (0: off; near the sensor a chassis or crate
            ///< outnumbers the thin ring many times, the hole and shell tests decide)
  double min_arc_coverage = 0.10;  ///< share of 36 angular bins of the circle that hold inliers
  double max_normal_tilt_deg =
      20.0;  ///< the ring stands upright on its vehicle: largest angle of its axis
             ///< out of the horizontal plane (90: any orientation) [deg]
  double min_inplane_spread_m =
      0.05;  ///< smaller in-plane std of the inliers (full circle: r/√2) [m]
  double max_hole_fraction =
      0.25;  ///< returns inside 0.6 r of the fit, per inlier: a ring is hollow
  double max_shell_fraction =
      0.5;  ///< returns 1.5–3 thresholds from the circle, per inlier: a ring is thin
  double max_rms_m = 0.04;  ///< RMS point-to-circle distance of the refined fit [m]
  /// Band of the ring centre's world height: the ring rides at a known height on its vehicle,
  /// circles fitted to the floor or a box edge do not (default: any height) [m].
  double center_z_min_m = -std::numeric_limits<double>::infinity();
  double center_z_max_m = std::numeric_limits<double>::infinity();
  /// With a map given to detect(): a ring is hollow, so its centre lies about a radius from the
  /// nearest surface; circles fitted to the MID360's scan curves on a wall or to pillars are
  /// centred on one. Detections whose centre the map puts closer than this to a surface are
  /// dropped (0: off) [m].
  double min_hole_clearance_m = 0.0;
  /// This many returns of the frame through the hole, from well behind the ring's plane (with
  /// at most max_blocked_share of them blocked near it), overrule the map's clearance test: the
  /// frame sees the hole free now where the map remembers a moving ring's own band (0: the
  /// map always decides).
  int hole_free_rays_override = 3;
  /// ... only where the rays cross the ring's plane steeply enough to tell the hole from the
  /// plane: at most this angle between the line of sight and the ring's axis. Seen edge-on, a
  /// circle drawn on a wall has rays grazing along the wall "through" it [deg].
  double hole_override_max_aspect_deg = 60.0;
  std::uint32_t seed = 1;   ///< RANSAC seed (deterministic runs)

  // ---- Sensor model: what the ring should give at its range and aspect -----------------
  RingSensorModel sensor;  ///< the LiDAR's density; RingSensorModel::from_lidar(vehicle.lidar)
  double ring_thickness_m = 0.03;  ///< radial thickness of the band (outer radius =
                                   ///< ring_radius_m + thickness/2) [m]
  double points_z_max_m =
      std::numeric_limits<double>::infinity();  ///< the caller removed returns above this
                                                ///< world z (a crop): only the ring's part
                                                ///< below it is expected to return [m]
  double min_return_share =
      0.4;  ///< inliers ≥ max(min_inliers, share × predicted returns at the fit's range/aspect)
  double min_arc_share =
      0.2;  ///< arc coverage ≥ share × the coverage the predicted returns would give
  double usable_return_factor = 1.0;  ///< the usable range is where the face-on prediction
                                      ///< falls to factor × min_inliers (capped by max_range_m)
  // ---- Free space through the hole -------------------------------------------------------
  double hole_ray_radius_factor =
      0.7;  ///< rays crossing the ring's plane within this share of the radius pass the hole
  double hole_behind_m =
      0.3;  ///< a return through the hole closer than this behind (or in front of) the plane
            ///< lies on a surface the circle is drawn on: the hole is not free [m]
  double hole_front_m =
      0.3;  ///< returns through the hole up to this far in front of the plane block it too (a
            ///< convex surface the circle is drawn on); farther ones are occluders [m]
  double max_arc_gap_deg =
      200.0;  ///< largest empty arc of the circle between inliers [deg] (360: off)
  double max_see_through_ratio =
      1.0;  ///< angular bins of the circle where rays cross the band's footprint and return
            ///< from behind it, per bin holding inliers: the circle continues where nothing is
  double max_blocked_share =
      0.2;  ///< largest share of the through-hole returns that may be blocked (≥ 2 blocked)
  // ---- Planarity: a circle drawn on a wall lies in a surface that continues past it --------
  /// Returns of the frame in the circle's plane (within plane_threshold_m) outside the band's
  /// shell, out to plane_reach_m past the radius, outside the 120° sector below the centre
  /// (the mast and the vehicle body), per inlier: above this the circle is part of a larger
  /// surface (a wall, a container side seen obliquely), not a ring in free space (inf: off).
  /// On the dev seeds 21–24 the false detections had 0–3.6 (outdoor 0–1.6), 8 of 800 true
  /// ones more than 1.
  double max_plane_point_ratio = 1.0;
  double plane_reach_m = 0.6;  ///< outer edge of the in-plane annulus, past the radius [m]

  // ---- Track-before-detect: a lower bar inside a confirmed track's gate --------------------
  // A circle whose centre lies where a confirmed track predicts the ring (a prior given to
  // detect()) needs less evidence of its own: the track already is. The tests that tell a ring
  // from a surface (tilt, radius, residual, hole, shell, height, free space, map) stay as they
  // are; only the amount of band seen is relaxed, which is what a ring seen nearly edge-on or
  // at range lacks (one arc of its band, a few returns). Inside a gate the less demanding of
  // each gated_* value and its ordinary counterpart applies.
  int gated_min_inliers = 4;            ///< min_inliers inside a prior's gate
  double gated_return_share = 0.2;      ///< min_return_share inside a prior's gate
  double gated_arc_share = 0.1;         ///< min_arc_share inside a prior's gate
  double gated_max_arc_gap_deg = 300.0;  ///< max_arc_gap_deg inside a prior's gate [deg]
  double gated_min_inplane_spread_m = 0.025;  ///< min_inplane_spread_m inside a gate [m]
  double gated_min_cluster_extent_m = 0.2;    ///< min_cluster_extent_m near a gate [m]
  int gated_min_cluster_points = 4;           ///< min_cluster_points near a gate
  /// Inside the gate of a prior moving at least this fast, the map's memory of the centre
  /// (min_hole_clearance_m) is not held against the circle: a moving ring's band leaves its
  /// trail on the map where its centre is a moment later, and a wall does not move
  /// (infinity: the map always decides) [m/s].
  double gated_map_min_speed_mps = 0.3;

  void validate() const;
};

/// One detected ring.
struct RingDetection {
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_world =
      Eigen::Vector3d::UnitX();  ///< unit, sign chosen to face the sensor
  double radius_m = 0.0;
  int inliers = 0;
  int cluster_points = 0;
  double rms_m = 0.0;         ///< RMS point-to-circle distance of the inliers [m]
  double arc_coverage = 0.0;  ///< share of the circle's angular bins holding inliers
  double score = 0.0;         ///< inliers × arc coverage: what ranks the detections
  int hole_points = 0;        ///< returns inside the hole (in the plane, ρ < 0.6 r)
  int shell_points = 0;       ///< returns 1.5–3 inlier thresholds from the circle
  double range_m = 0.0;       ///< sensor to centre [m]
  double aspect_rad = 0.0;    ///< line of sight to axis (0: face-on) [rad]
  double predicted_returns = 0.0;  ///< the sensor model's expectation at range and aspect
                                   ///< (the part below points_z_max_m)
  int hole_free_returns = 0;       ///< returns through the hole well behind the plane
  int hole_blocked_returns = 0;    ///< returns through the hole on or near the plane
  int see_through_bins = 0;  ///< 10° bins without inliers where rays crossed the band's place
  double max_arc_gap_deg = 0.0;  ///< largest empty arc between inliers [deg]
  bool gated = false;  ///< accepted inside a prior's gate under the lower bar (gated_* fields)
  int plane_points = 0;  ///< returns in the circle's plane around it (max_plane_point_ratio)
};

/// What became of one cluster of the frame (diagnostics: why a ring was missed).
struct RingCandidateReport {
  Eigen::Vector3d min_world = Eigen::Vector3d::Zero();  ///< bounding box of the cluster
  Eigen::Vector3d max_world = Eigen::Vector3d::Zero();
  int points = 0;
  /// "accepted", a rejection reason of the ring checks, "cluster too small" or "too large
  /// after wall removal" (a static string).
  const char* outcome = "";
};

/// Outcome of `RingDetector::detect`.
struct RingDetectionResult {
  enum class Status { kDetected, kNoRing, kEmptyScan, kNoValidPoints, kInvalidOrigin };
  Status status = Status::kNoRing;
  std::string message;               ///< why nothing was detected (empty when kDetected)
  std::vector<RingDetection> rings;  ///< best first (highest score)
  int points_used = 0;               ///< after cropping and ground removal
  int points_non_finite = 0;         ///< NaN/inf points skipped
  int clusters = 0;                  ///< candidate clusters examined by the circle RANSAC
  int planes_removed = 0;            ///< wall patches removed from oversized clusters
  std::vector<RingCandidateReport> candidates;  ///< every cluster examined or dropped
  bool detected() const { return status == Status::kDetected; }
};

const char* to_string(RingDetectionResult::Status status);

/// Optional region of interest: only points within radius_m of center_world are used
/// (the tracker's prediction).
struct RegionOfInterest {
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();
  double radius_m = 2.0;
};

/// Where a track predicts a ring in this frame (track-before-detect; see detect()).
struct DetectionPrior {
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();
  double radius_m = 0.5;   ///< gate radius around the prediction [m]
  double speed_mps = 0.0;  ///< the track's speed [m/s]
};

class RingDetector {
 public:
  explicit RingDetector(const RingDetectorConfig& config = RingDetectorConfig());

  const RingDetectorConfig& config() const { return config_; }

  /// Expected returns on the ring in one frame at range_m and aspect_rad (0: face-on).
  double predicted_returns(double range_m, double aspect_rad = 0.0) const;
  /// Inliers a detection at range_m and aspect_rad needs: max(min_inliers, ⌈share·predicted⌉).
  int required_returns(double range_m, double aspect_rad = 0.0) const;
  /// Largest range at which a face-on ring is expected to give the inliers the acceptance
  /// needs (usable_return_factor × min_inliers), capped by max_range_m [m].
  double usable_range_m() const { return usable_range_m_; }
  /// Smallest modelled range: closer, the elevation band cuts the ring off
  /// (RingSensorModel::full_view_range_m; 1.9 m for the MID360 and the 1 m ring) [m].
  double min_usable_range_m() const { return min_usable_range_m_; }

  /// Detect rings in a (deskewed) scan of world points seen from sensor_origin_world.
  /// `map` (optional, e.g. the planner's ESDF) enables the hole test of min_hole_clearance_m.
  /// `priors` (optional, e.g. RingTracker::detection_priors) are gates where a track predicts a
  /// ring: circles centred inside one are accepted on the lower gated_* bar. The whole frame
  /// is still searched, and a circle outside every gate needs the full evidence.
  RingDetectionResult detect(const std::vector<Eigen::Vector3d>& points_world,
                             const Eigen::Vector3d& sensor_origin_world,
                             const std::optional<RegionOfInterest>& roi = std::nullopt,
                             const DistanceField* map = nullptr,
                             const std::vector<DetectionPrior>& priors = {}) const;

 private:
  RingDetectorConfig config_;
  double usable_range_m_ = 0.0;
  double min_usable_range_m_ = 0.0;
};

/// Least-squares refinement of a 3-D circle (centre, unit normal, radius) on the given points,
/// Levenberg–Marquardt on the point-to-circle distance starting from the given guess. Exposed
/// for tests. Returns the RMS distance after refinement.
double refine_circle(const std::vector<Eigen::Vector3d>& points, Eigen::Vector3d& center,
                     Eigen::Vector3d& normal, double& radius, int iterations = 10,
                     bool fix_radius = false);

/// Exact Euclidean clustering: connected components of the graph linking points closer than
/// tolerance_m; components with a size outside [min_points, max_points] are dropped. Each
/// cluster lists point indices in increasing order; clusters are ordered by their first index.
std::vector<std::vector<int>> euclidean_clusters(const std::vector<Eigen::Vector3d>& points,
                                                 double tolerance_m, int min_points,
                                                 int max_points);

/// Distance of a point to a 3-D circle.
double point_to_circle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& center,
                                const Eigen::Vector3d& normal, double radius);

}  // namespace earol::tracking
