#pragma once
/// \file
/// `RingDetector`: finds the target ring (EAROL section VII: "the ring can be easily recognized
/// using RANSAC") in a LiDAR scan given in world coordinates.
///
/// Pipeline (`detect`): range/region crop → ground removal (lowest points of a 2-D grid) →
/// Euclidean clustering → per plausible cluster, RANSAC of a 3-D circle through 3 points (the
/// model of PCL's SACMODEL_CIRCLE3D: centre, normal, radius) with the radius constrained to the
/// known ring → Gauss–Newton refinement with the known radius → checks of inlier share,
/// angular coverage and in-plane spread of the inliers, fit residual and measured radius.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace earol::tracking {

/// Parameters of `RingDetector`.
struct RingDetectorConfig {
  double ring_radius_m = 0.49;         ///< radius of the returns: 1 m outer diameter, 3 cm thick band [m]
  double radius_tolerance_m = 0.08;    ///< accepted |r − ring_radius_m| [m]
  double ring_band_m = 0.08;           ///< band width along the ring axis; the centre is placed
                                       ///< half a band behind the visible face (0: no correction) [m]
  double max_range_m = 12.0;           ///< ignore points farther from the sensor [m]
  double min_range_m = 0.3;            ///< ignore points closer (airframe) [m]
  double ground_cell_m = 1.0;          ///< ground-removal grid cell [m]
  double ground_height_m = 0.15;       ///< points this close above the cell's lowest point are ground [m]
  double cluster_tolerance_m = 0.35;   ///< Euclidean clustering distance (MID360 lines cross a ring sparsely) [m]
  int min_cluster_points = 8;          ///< smaller clusters are ignored
  int max_cluster_points = 20000;      ///< larger clusters are ignored
  double max_cluster_extent_m = 2.5;   ///< larger bounding-box side: not a ring (nor ring + post + chassis) [m]
  double ransac_threshold_m = 0.03;    ///< inlier distance to the circle [m]
  int ransac_iterations = 300;         ///< RANSAC iterations per cluster
  int min_inliers = 8;                 ///< fewer inliers: no ring
  double min_inlier_ratio = 0.05;      ///< inliers / cluster points (the cluster may hold the vehicle too)
  double min_arc_coverage = 0.10;      ///< share of 36 angular bins of the circle that hold inliers
  double min_inplane_spread_m = 0.05;  ///< smaller in-plane std of the inliers (full circle: r/√2) [m]
  double max_hole_fraction = 0.3;      ///< returns inside 0.6 r of the fit, per inlier: a ring is hollow
  double max_rms_m = 0.03;             ///< RMS point-to-circle distance of the refined fit [m]
  std::uint32_t seed = 1;              ///< RANSAC seed (deterministic runs)

  void validate() const;
};

/// One detected ring.
struct RingDetection {
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_world = Eigen::Vector3d::UnitX();  ///< unit, sign chosen to face the sensor
  double radius_m = 0.0;
  int inliers = 0;
  int cluster_points = 0;
  double rms_m = 0.0;           ///< RMS point-to-circle distance of the inliers [m]
  double arc_coverage = 0.0;    ///< share of the circle's angular bins holding inliers
};

/// Outcome of `RingDetector::detect`.
struct RingDetectionResult {
  enum class Status { kDetected, kNoRing, kEmptyScan, kNoValidPoints, kInvalidOrigin };
  Status status = Status::kNoRing;
  std::string message;                 ///< why nothing was detected (empty when kDetected)
  std::vector<RingDetection> rings;    ///< best first (most inliers)
  int points_used = 0;                 ///< after cropping and ground removal
  int points_non_finite = 0;           ///< NaN/inf points skipped
  int clusters = 0;                    ///< clusters examined
  bool detected() const { return status == Status::kDetected; }
};

const char* to_string(RingDetectionResult::Status status);

/// Optional region of interest: only points within radius_m of center_world are used
/// (the tracker's prediction).
struct RegionOfInterest {
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();
  double radius_m = 2.0;
};

class RingDetector {
 public:
  explicit RingDetector(const RingDetectorConfig& config = RingDetectorConfig());

  const RingDetectorConfig& config() const { return config_; }

  /// Detect rings in a scan of world points seen from sensor_origin_world.
  RingDetectionResult detect(const std::vector<Eigen::Vector3d>& points_world,
                             const Eigen::Vector3d& sensor_origin_world,
                             const std::optional<RegionOfInterest>& roi = std::nullopt) const;

 private:
  RingDetectorConfig config_;
};

/// Least-squares refinement of a 3-D circle (centre, unit normal, radius) on the given points,
/// Gauss–Newton on the point-to-circle distance starting from the given guess. Exposed for
/// tests. Returns the RMS distance after refinement.
double refine_circle(const std::vector<Eigen::Vector3d>& points, Eigen::Vector3d& center,
                     Eigen::Vector3d& normal, double& radius, int iterations = 10, bool fix_radius = false);

/// Exact Euclidean clustering: connected components of the graph linking points closer than
/// tolerance_m; components with a size outside [min_points, max_points] are dropped. Each
/// cluster lists point indices in increasing order; clusters are ordered by their first index.
std::vector<std::vector<int>> euclidean_clusters(const std::vector<Eigen::Vector3d>& points, double tolerance_m,
                                                 int min_points, int max_points);

/// Distance of a point to a 3-D circle.
double point_to_circle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& center,
                                const Eigen::Vector3d& normal, double radius);

}  // namespace earol::tracking
