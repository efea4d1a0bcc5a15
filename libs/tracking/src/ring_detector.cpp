// RingDetector: crop → ground removal → Euclidean clustering → wall-plane removal in oversized
// clusters → RANSAC of a 3-D circle (the model of PCL's SACMODEL_CIRCLE3D, written here so that
// it is deterministic, quiet — PCL's sampler prints on degenerate samples — and aware of the
// known radius and of the ring's hole while scoring) → Levenberg–Marquardt refinement with the
// known radius → band correction and plausibility checks.
//
// Why these steps (per-frame diagnosis on the simulator's MID360 scans, benchmarks/RESULTS.md):
// one 0.1 s MID360 frame puts only 12–40 returns on a 1 m ring at 4–5 m, in strokes ~0.3 m
// apart, so a tight clustering splits the ring; in the maze the ring's cluster merges with
// the walls and crates it passes, and with its own mast and chassis everywhere. Plain
// "most inliers" RANSAC then locks onto circles drawn through the chassis or a wall. Hence:
// a wide clustering tolerance, large planes removed before the circle search, samples no
// farther apart than the ring's diameter and a score that penalises points inside the hole.
//
// Euclidean clustering is exact (same partition as PCL's EuclideanClusterExtraction, checked
// in the tests) but runs on a hash grid with cell-level union-find: with cells of edge
// tolerance/√3 the points of a cell are always connected, so dense surfaces cost one check per
// neighbouring cell pair instead of a radius search per point.
#include "earol/tracking/ring_detector.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <unordered_map>

#include "earol/core/error.hpp"

namespace earol::tracking {

void RingDetectorConfig::validate() const {
  EAROL_CHECK(ring_radius_m > 0.0 && std::isfinite(ring_radius_m),
              "ring_detector.ring_radius_m must be positive, got " << ring_radius_m);
  EAROL_CHECK(
      radius_tolerance_m > 0.0 && radius_tolerance_m < ring_radius_m,
      "ring_detector.radius_tolerance_m must be in (0, ring_radius_m), got " << radius_tolerance_m);
  EAROL_CHECK(ring_band_m >= 0.0, "ring_detector.ring_band_m must be >= 0, got " << ring_band_m);
  EAROL_CHECK(max_range_m > min_range_m && min_range_m >= 0.0,
              "ring_detector: need 0 <= min_range_m < max_range_m, got " << min_range_m << ", "
                                                                         << max_range_m);
  EAROL_CHECK(ground_cell_m > 0.0, "ring_detector.ground_cell_m must be positive");
  EAROL_CHECK(ground_height_m >= 0.0, "ring_detector.ground_height_m must be >= 0");
  EAROL_CHECK(cluster_tolerance_m > 0.0, "ring_detector.cluster_tolerance_m must be positive");
  EAROL_CHECK(fine_cluster_tolerance_m > 0.0 && fine_cluster_tolerance_m <= cluster_tolerance_m,
              "ring_detector.fine_cluster_tolerance_m must be in (0, cluster_tolerance_m], got "
                  << fine_cluster_tolerance_m);
  EAROL_CHECK(min_cluster_points >= 3 && max_cluster_points >= min_cluster_points,
              "ring_detector: need 3 <= min_cluster_points <= max_cluster_points");
  EAROL_CHECK(min_cluster_extent_m >= 0.0 && min_cluster_extent_m < 2.0 * ring_radius_m,
              "ring_detector.min_cluster_extent_m must be in [0, ring diameter), got "
                  << min_cluster_extent_m);
  EAROL_CHECK(max_cluster_extent_m > 2.0 * ring_radius_m,
              "ring_detector.max_cluster_extent_m must exceed the ring diameter, got "
                  << max_cluster_extent_m);
  EAROL_CHECK(plane_threshold_m > 0.0, "ring_detector.plane_threshold_m must be positive");
  EAROL_CHECK(plane_min_extent_m > 2.0 * ring_radius_m,
              "ring_detector.plane_min_extent_m must exceed the ring diameter (or the ring is "
              "removed), got "
                  << plane_min_extent_m);
  EAROL_CHECK(plane_min_points >= 3, "ring_detector.plane_min_points must be >= 3");
  EAROL_CHECK(max_planes >= 0 && plane_iterations >= 1,
              "ring_detector: need max_planes >= 0, plane_iterations >= 1");
  EAROL_CHECK(ransac_threshold_m > 0.0, "ring_detector.ransac_threshold_m must be positive");
  EAROL_CHECK(ransac_iterations >= 1, "ring_detector.ransac_iterations must be >= 1");
  EAROL_CHECK(ransac_hypotheses >= 1 && ransac_hypotheses <= 16,
              "ring_detector.ransac_hypotheses must be in 1…16, got " << ransac_hypotheses);
  EAROL_CHECK(
      ransac_voxel_m >= 0.0 && ransac_voxel_m < ransac_threshold_m * 2.0,
      "ring_detector.ransac_voxel_m must be in [0, 2 ransac_threshold_m), got " << ransac_voxel_m);
  EAROL_CHECK(max_normal_tilt_deg >= 0.0 && max_normal_tilt_deg <= 90.0,
              "ring_detector.max_normal_tilt_deg must be in [0, 90], got " << max_normal_tilt_deg);
  EAROL_CHECK(min_sample_spacing_m >= 0.0 && min_sample_spacing_m < ring_radius_m,
              "ring_detector.min_sample_spacing_m must be in [0, ring_radius_m)");
  EAROL_CHECK(hole_weight >= 0.0 && shell_weight >= 0.0,
              "ring_detector: hole_weight and shell_weight must be >= 0");
  EAROL_CHECK(min_inliers >= 3, "ring_detector.min_inliers must be >= 3");
  EAROL_CHECK(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0,
              "ring_detector.min_inlier_ratio must be in [0, 1]");
  EAROL_CHECK(min_arc_coverage >= 0.0 && min_arc_coverage <= 1.0,
              "ring_detector.min_arc_coverage must be in [0, 1]");
  EAROL_CHECK(max_rms_m > 0.0, "ring_detector.max_rms_m must be positive");
  EAROL_CHECK(!std::isnan(center_z_min_m) && !std::isnan(center_z_max_m) && center_z_min_m <= center_z_max_m,
              "ring_detector: need center_z_min_m <= center_z_max_m, got " << center_z_min_m << ", " << center_z_max_m);
  EAROL_CHECK(min_hole_clearance_m >= 0.0 && std::isfinite(min_hole_clearance_m),
              "ring_detector.min_hole_clearance_m must be >= 0, got " << min_hole_clearance_m);
  EAROL_CHECK(hole_override_max_aspect_deg >= 0.0 && hole_override_max_aspect_deg <= 90.0,
              "ring_detector.hole_override_max_aspect_deg must be in [0, 90], got "
                  << hole_override_max_aspect_deg);
  EAROL_CHECK(hole_free_rays_override >= 0,
              "ring_detector.hole_free_rays_override must be >= 0, got " << hole_free_rays_override);
  EAROL_CHECK(max_hole_fraction >= 0.0 && max_shell_fraction >= 0.0,
              "ring_detector: max_hole_fraction and max_shell_fraction must be >= 0");
  EAROL_CHECK(min_inplane_spread_m >= 0.0 && min_inplane_spread_m < ring_radius_m,
              "ring_detector.min_inplane_spread_m must be in [0, ring_radius_m)");
  sensor.validate();
  EAROL_CHECK(ring_thickness_m > 0.0 && ring_thickness_m < ring_radius_m,
              "ring_detector.ring_thickness_m must be in (0, ring_radius_m), got "
                  << ring_thickness_m);
  EAROL_CHECK(min_return_share >= 0.0 && min_return_share <= 1.0,
              "ring_detector.min_return_share must be in [0, 1], got " << min_return_share);
  EAROL_CHECK(min_arc_share >= 0.0 && min_arc_share <= 1.0,
              "ring_detector.min_arc_share must be in [0, 1], got " << min_arc_share);
  EAROL_CHECK(usable_return_factor > 0.0 && std::isfinite(usable_return_factor),
              "ring_detector.usable_return_factor must be positive, got " << usable_return_factor);
  EAROL_CHECK(hole_ray_radius_factor > 0.0 && hole_ray_radius_factor < 1.0,
              "ring_detector.hole_ray_radius_factor must be in (0, 1), got "
                  << hole_ray_radius_factor);
  EAROL_CHECK(hole_behind_m >= 0.0, "ring_detector.hole_behind_m must be >= 0, got "
                                        << hole_behind_m);
  EAROL_CHECK(hole_front_m >= 0.0 && std::isfinite(hole_front_m),
              "ring_detector.hole_front_m must be >= 0, got " << hole_front_m);
  EAROL_CHECK(!std::isnan(points_z_max_m), "ring_detector.points_z_max_m must not be NaN");
  EAROL_CHECK(max_arc_gap_deg > 0.0 && max_arc_gap_deg <= 360.0,
              "ring_detector.max_arc_gap_deg must be in (0, 360], got " << max_arc_gap_deg);
  EAROL_CHECK(max_see_through_ratio >= 0.0,
              "ring_detector.max_see_through_ratio must be >= 0, got " << max_see_through_ratio);
  EAROL_CHECK(max_blocked_share >= 0.0 && max_blocked_share <= 1.0,
              "ring_detector.max_blocked_share must be in [0, 1], got " << max_blocked_share);
  // The gated_* values are a lower bar: inside a gate the less demanding of each pair applies.
  EAROL_CHECK(gated_min_inliers >= 3,
              "ring_detector.gated_min_inliers must be >= 3, got " << gated_min_inliers);
  EAROL_CHECK(gated_return_share >= 0.0 && gated_return_share <= 1.0,
              "ring_detector.gated_return_share must be in [0, 1], got " << gated_return_share);
  EAROL_CHECK(gated_arc_share >= 0.0 && gated_arc_share <= 1.0,
              "ring_detector.gated_arc_share must be in [0, 1], got " << gated_arc_share);
  EAROL_CHECK(gated_max_arc_gap_deg > 0.0 && gated_max_arc_gap_deg <= 360.0,
              "ring_detector.gated_max_arc_gap_deg must be in (0, 360], got "
                  << gated_max_arc_gap_deg);
  EAROL_CHECK(gated_min_inplane_spread_m >= 0.0 && gated_min_inplane_spread_m < ring_radius_m,
              "ring_detector.gated_min_inplane_spread_m must be in [0, ring_radius_m), got "
                  << gated_min_inplane_spread_m);
  EAROL_CHECK(gated_min_cluster_extent_m >= 0.0 && gated_min_cluster_extent_m < 2.0 * ring_radius_m,
              "ring_detector.gated_min_cluster_extent_m must be in [0, ring diameter), got "
                  << gated_min_cluster_extent_m);
  EAROL_CHECK(gated_min_cluster_points >= 3,
              "ring_detector.gated_min_cluster_points must be >= 3, got " << gated_min_cluster_points);
  EAROL_CHECK(max_plane_point_ratio >= 0.0,
              "ring_detector.max_plane_point_ratio must be >= 0 (infinity: off), got "
                  << max_plane_point_ratio);
  EAROL_CHECK(plane_reach_m > 0.0 && std::isfinite(plane_reach_m),
              "ring_detector.plane_reach_m must be positive, got " << plane_reach_m);
  EAROL_CHECK(gated_map_min_speed_mps >= 0.0,
              "ring_detector.gated_map_min_speed_mps must be >= 0 (infinity: off), got "
                  << gated_map_min_speed_mps);
}

RingSensorModel RingSensorModel::from_lidar(const LidarParams& lidar) {
  lidar.validate();
  RingSensorModel m;
  m.points_per_second = lidar.points_per_second;
  m.frame_duration_s = 1.0 / lidar.frame_rate_hz;
  m.min_elevation_deg = lidar.min_elevation_deg;
  m.max_elevation_deg = lidar.max_elevation_deg;
  return m;
}

void RingSensorModel::validate() const {
  EAROL_CHECK(points_per_second > 0.0 && std::isfinite(points_per_second),
              "ring_detector.sensor.points_per_second must be positive, got "
                  << points_per_second);
  EAROL_CHECK(frame_duration_s > 0.0 && std::isfinite(frame_duration_s),
              "ring_detector.sensor.frame_duration_s must be positive, got " << frame_duration_s);
  EAROL_CHECK(min_elevation_deg >= -90.0 && max_elevation_deg <= 90.0 &&
                  min_elevation_deg < max_elevation_deg,
              "ring_detector.sensor: need -90 <= min_elevation_deg < max_elevation_deg <= 90, got "
                  << min_elevation_deg << ", " << max_elevation_deg);
  EAROL_CHECK(lines >= 1, "ring_detector.sensor.lines must be >= 1, got " << lines);
}

double RingSensorModel::shots_per_steradian() const {
  const double to_rad = M_PI / 180.0;
  const double solid_angle =
      2.0 * M_PI * (std::sin(max_elevation_deg * to_rad) - std::sin(min_elevation_deg * to_rad));
  return points_per_second * frame_duration_s / solid_angle;
}

double RingSensorModel::full_view_range_m(double outer_radius_m) const {
  const double quarter_span_rad = 0.25 * (max_elevation_deg - min_elevation_deg) * M_PI / 180.0;
  return outer_radius_m / std::tan(quarter_span_rad);
}

double ring_projected_area(double outer_radius_m, double inner_radius_m, double band_m,
                           double aspect_rad) {
  EAROL_CHECK(outer_radius_m > 0.0 && inner_radius_m >= 0.0 && inner_radius_m < outer_radius_m &&
                  band_m >= 0.0 && std::isfinite(aspect_rad),
              "ring_projected_area: need 0 <= inner < outer radius, band >= 0 and a finite aspect");
  const double c = std::abs(std::cos(aspect_rad)), s = std::abs(std::sin(aspect_rad));
  const double solid = M_PI * outer_radius_m * outer_radius_m * c + 2.0 * outer_radius_m * band_m * s;
  // See-through part: scaling the minor axis by 1/|cos α| turns both inner ellipses into
  // circles of radius r_in δ = b·tan α apart; their lens area, scaled back by |cos α|.
  double through = 0.0;
  if (c > 1e-9) {
    const double r = inner_radius_m, delta = band_m * s / c;
    if (delta < 2.0 * r) {
      const double lens =
          2.0 * r * r * std::acos(delta / (2.0 * r)) - 0.5 * delta * std::sqrt(4.0 * r * r - delta * delta);
      through = lens * c;
    }
  }
  return std::max(0.0, solid - through);
}

const char* to_string(RingDetectionResult::Status status) {
  switch (status) {
    case RingDetectionResult::Status::kDetected:
      return "detected";
    case RingDetectionResult::Status::kNoRing:
      return "no ring";
    case RingDetectionResult::Status::kEmptyScan:
      return "empty scan";
    case RingDetectionResult::Status::kNoValidPoints:
      return "no valid points";
    case RingDetectionResult::Status::kInvalidOrigin:
      return "invalid sensor origin";
  }
  return "unknown";
}

namespace {

using Points = std::vector<Eigen::Vector3d>;

/// Two unit vectors completing n to an orthonormal basis.
void tangent_basis(const Eigen::Vector3d& n, Eigen::Vector3d& u, Eigen::Vector3d& v) {
  const Eigen::Vector3d a =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  u = n.cross(a).normalized();
  v = n.cross(u);
}

/// The circle through three points (circumcircle in their plane); false when degenerate.
bool circle_through(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                    Eigen::Vector3d& center, Eigen::Vector3d& normal, double& radius) {
  const Eigen::Vector3d u = b - a, v = c - a, w = u.cross(v);
  const double w2 = w.squaredNorm();
  if (w2 < 1e-12 * u.squaredNorm() * v.squaredNorm() || w2 < 1e-16) return false;
  center = a + (u.squaredNorm() * v.cross(w) + v.squaredNorm() * w.cross(u)) / (2.0 * w2);
  normal = w / std::sqrt(w2);
  radius = (center - a).norm();
  return true;
}

/// Largest side of the bounding box of the indexed points.
double extent_of(const Points& cloud, const std::vector<int>& idx) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (int i : idx) {
    lo = lo.cwiseMin(cloud[static_cast<std::size_t>(i)]);
    hi = hi.cwiseMax(cloud[static_cast<std::size_t>(i)]);
  }
  return idx.empty() ? 0.0 : (hi - lo).maxCoeff();
}

/// One point per occupied voxel of edge voxel_m (the first one met), order kept; voxel_m = 0
/// keeps every point.
Points voxel_downsample(const Points& pts, double voxel_m) {
  if (voxel_m <= 0.0) return pts;
  std::unordered_map<std::uint64_t, int> seen;
  seen.reserve(pts.size());
  Points out;
  out.reserve(pts.size());
  for (const Eigen::Vector3d& p : pts) {
    const Eigen::Vector3d q = p / voxel_m;
    const std::uint64_t key =
        (static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(q.x())) & 0x1fffff)) |
        (static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(q.y())) & 0x1fffff)
         << 21) |
        (static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(q.z())) & 0x1fffff) << 42);
    if (seen.emplace(key, 1).second) out.push_back(p);
  }
  return out;
}

/// Three distinct indices in [0, n) whose points are between min_d and max_d apart pairwise;
/// false after a bounded number of draws.
bool sample_triple(const Points& pts, double min_d, double max_d, std::mt19937& rng, int& i, int& j,
                   int& k, const std::vector<int>* pool = nullptr) {
  const int n = pool ? static_cast<int>(pool->size()) : static_cast<int>(pts.size());
  if (n < 3) return false;
  std::uniform_int_distribution<int> uniform(0, n - 1);
  auto pick = [&](std::mt19937& g) {
    return pool ? (*pool)[static_cast<std::size_t>(uniform(g))] : uniform(g);
  };
  const double min2 = min_d * min_d, max2 = max_d * max_d;
  auto ok = [&](int a, int b) {
    const double d2 =
        (pts[static_cast<std::size_t>(a)] - pts[static_cast<std::size_t>(b)]).squaredNorm();
    return a != b && d2 >= min2 && d2 <= max2;
  };
  for (int attempt = 0; attempt < 30; ++attempt) {
    i = pick(rng);
    j = pick(rng);
    if (!ok(i, j)) continue;
    for (int a2 = 0; a2 < 4; ++a2) {
      k = pick(rng);
      if (ok(i, k) && ok(j, k)) return true;
    }
  }
  return false;
}

// ---- Step 4: wall removal ------------------------------------------------------------------

/// Removes from `idx` (indices into cloud) the connected patches of large planes: repeated
/// plane RANSAC with locally sampled triples; a plane's inliers are split into connected
/// components and only components larger than plane_min_extent_m go, so a ring near (or
/// coplanar with) a wall keeps its points. Returns the number of patches removed.
int remove_large_planes(const Points& cloud, std::vector<int>& idx, const RingDetectorConfig& c,
                        std::mt19937& rng) {
  int removed = 0;
  for (int plane = 0; plane < c.max_planes && static_cast<int>(idx.size()) >= c.plane_min_points;
       ++plane) {
    Points pts;
    pts.reserve(idx.size());
    for (int i : idx) pts.push_back(cloud[static_cast<std::size_t>(i)]);
    // Hypotheses are sampled and scored on a 0.1 m voxel subset (walls are dense), applied to all.
    const Points sub = voxel_downsample(pts, 0.1);
    int best_count = 0;
    Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
    double best_d = 0.0;
    for (int it = 0; it < c.plane_iterations; ++it) {
      int a = 0, b = 0, k = 0;
      if (!sample_triple(sub, 0.1, c.plane_min_extent_m, rng, a, b, k)) break;
      const Eigen::Vector3d& pa = sub[static_cast<std::size_t>(a)];
      Eigen::Vector3d n =
          (sub[static_cast<std::size_t>(b)] - pa).cross(sub[static_cast<std::size_t>(k)] - pa);
      if (n.norm() < 1e-6) continue;
      n.normalize();
      const double d = n.dot(pa);
      int count = 0;
      for (const Eigen::Vector3d& p : sub) count += std::abs(n.dot(p) - d) <= c.plane_threshold_m;
      if (count > best_count) {
        best_count = count;
        best_n = n;
        best_d = d;
      }
    }
    best_count = 0;
    for (const Eigen::Vector3d& p : pts)
      best_count += std::abs(best_n.dot(p) - best_d) <= c.plane_threshold_m;
    if (best_count < c.plane_min_points) break;
    std::vector<int> inliers;  // positions in pts / idx
    Points inlier_pts;
    for (std::size_t q = 0; q < pts.size(); ++q)
      if (std::abs(best_n.dot(pts[q]) - best_d) <= c.plane_threshold_m) {
        inliers.push_back(static_cast<int>(q));
        inlier_pts.push_back(pts[q]);
      }
    const std::vector<std::vector<int>> patches =
        euclidean_clusters(inlier_pts, c.fine_cluster_tolerance_m, c.plane_min_points,
                           static_cast<int>(inlier_pts.size()));
    std::vector<char> drop(idx.size(), 0);
    int dropped_here = 0;
    for (const std::vector<int>& patch : patches) {
      if (extent_of(inlier_pts, patch) <= c.plane_min_extent_m) continue;
      for (int q : patch) drop[static_cast<std::size_t>(inliers[static_cast<std::size_t>(q)])] = 1;
      ++dropped_here;
    }
    if (dropped_here == 0) break;  // the dominant plane is small: nothing wall-like is left
    removed += dropped_here;
    std::vector<int> kept;
    kept.reserve(idx.size());
    for (std::size_t q = 0; q < idx.size(); ++q)
      if (!drop[q]) kept.push_back(idx[q]);
    idx.swap(kept);
  }
  return removed;
}

// ---- Step 5: circle RANSAC -----------------------------------------------------------------

/// Indices of the points of `sub` that do not lie on a 2-D surface of `all`: fewer than 5
/// neighbours within radius_m (too sparse to tell), or a second principal standard deviation
/// of the neighbourhood below max_sigma_m. The ring's band is 3–8 cm wide, a wall, crate or
/// chassis face spreads over the whole ball (σ₂ ≈ radius/2). Used to guide the sampling only.
std::vector<int> thin_points(const Points& sub, const Points& all, double radius_m,
                             double max_sigma_m) {
  std::unordered_map<std::uint64_t, std::vector<int>> grid;
  auto key = [&](const Eigen::Vector3d& p, int dx, int dy, int dz) {
    const Eigen::Vector3d q = p / radius_m;
    return (static_cast<std::uint64_t>((static_cast<std::int64_t>(std::floor(q.x())) + dx) &
                                       0x1fffff)) |
           (static_cast<std::uint64_t>((static_cast<std::int64_t>(std::floor(q.y())) + dy) &
                                       0x1fffff)
            << 21) |
           (static_cast<std::uint64_t>((static_cast<std::int64_t>(std::floor(q.z())) + dz) &
                                       0x1fffff)
            << 42);
  };
  for (std::size_t i = 0; i < all.size(); ++i)
    grid[key(all[i], 0, 0, 0)].push_back(static_cast<int>(i));
  std::vector<int> thin;
  const double r2 = radius_m * radius_m;
  for (std::size_t q = 0; q < sub.size(); ++q) {
    const Eigen::Vector3d& p = sub[q];
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    int count = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = grid.find(key(p, dx, dy, dz));
          if (it == grid.end()) continue;
          for (int i : it->second) {
            const Eigen::Vector3d d = all[static_cast<std::size_t>(i)] - p;
            if (d.squaredNorm() > r2) continue;
            sum += d;
            outer += d * d.transpose();
            ++count;
          }
        }
    if (count < 5) {
      thin.push_back(static_cast<int>(q));
      continue;
    }
    const Eigen::Vector3d mean = sum / count;
    const Eigen::Matrix3d cov = outer / count - mean * mean.transpose();
    const double sigma2 = std::sqrt(
        std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov, Eigen::EigenvaluesOnly)
                          .eigenvalues()(1)));
    if (sigma2 < max_sigma_m) thin.push_back(static_cast<int>(q));
  }
  return thin;
}

struct CircleModel {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double radius = 0.0;
  int inliers = 0;
  int in_hole = 0;
  int in_shell = 0;
  double score = -1e300;
};

/// Support of a circle hypothesis. The ring is a thin band in free space, so the score
/// combines three kinds of evidence:
///  - inliers within `threshold`, binned by angle around the circle (36 bins of 10°), each bin
///    counting at most twice: sparse returns spread around the ring (inlier count and arc
///    coverage) outweigh a dense patch that a circle grazes;
///  - points inside the hole (in the plane, |axial| < 0.1 m, ρ < 0.6 r) count against it;
///  - points in the shell around the band (1.5–3 thresholds from the circle) count against it:
///    a circle drawn across a surface (chassis, crate, wall) has neighbours there, a ring has
///    none but its mast.
void count_support(const Points& pts, CircleModel& m, const RingDetectorConfig& c) {
  const double t = c.ransac_threshold_m;
  const double r_hole = 0.6 * m.radius;
  const double reach2 = std::pow(m.radius + 3.0 * t, 2);
  Eigen::Vector3d u, v;
  tangent_basis(m.normal, u, v);
  std::array<int, 36> bins{};
  m.inliers = 0;
  m.in_hole = 0;
  m.in_shell = 0;
  for (const Eigen::Vector3d& p : pts) {
    const Eigen::Vector3d d = p - m.center;
    const double d2 = d.squaredNorm();
    if (d2 > reach2) continue;
    const double a = d.dot(m.normal);
    const double rho = std::sqrt(std::max(0.0, d2 - a * a));
    const double e2 = a * a + (rho - m.radius) * (rho - m.radius);
    if (e2 <= t * t) {
      ++m.inliers;
      const int b = std::clamp(
          static_cast<int>((std::atan2(d.dot(v), d.dot(u)) + M_PI) / (2.0 * M_PI) * 36.0), 0, 35);
      ++bins[static_cast<std::size_t>(b)];
    } else if (e2 > 2.25 * t * t && e2 <= 9.0 * t * t) {
      ++m.in_shell;
    } else if (std::abs(a) < 0.1 && rho < r_hole) {
      ++m.in_hole;
    }
  }
  double s = 0.0;
  for (int b : bins) s += std::min(b, 2);
  m.score = s - c.hole_weight * m.in_hole - c.shell_weight * m.in_shell;
}

/// Two-point hypotheses for an upright ring (horizontal axis) of the known radius r: the
/// axis is ẑ × (p2 − p1), and the centre lies in the ring's plane on the chord's bisector,
/// √(r² − (d/2)²) from its midpoint, on either side. A 2-point sample is all-inlier with
/// probability w² instead of w³ (w: the ring's share of the cluster), which decides whether a
/// ring in a cluster dominated by its chassis and nearby crates is sampled at all.
int upright_circles(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2, double r,
                    std::array<CircleModel, 2>& out) {
  const Eigen::Vector3d delta = p2 - p1;
  const double d = delta.norm();
  if (d >= 2.0 * r || d < 1e-6) return 0;
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ().cross(delta);
  if (n.norm() < 0.05 * d) return 0;  // a (nearly) vertical chord leaves the axis undetermined
  n.normalize();
  const Eigen::Vector3d m = n.cross(delta / d);
  const double h = std::sqrt(r * r - 0.25 * d * d);
  const Eigen::Vector3d mid = 0.5 * (p1 + p2);
  for (int s = 0; s < 2; ++s) {
    out[static_cast<std::size_t>(s)].center = mid + (s == 0 ? h : -h) * m;
    out[static_cast<std::size_t>(s)].normal = n;
    out[static_cast<std::size_t>(s)].radius = r;
  }
  return 2;
}

/// Margin of the centre-height band applied to RANSAC hypotheses before refinement [m].
constexpr double kHeightSlackM = 0.1;

/// RANSAC over minimal samples whose points are at most a diameter apart: 3-point circles
/// (any orientation within the tilt limit, radius within the tolerance) alternating, when the
/// tilt limit allows upright rings, with 2-point upright circles of the known radius. The
/// refinement afterwards frees the orientation. Adaptive iteration count for 99 % confidence
/// of the 2-point (else 3-point) sampler.
CircleModel ransac_circle(const Points& pts, const std::vector<int>& thin,
                          const RingDetectorConfig& c, std::mt19937& rng,
                          std::vector<CircleModel>* top = nullptr, std::size_t top_count = 1) {
  CircleModel best;
  if (top) top->clear();
  // The best distinct hypotheses (centres a radius apart), best first: the ring's cluster
  // also holds its mast, chassis and the walls it passes, and the best-scored circle is not
  // always the ring; the acceptance tests after the refinement decide among them.
  const auto keep = [&](const CircleModel& m) {
    if (!top) return;
    for (CircleModel& t : *top) {
      if ((t.center - m.center).squaredNorm() < c.ring_radius_m * c.ring_radius_m) {
        if (m.score > t.score) t = m;
        std::sort(top->begin(), top->end(),
                  [](const CircleModel& a, const CircleModel& b) { return a.score > b.score; });
        return;
      }
    }
    top->push_back(m);
    std::sort(top->begin(), top->end(),
              [](const CircleModel& a, const CircleModel& b) { return a.score > b.score; });
    if (top->size() > top_count) top->pop_back();
  };
  const int n = static_cast<int>(pts.size());
  if (n < 3) return best;
  const double r_min = c.ring_radius_m - c.radius_tolerance_m,
               r_max = c.ring_radius_m + c.radius_tolerance_m;
  const double max_nz = std::sin(c.max_normal_tilt_deg * M_PI / 180.0) + 1e-9;
  const bool upright = c.max_normal_tilt_deg < 89.0;
  const double max_d = 2.0 * (c.ring_radius_m + c.ransac_threshold_m);
  int needed = c.ransac_iterations;
  std::array<CircleModel, 2> models;
  for (int it = 0; it < needed; ++it) {
    int i = 0, j = 0, k = 0;
    // Three of four samples are drawn from the points off surfaces (guided sampling), one from all.
    const bool guided = it % 4 != 3 && thin.size() >= 3;
    if (!sample_triple(pts, c.min_sample_spacing_m, max_d, rng, i, j, k,
                       guided ? &thin : nullptr)) {
      if (guided) continue;
      break;
    }
    int count = 0;
    if (upright && it % 2 == 0) {
      count = upright_circles(pts[static_cast<std::size_t>(i)], pts[static_cast<std::size_t>(j)],
                              c.ring_radius_m, models);
    } else if (circle_through(pts[static_cast<std::size_t>(i)], pts[static_cast<std::size_t>(j)],
                              pts[static_cast<std::size_t>(k)], models[0].center, models[0].normal,
                              models[0].radius) &&
               models[0].radius >= r_min && models[0].radius <= r_max &&
               std::abs(models[0].normal.z()) <= max_nz) {
      models[0].radius = c.ring_radius_m;  // score the known ring, not the noisy circumcircle
      count = 1;
    }
    for (int h = 0; h < count; ++h) {
      CircleModel& m = models[static_cast<std::size_t>(h)];
      // The ring rides at a known height: circles centred off the band (with a margin for the
      // refinement to move them) are not worth scoring, and would crowd out the ring's own
      // hypotheses in a cluster shared with walls, pilasters and its chassis.
      if (m.center.z() < c.center_z_min_m - kHeightSlackM ||
          m.center.z() > c.center_z_max_m + kHeightSlackM)
        continue;
      count_support(pts, m, c);
      if (m.inliers >= 3) keep(m);
      if (m.score <= best.score) continue;
      best = m;
      const double w = std::min(
          1.0, std::max(1.0, static_cast<double>(best.inliers - best.in_hole - best.in_shell)) /
                   std::max<double>(3.0, static_cast<double>(thin.size())));
      const double p_good = upright ? 0.5 * w * w : w * w * w;
      const double denom = std::log(std::max(1e-12, 1.0 - p_good));
      needed = std::min(c.ransac_iterations,
                        std::max(50, static_cast<int>(std::ceil(std::log(0.01) / denom))));
    }
  }
  return best;
}

/// Why a candidate cluster was not accepted (for the result's message).
enum Reject {
  kTilt,
  kTooFewInliers,
  kLowRatio,
  kRadius,
  kRms,
  kCoverage,
  kSpread,
  kHole,
  kShell,
  kOutOfRange,
  kFewForRange,
  kHoleNotFree,
  kSeeThrough,
  kArcGap,
  kHeight,
  kOnSurface,
  kPlanar,
  kRejectCount
};
const char* reject_name(int r) {
  switch (r) {
    case kTilt:
      return "axis tilted";
    case kTooFewInliers:
      return "too few inliers";
    case kLowRatio:
      return "low inlier share";
    case kRadius:
      return "radius off";
    case kRms:
      return "large residual";
    case kCoverage:
      return "short arc";
    case kSpread:
      return "narrow spread";
    case kHole:
      return "filled hole";
    case kShell:
      return "surface around the band";
    case kOutOfRange:
      return "beyond the usable range";
    case kFewForRange:
      return "fewer returns than the sensor model needs";
    case kHoleNotFree:
      return "surface in or just behind the hole";
    case kSeeThrough:
      return "rays pass where the band should be";
    case kArcGap:
      return "one contiguous arc";
    case kHeight:
      return "centre off the height band";
    case kOnSurface:
      return "centre on a mapped surface";
    case kPlanar:
      return "circle on a larger surface";
    default:
      return "other";
  }
}

}  // namespace

std::vector<std::vector<int>> euclidean_clusters(const std::vector<Eigen::Vector3d>& points,
                                                 double tolerance_m, int min_points,
                                                 int max_points) {
  EAROL_CHECK(tolerance_m > 0.0,
              "euclidean_clusters: tolerance must be positive, got " << tolerance_m);
  const int n = static_cast<int>(points.size());
  std::vector<std::vector<int>> out;
  if (n == 0) return out;
  const double edge = tolerance_m / std::sqrt(3.0);
  const double tol2 = tolerance_m * tolerance_m;
  auto key_of = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<std::uint64_t>((x & 0x1fffff) | ((y & 0x1fffff) << 21) |
                                      ((z & 0x1fffff) << 42));
  };
  std::vector<Eigen::Matrix<std::int64_t, 3, 1>> cell_of(static_cast<std::size_t>(n));
  std::vector<std::pair<std::uint64_t, int>> keyed(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d q = points[static_cast<std::size_t>(i)] / edge;
    cell_of[static_cast<std::size_t>(i)] = {static_cast<std::int64_t>(std::floor(q.x())),
                                            static_cast<std::int64_t>(std::floor(q.y())),
                                            static_cast<std::int64_t>(std::floor(q.z()))};
    const auto& c = cell_of[static_cast<std::size_t>(i)];
    keyed[static_cast<std::size_t>(i)] = {key_of(c.x(), c.y(), c.z()), i};
  }
  std::sort(keyed.begin(), keyed.end());
  // Cells: ranges [begin, end) in `keyed`.
  std::vector<int> cell_begin;
  std::unordered_map<std::uint64_t, int> cell_index;
  cell_index.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    if (i == 0 ||
        keyed[static_cast<std::size_t>(i)].first != keyed[static_cast<std::size_t>(i - 1)].first) {
      cell_index.emplace(keyed[static_cast<std::size_t>(i)].first,
                         static_cast<int>(cell_begin.size()));
      cell_begin.push_back(i);
    }
  const int cells = static_cast<int>(cell_begin.size());
  cell_begin.push_back(n);
  std::vector<int> parent(static_cast<std::size_t>(cells));
  for (int c = 0; c < cells; ++c) parent[static_cast<std::size_t>(c)] = c;
  auto find = [&](int a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
      parent[static_cast<std::size_t>(a)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
      a = parent[static_cast<std::size_t>(a)];
    }
    return a;
  };
  for (int c = 0; c < cells; ++c) {
    const auto& base = cell_of[static_cast<std::size_t>(
        keyed[static_cast<std::size_t>(cell_begin[static_cast<std::size_t>(c)])].second)];
    for (int dz = -2; dz <= 2; ++dz)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          // Only cells whose boxes can hold points within the tolerance.
          const int gx = std::max(0, std::abs(dx) - 1), gy = std::max(0, std::abs(dy) - 1),
                    gz = std::max(0, std::abs(dz) - 1);
          if (gx * gx + gy * gy + gz * gz >= 3) continue;
          const auto it = cell_index.find(key_of(base.x() + dx, base.y() + dy, base.z() + dz));
          if (it == cell_index.end() || it->second <= c) continue;  // each pair once
          const int d = it->second;
          if (find(c) == find(d)) continue;
          bool linked = false;
          for (int i = cell_begin[static_cast<std::size_t>(c)];
               i < cell_begin[static_cast<std::size_t>(c) + 1] && !linked; ++i)
            for (int j = cell_begin[static_cast<std::size_t>(d)];
                 j < cell_begin[static_cast<std::size_t>(d) + 1]; ++j)
              if ((points[static_cast<std::size_t>(keyed[static_cast<std::size_t>(i)].second)] -
                   points[static_cast<std::size_t>(keyed[static_cast<std::size_t>(j)].second)])
                      .squaredNorm() <= tol2) {
                linked = true;
                break;
              }
          if (linked) parent[static_cast<std::size_t>(find(c))] = find(d);
        }
  }
  std::unordered_map<int, std::vector<int>> groups;
  for (int c = 0; c < cells; ++c) {
    std::vector<int>& g = groups[find(c)];
    for (int i = cell_begin[static_cast<std::size_t>(c)];
         i < cell_begin[static_cast<std::size_t>(c) + 1]; ++i)
      g.push_back(keyed[static_cast<std::size_t>(i)].second);
  }
  for (auto& [root, g] : groups) {
    (void)root;
    if (static_cast<int>(g.size()) < min_points || static_cast<int>(g.size()) > max_points)
      continue;
    std::sort(g.begin(), g.end());
    out.push_back(std::move(g));
  }
  std::sort(out.begin(), out.end(), [](const std::vector<int>& a, const std::vector<int>& b) {
    return a.front() < b.front();
  });
  return out;
}

double point_to_circle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& center,
                                const Eigen::Vector3d& normal, double radius) {
  const Eigen::Vector3d d = p - center;
  const double a = d.dot(normal);
  const double rho = (d - a * normal).norm();
  return std::hypot(a, rho - radius);
}

double refine_circle(const std::vector<Eigen::Vector3d>& points, Eigen::Vector3d& center,
                     Eigen::Vector3d& normal, double& radius, int iterations, bool fix_radius) {
  EAROL_CHECK(points.size() >= 3, "refine_circle needs at least 3 points, got " << points.size());
  normal.normalize();
  auto cost = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& n, double r) {
    double s = 0.0;
    for (const Eigen::Vector3d& p : points) s += std::pow(point_to_circle_distance(p, c, n, r), 2);
    return s;
  };
  double current = cost(center, normal, radius);
  double lambda = 1e-4;
  // Parameters: δc (3), δn in the tangent plane (2), δr (1). Residuals per point: the axial
  // offset a = dᵀn and the radial offset ρ − r, whose squares sum to the squared distance.
  for (int it = 0; it < iterations; ++it) {
    Eigen::Vector3d u, v;
    tangent_basis(normal, u, v);
    Eigen::Matrix<double, 3, 2> B;
    B << u, v;
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    for (const Eigen::Vector3d& p : points) {
      const Eigen::Vector3d d = p - center;
      const double a = d.dot(normal);
      const Eigen::Vector3d q = d - a * normal;
      const double rho = q.norm();
      if (rho < 1e-9) continue;
      const Eigen::Vector3d qh = q / rho;
      Eigen::Matrix<double, 1, 6> Ja, Jr;
      Ja << -normal.transpose(), d.transpose() * B, 0.0;     // ∂a/∂(c, δn, r)
      Jr << -qh.transpose(), -a * qh.transpose() * B, -1.0;  // ∂(ρ − r)/∂(c, δn, r)
      H += Ja.transpose() * Ja + Jr.transpose() * Jr;
      g += Ja.transpose() * a + Jr.transpose() * (rho - radius);
    }
    if (fix_radius) {  // known ring: 5 parameters
      H.row(5).setZero();
      H.col(5).setZero();
      H(5, 5) = 1.0;
      g(5) = 0.0;
    }
    bool improved = false;
    for (int tries = 0; tries < 6 && !improved; ++tries) {
      Eigen::Matrix<double, 6, 6> Hd = H;
      Hd.diagonal() += lambda * (H.diagonal().array() + 1e-9).matrix();
      const Eigen::Matrix<double, 6, 1> step = -Hd.ldlt().solve(g);
      if (!step.allFinite()) break;
      const Eigen::Vector3d c_new = center + step.head<3>();
      const Eigen::Vector3d n_new = (normal + B * step.segment<2>(3)).normalized();
      const double r_new = radius + step(5);
      const double c2 = cost(c_new, n_new, r_new);
      if (c2 <= current) {
        center = c_new;
        normal = n_new;
        radius = r_new;
        improved = current - c2 > 1e-14 * (1.0 + current);
        current = c2;
        lambda = std::max(1e-8, lambda * 0.3);
        if (!improved) return std::sqrt(current / points.size());
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
  }
  return std::sqrt(current / static_cast<double>(points.size()));
}

namespace {

/// Expected returns of the configured ring in one frame of the configured sensor: shots per
/// steradian × the ring's solid angle (projected area / range²).
double predicted_ring_returns(const RingDetectorConfig& c, double range_m, double aspect_rad) {
  const double outer = c.ring_radius_m + 0.5 * c.ring_thickness_m;
  const double inner = c.ring_radius_m - 0.5 * c.ring_thickness_m;
  // Closer than the range at which the ring spans half the elevation band, the band cuts it
  // off (and the far-field solid angle breaks down): the count stops growing there.
  const double r = std::max(range_m, c.sensor.full_view_range_m(outer));
  // Perspective: the rays to the rim are tilted by up to atan(r_in / range) from the line of
  // sight, so even face-on they see a strip of the band's inner surface; the orthographic
  // area at the root-sum-square aspect accounts for it (+25 % face-on at 3 m, 4 % at 7 m).
  const double aspect = std::hypot(aspect_rad, std::atan(inner / r));
  return c.sensor.shots_per_steradian() * ring_projected_area(outer, inner, c.ring_band_m, aspect) /
         (r * r);
}

/// Free space through the hole. A ray that crosses the ring's plane inside the hole must
/// return from well behind the plane (or not at all); a return on the plane or within
/// hole_behind_m behind it or hole_front_m in front of it is a surface the "circle" is drawn
/// on: the MID360's scan curves on a wall, a crate face, a pilaster, a tree crown bulging
/// towards the sensor; so is any return inside the hole's slab. The ring's own returns (within
/// two thresholds of the circle) are not counted; returns farther in front of the plane are
/// occluders and say nothing about the hole.
void count_hole_rays(const Points& scene, const Eigen::Vector3d& origin, const Eigen::Vector3d& center,
                     const Eigen::Vector3d& normal, double radius, const RingDetectorConfig& c,
                     int& free_rays, int& blocked_rays, std::array<bool, 36>& see_through) {
  free_rays = 0;
  blocked_rays = 0;
  see_through.fill(false);
  Eigen::Vector3d bu, bv;
  tangent_basis(normal, bu, bv);
  const double band_half = 0.5 * c.ring_thickness_m + 0.02;
  // A ray that crosses the plane on the band's footprint and returns from well behind it
  // passed where the band should be: that part of the circle is not there.
  const auto crossing = [&](const Eigen::Vector3d& q, double behind) {
    const double rho_q = q.norm();
    if (behind > c.hole_behind_m && std::abs(rho_q - radius) < band_half) {
      const int b = std::clamp(
          static_cast<int>((std::atan2(q.dot(bv), q.dot(bu)) + M_PI) / (2.0 * M_PI) * 36.0), 0, 35);
      see_through[static_cast<std::size_t>(b)] = true;
    }
  };
  const double h0 = (center - origin).dot(normal);  // signed distance of the plane from the origin
  const double hole2 = std::pow(c.hole_ray_radius_factor * radius, 2);
  const double band2 = std::pow(2.0 * c.ransac_threshold_m, 2);
  const double reach2 = std::pow(radius + std::max(c.hole_front_m, c.hole_behind_m), 2);
  for (const Eigen::Vector3d& p : scene) {
    const Eigen::Vector3d d = p - center;
    if (d.squaredNorm() > reach2) {
      // Far from the ring: only a ray through the hole to a far return matters (free).
      const Eigen::Vector3d v = p - origin;
      const double dn = v.dot(normal);
      if (std::abs(dn) < 1e-9) continue;
      const double s = h0 / dn;
      if (s <= 0.0 || s >= 1.0) continue;
      const Eigen::Vector3d q = origin + s * v - center;
      const double behind = (1.0 - s) * v.norm();
      if (q.squaredNorm() <= hole2 && behind > c.hole_behind_m) ++free_rays;
      crossing(q, behind);
      continue;
    }
    const double a = d.dot(normal);
    const double rho = std::sqrt(std::max(0.0, d.squaredNorm() - a * a));
    if (a * a + (rho - radius) * (rho - radius) < band2) continue;  // the ring itself
    // A return inside the hole's slab (a surface crossing the hole, e.g. a wall seen edge-on
    // through a "ring" drawn around its end) blocks it whatever ray brought it.
    const double toward_sensor = a * (h0 < 0.0 ? 1.0 : -1.0);  // > 0: in front of the plane
    if (rho * rho <= hole2 && toward_sensor < c.hole_front_m && toward_sensor > -c.hole_behind_m) {
      ++blocked_rays;
      continue;
    }
    const Eigen::Vector3d v = p - origin;
    const double dn = v.dot(normal);
    if (std::abs(dn) < 1e-9) continue;
    const double s = h0 / dn;  // the ray origin + s·v meets the plane
    if (s <= 0.0) continue;
    const Eigen::Vector3d q = origin + s * v - center;
    const double behind = (1.0 - s) * v.norm();  // along the ray, past the plane [m]
    crossing(q, behind);
    if (q.squaredNorm() > hole2) continue;
    if (behind > c.hole_behind_m)
      ++free_rays;
    else if (behind > -c.hole_front_m)
      ++blocked_rays;
  }
}

/// Returns of `scene` in the circle's plane (|axial| ≤ plane_threshold_m) between the band's
/// shell (3 inlier thresholds past the radius) and plane_reach_m past it, outside the 120°
/// sector below the centre. A circle drawn on a wall or container side has the surface's
/// scan curves continuing there; a ring stands in free space, its mast and vehicle below it.
int count_plane_points(const Points& scene, const Eigen::Vector3d& center,
                       const Eigen::Vector3d& normal, double radius, const RingDetectorConfig& c) {
  const double inner = radius + 3.0 * c.ransac_threshold_m, outer = radius + c.plane_reach_m;
  const double outer2 = outer * outer, inner2 = inner * inner;
  // In-plane downward direction (the normal's horizontal part is the axis of an upright ring).
  const Eigen::Vector3d down_in_plane = -Eigen::Vector3d::UnitZ() + normal.z() * normal;
  const double down_norm = down_in_plane.norm();
  int count = 0;
  for (const Eigen::Vector3d& p : scene) {
    const Eigen::Vector3d d = p - center;
    const double d2 = d.squaredNorm();
    if (d2 > outer2 + c.plane_threshold_m * c.plane_threshold_m) continue;
    const double a = d.dot(normal);
    if (std::abs(a) > c.plane_threshold_m) continue;
    const double rho2 = d2 - a * a;
    if (rho2 < inner2 || rho2 > outer2) continue;
    if (down_norm > 1e-6 && d.dot(down_in_plane) > 0.5 * std::sqrt(rho2) * down_norm) continue;
    ++count;
  }
  return count;
}

/// Steps 6–7 from one circle hypothesis: the ring, or the reason it is not one.
std::optional<RingDetection> fit_ring_from(const CircleModel& model, const Points& pts,
                                           const Points& scene,
                                           const Eigen::Vector3d& sensor_origin_world,
                                           const RingDetectorConfig& c, double usable_range_m,
                                           const DistanceField* map,
                                           const std::vector<DetectionPrior>& priors,
                                           int& reason) {
  reason = kTooFewInliers;
  if (model.inliers < 3) return std::nullopt;
  // Track-before-detect: inside a prior's gate the amount of band seen may be smaller (the
  // gated_* bar); `full_bar` records whether the detection also meets the ordinary one.
  const auto in_gate = [&](const Eigen::Vector3d& p, double slack_m, double min_speed_mps = 0.0) {
    for (const DetectionPrior& g : priors)
      if (g.speed_mps >= min_speed_mps &&
          (p - g.center_world).squaredNorm() <= std::pow(g.radius_m + slack_m, 2))
        return true;
    return false;
  };
  const int min_inliers_here =
      in_gate(model.center, c.ring_radius_m) ? std::min(c.gated_min_inliers, c.min_inliers)
                                             : c.min_inliers;
  bool full_bar = true;
  Eigen::Vector3d center = model.center, normal = model.normal;
  double radius = c.ring_radius_m;
  auto select = [&](Points& out) {
    out.clear();
    for (const Eigen::Vector3d& p : pts)
      if (point_to_circle_distance(p, center, normal, radius) <= c.ransac_threshold_m)
        out.push_back(p);
  };
  // The ring's radius is known: refine centre and normal with it fixed (robust with the few
  // returns of a far ring); re-select the inliers and refine once more.
  Points inliers;
  for (int round = 0; round < 2; ++round) {
    select(inliers);
    if (static_cast<int>(inliers.size()) < min_inliers_here) return std::nullopt;
    refine_circle(inliers, center, normal, radius, 10, true);
  }
  select(inliers);
  // The gate is judged on the refined centre (the band correction below moves it by a few cm).
  const bool gated = in_gate(center, 0.5 * c.ring_band_m);
  const int min_inliers = gated ? std::min(c.gated_min_inliers, c.min_inliers) : c.min_inliers;
  if (static_cast<int>(inliers.size()) < min_inliers) return std::nullopt;
  full_bar = full_bar && static_cast<int>(inliers.size()) >= c.min_inliers;
  reason = kTilt;
  if (std::abs(normal.z()) > std::sin(c.max_normal_tilt_deg * M_PI / 180.0) + 1e-9)
    return std::nullopt;
  const double n_in = static_cast<double>(inliers.size());
  reason = kLowRatio;
  if (n_in / static_cast<double>(pts.size()) < c.min_inlier_ratio) return std::nullopt;

  // Measured radius: mean in-plane distance of the inliers.
  double rho_sum = 0.0, ss = 0.0;
  for (const Eigen::Vector3d& p : inliers) {
    const Eigen::Vector3d d = p - center;
    rho_sum += (d - d.dot(normal) * normal).norm();
    ss += std::pow(point_to_circle_distance(p, center, normal, radius), 2);
  }
  const double measured_radius = rho_sum / n_in;
  reason = kRadius;
  if (std::abs(measured_radius - c.ring_radius_m) > c.radius_tolerance_m) return std::nullopt;
  const double rms = std::sqrt(ss / n_in);
  reason = kRms;
  if (rms > c.max_rms_m) return std::nullopt;

  // Angular coverage of the inliers around the circle (36 bins of 10°) and the smaller
  // standard deviation of their in-plane coordinates (a full circle: r/√2): the inliers must
  // span the circle, not one short arc (which any curved or straight edge matches).
  Eigen::Vector3d u, v;
  tangent_basis(normal, u, v);
  std::array<bool, 36> bins{};
  Eigen::Vector2d mean2 = Eigen::Vector2d::Zero();
  for (const Eigen::Vector3d& p : inliers) {
    const Eigen::Vector2d q((p - center).dot(u), (p - center).dot(v));
    const int b = std::clamp(
        static_cast<int>((std::atan2(q.y(), q.x()) + M_PI) / (2.0 * M_PI) * 36.0), 0, 35);
    bins[static_cast<std::size_t>(b)] = true;
    mean2 += q;
  }
  mean2 /= n_in;
  const double coverage = static_cast<double>(std::count(bins.begin(), bins.end(), true)) / 36.0;
  reason = kCoverage;
  if (coverage < c.min_arc_coverage) return std::nullopt;
  Eigen::Matrix2d cov2 = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector3d& p : inliers) {
    const Eigen::Vector2d q = Eigen::Vector2d((p - center).dot(u), (p - center).dot(v)) - mean2;
    cov2 += q * q.transpose();
  }
  cov2 /= n_in;
  const double spread = std::sqrt(
      std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov2).eigenvalues()(0)));
  reason = kSpread;
  if (spread < (gated ? std::min(c.gated_min_inplane_spread_m, c.min_inplane_spread_m)
                      : c.min_inplane_spread_m))
    return std::nullopt;
  full_bar = full_bar && spread >= c.min_inplane_spread_m;
  // A ring is a thin band in free space: a planar patch (wall, container side, chassis face)
  // holds a circle of inliers too, but also returns inside it and around the band.
  CircleModel fit;
  fit.center = center;
  fit.normal = normal;
  fit.radius = radius;
  count_support(pts, fit, c);
  reason = kHole;
  if (fit.in_hole > c.max_hole_fraction * n_in) return std::nullopt;
  reason = kShell;
  if (fit.in_shell > c.max_shell_fraction * n_in) return std::nullopt;

  // Orient the normal towards the sensor, then correct the axial position: the surface seen
  // first lies ring_band_m/2 in front of the ring's mid-plane (face-on, only the front face
  // returns), so place the centre half a band behind the nearest inliers.
  if (normal.dot(sensor_origin_world - center) < 0.0) normal = -normal;
  if (c.ring_band_m > 0.0) {
    std::vector<double> axial;
    axial.reserve(inliers.size());
    for (const Eigen::Vector3d& p : inliers) axial.push_back((p - center).dot(normal));
    const std::size_t k = static_cast<std::size_t>(0.9 * static_cast<double>(axial.size() - 1));
    std::nth_element(axial.begin(), axial.begin() + static_cast<std::ptrdiff_t>(k), axial.end());
    center += normal * (axial[k] - 0.5 * c.ring_band_m);
  }

  // Where the target can be: its centre height, and a hollow centre on the map. Checked per
  // hypothesis, so that a circle drawn on a pilaster or the chassis next to the ring does not
  // hide the ring's own (next-best) hypothesis.
  reason = kHeight;
  if (center.z() < c.center_z_min_m || center.z() > c.center_z_max_m) return std::nullopt;

  // The sensor model: at this range and aspect the band gives about `predicted` returns in a
  // frame; clutter at the MID360's sparse density matches a 1 m circle with 6 returns as
  // easily as the ring does, so require a share of what the ring would give and a share of
  // the arc those returns would cover. (No upper bound: the ring's cluster holds its mast and
  // chassis, whose returns near the circle cost 5 % recall in the maze and removed no clutter.)
  const Eigen::Vector3d los = center - sensor_origin_world;
  const double range = los.norm();
  reason = kOutOfRange;
  if (range > usable_range_m) return std::nullopt;
  const double aspect = std::acos(std::min(1.0, std::abs(los.dot(normal)) / std::max(range, 1e-9)));
  // Returns above points_z_max_m were removed by the caller (a crop): only the share of the
  // circle below it can return. The circle's height is z_c + r·A·cos(θ − θ₀), A = |n × ẑ|.
  double visible = 1.0;
  if (std::isfinite(c.points_z_max_m)) {
    const double amplitude = radius * std::sqrt(std::max(0.0, 1.0 - normal.z() * normal.z()));
    visible = amplitude < 1e-9
                  ? (center.z() <= c.points_z_max_m ? 1.0 : 0.0)
                  : 1.0 - std::acos(std::clamp((c.points_z_max_m - center.z()) / amplitude, -1.0, 1.0)) / M_PI;
  }
  const double predicted = visible * predicted_ring_returns(c, range, aspect);
  // The band's returns spread over its width and thickness plus the range noise along
  // oblique rays, beyond the inlier threshold: the model's count is compared with the returns
  // within two thresholds of the circle (what the band can return from).
  int support = 0;
  for (const Eigen::Vector3d& p : pts)
    support += point_to_circle_distance(p, center, normal, radius) <= 2.0 * c.ransac_threshold_m;
  reason = kFewForRange;
  const auto enough_returns = [&](int at_least, double share) {
    return support >= std::max<double>(at_least, std::ceil(share * predicted));
  };
  if (!enough_returns(min_inliers, gated ? std::min(c.gated_return_share, c.min_return_share)
                                         : c.min_return_share))
    return std::nullopt;
  full_bar = full_bar && enough_returns(c.min_inliers, c.min_return_share);

  reason = kCoverage;
  const double expected_coverage = 1.0 - std::pow(35.0 / 36.0, std::min(predicted, 1000.0));
  if (coverage <
      (gated ? std::min(c.gated_arc_share, c.min_arc_share) : c.min_arc_share) * expected_coverage)
    return std::nullopt;
  full_bar = full_bar && coverage >= c.min_arc_share * expected_coverage;
  int free_rays = 0, blocked_rays = 0;
  std::array<bool, 36> see_through{};
  count_hole_rays(scene, sensor_origin_world, center, normal, radius, c, free_rays, blocked_rays,
                  see_through);
  reason = kHoleNotFree;
  if (blocked_rays >= 2 && blocked_rays > c.max_blocked_share * (free_rays + blocked_rays))
    return std::nullopt;
  // The map's memory of the centre: a surface there is a wall or crate the circle is drawn on,
  // unless this frame's own rays pass through the hole (the test above bounds the share that
  // ends near its plane) and cross the plane steeply enough to tell. The map
  // remembers what a moving ring left behind (its band swept through the place where its
  // centre is now), the rays see the place as it is.
  const bool hole_seen_free = c.hole_free_rays_override > 0 &&
                              aspect <= c.hole_override_max_aspect_deg * M_PI / 180.0 &&
                              free_rays >= c.hole_free_rays_override;
  const bool on_surface = map != nullptr && c.min_hole_clearance_m > 0.0 &&
                          map->contains(center) && map->distance(center) < c.min_hole_clearance_m;
  const bool moving_gate = in_gate(center, 0.0, c.gated_map_min_speed_mps);
  reason = kOnSurface;
  if (on_surface && !hole_seen_free && !moving_gate) return std::nullopt;
  full_bar = full_bar && (!on_surface || hole_seen_free);
  // The visible arc: bins with returns on the circle against bins that rays crossed on the
  // band's footprint to return from behind it (a circle fitted to a trunk, a wall's end or a
  // crate edge continues into free space there; a ring's band stops those rays).
  std::array<bool, 36> inlier_bins{};
  Eigen::Vector3d bu, bv;
  tangent_basis(normal, bu, bv);  // the basis count_hole_rays bins with
  for (const Eigen::Vector3d& p : inliers) {
    const Eigen::Vector3d d = p - center;
    const int b = std::clamp(
        static_cast<int>((std::atan2(d.dot(bv), d.dot(bu)) + M_PI) / (2.0 * M_PI) * 36.0), 0, 35);
    inlier_bins[static_cast<std::size_t>(b)] = true;
  }
  int seen_bins = 0, through_bins = 0;
  for (std::size_t b = 0; b < 36; ++b) {
    seen_bins += inlier_bins[b];
    through_bins += see_through[b] && !inlier_bins[b];
  }
  // Largest run of empty bins around the circle: the MID360's strokes cross a ring at several
  // places; one contiguous arc is what a trunk, a pole or a wall's end gives.
  int gap = 0, run = 0;
  for (int k = 0; k < 72; ++k) {
    run = inlier_bins[static_cast<std::size_t>(k % 36)] ? 0 : run + 1;
    gap = std::max(gap, std::min(run, 36));
  }
  reason = kArcGap;
  const double gap_allowance = 360.0 * (1.0 - visible);
  if (gap * 10.0 >
      (gated ? std::max(c.gated_max_arc_gap_deg, c.max_arc_gap_deg) : c.max_arc_gap_deg) +
          gap_allowance)
    return std::nullopt;
  full_bar = full_bar && gap * 10.0 <= c.max_arc_gap_deg + gap_allowance;
  reason = kSeeThrough;
  if (through_bins > c.max_see_through_ratio * seen_bins) return std::nullopt;
  const int plane_points = count_plane_points(scene, center, normal, radius, c);
  reason = kPlanar;
  if (plane_points > c.max_plane_point_ratio * n_in) return std::nullopt;

  RingDetection det;
  det.center_world = center;
  det.normal_world = normal;
  det.radius_m = measured_radius;
  det.inliers = static_cast<int>(inliers.size());
  det.cluster_points = static_cast<int>(pts.size());
  det.rms_m = rms;
  det.arc_coverage = coverage;
  det.score = n_in * coverage;
  det.hole_points = fit.in_hole;
  det.shell_points = fit.in_shell;
  det.range_m = range;
  det.aspect_rad = aspect;
  det.predicted_returns = predicted;
  det.hole_free_returns = free_rays;
  det.hole_blocked_returns = blocked_rays;
  det.see_through_bins = through_bins;
  det.max_arc_gap_deg = 10.0 * gap;
  det.gated = !full_bar;
  det.plane_points = plane_points;
  return det;
}

/// The bounding box and size of cluster `idx` of `cloud`, with what became of it.
RingCandidateReport candidate_report(const Points& cloud, const std::vector<int>& idx,
                                     const char* outcome) {
  RingCandidateReport r;
  r.min_world = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  r.max_world = -r.min_world;
  for (int i : idx) {
    r.min_world = r.min_world.cwiseMin(cloud[static_cast<std::size_t>(i)]);
    r.max_world = r.max_world.cwiseMax(cloud[static_cast<std::size_t>(i)]);
  }
  r.points = static_cast<int>(idx.size());
  r.outcome = outcome;
  return r;
}

/// Steps 5–7 on one candidate cluster: the best of the top hypotheses that passes, or the
/// reason the best one failed.
std::optional<RingDetection> fit_ring(const Points& pts, const Points& scene,
                                      const Eigen::Vector3d& sensor_origin_world,
                                      const RingDetectorConfig& c, double usable_range_m,
                                      const DistanceField* map,
                                      const std::vector<DetectionPrior>& priors, bool near_prior,
                                      std::mt19937& rng, int& reason) {
  const Points sub = voxel_downsample(pts, c.ransac_voxel_m);
  std::vector<CircleModel> top;
  // Near a prior the best-scored circle of the cluster is often its chassis or a wall; the
  // next ones get their chance at the gate.
  const int hypotheses = near_prior ? std::max(c.ransac_hypotheses, 3) : c.ransac_hypotheses;
  ransac_circle(sub, thin_points(sub, pts, 0.15, 0.035), c, rng, &top,
                static_cast<std::size_t>(hypotheses));
  // Each prior's prediction is a hypothesis of its own, tried first: the centre where the
  // track predicts it, the axis the horizontal direction the cluster's returns at a radius
  // from it are most nearly perpendicular to (an arc seen edge-on leaves RANSAC two mirror
  // circles, the prediction picks the right one).
  if (near_prior) {
    std::vector<CircleModel> seeded;
    for (const DetectionPrior& g : priors) {
      Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
      int on_circle = 0;
      for (const Eigen::Vector3d& p : sub) {
        const Eigen::Vector3d d = p - g.center_world;
        if (std::abs(d.norm() - c.ring_radius_m) > g.radius_m) continue;
        scatter += d.head<2>() * d.head<2>().transpose();
        ++on_circle;
      }
      if (on_circle < 3) continue;
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(scatter);
      CircleModel m;
      m.center = g.center_world;
      m.normal = Eigen::Vector3d(es.eigenvectors()(0, 0), es.eigenvectors()(1, 0), 0.0).normalized();
      m.radius = c.ring_radius_m;
      count_support(sub, m, c);
      if (m.inliers >= 3) seeded.push_back(m);
    }
    top.insert(top.begin(), seeded.begin(), seeded.end());
  }
  reason = kTooFewInliers;
  for (std::size_t h = 0; h < top.size(); ++h) {
    int why = kTooFewInliers;
    std::optional<RingDetection> det =
        fit_ring_from(top[h], pts, scene, sensor_origin_world, c, usable_range_m, map, priors, why);
    if (det) return det;
    if (h == 0) reason = why;
  }
  return std::nullopt;
}

}  // namespace

RingDetector::RingDetector(const RingDetectorConfig& config) : config_(config) {
  config_.validate();
  // The face-on prediction falls monotonically with range: bisect predicted(r) =
  // usable_return_factor · min_inliers, within [full-view range, max_range_m].
  const double needed = config_.usable_return_factor * config_.min_inliers;
  min_usable_range_m_ = std::min(
      config_.max_range_m,
      config_.sensor.full_view_range_m(config_.ring_radius_m + 0.5 * config_.ring_thickness_m));
  double lo = min_usable_range_m_, hi = config_.max_range_m;
  if (predicted_ring_returns(config_, hi, 0.0) >= needed) {
    usable_range_m_ = hi;
  } else {
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (predicted_ring_returns(config_, mid, 0.0) >= needed ? lo : hi) = mid;
    }
    usable_range_m_ = lo;
  }
}

double RingDetector::predicted_returns(double range_m, double aspect_rad) const {
  EAROL_CHECK(range_m > 0.0 && std::isfinite(range_m) && std::isfinite(aspect_rad),
              "RingDetector::predicted_returns: need a positive finite range and a finite aspect, "
              "got " << range_m << " m, " << aspect_rad << " rad");
  return predicted_ring_returns(config_, range_m, aspect_rad);
}

int RingDetector::required_returns(double range_m, double aspect_rad) const {
  const double predicted = predicted_returns(range_m, aspect_rad);
  return std::max(config_.min_inliers,
                  static_cast<int>(std::ceil(config_.min_return_share * predicted)));
}

RingDetectionResult RingDetector::detect(const std::vector<Eigen::Vector3d>& points_world,
                                         const Eigen::Vector3d& sensor_origin_world,
                                         const std::optional<RegionOfInterest>& roi,
                                         const DistanceField* map,
                                         const std::vector<DetectionPrior>& priors) const {
  RingDetectionResult result;
  for (const DetectionPrior& g : priors)
    if (!g.center_world.allFinite() || !(g.radius_m > 0.0) || !std::isfinite(g.radius_m)) {
      result.status = RingDetectionResult::Status::kNoRing;
      result.message = "a detection prior is not finite or has no positive radius";
      return result;
    }
  if (!sensor_origin_world.allFinite()) {
    result.status = RingDetectionResult::Status::kInvalidOrigin;
    result.message = "sensor origin is not finite";
    return result;
  }
  if (points_world.empty()) {
    result.status = RingDetectionResult::Status::kEmptyScan;
    result.message = "scan has no points";
    return result;
  }
  if (roi && (!roi->center_world.allFinite() || !(roi->radius_m > 0.0))) {
    result.status = RingDetectionResult::Status::kNoRing;
    result.message = "region of interest is not finite or has no positive radius";
    return result;
  }
  const RingDetectorConfig& c = config_;

  // 1. Crop by range: the ring's points lie within a radius of a centre inside the usable
  // range (and the tracker's region of interest). `scene` keeps every finite return for the
  // free-space test through the hole.
  Points kept, scene;
  kept.reserve(points_world.size());
  scene.reserve(points_world.size());
  const double reach = std::min(c.max_range_m, usable_range_m_ + c.ring_radius_m + c.ring_thickness_m);
  const double min_r2 = c.min_range_m * c.min_range_m, max_r2 = reach * reach;
  for (const Eigen::Vector3d& p : points_world) {
    if (!p.allFinite()) {
      ++result.points_non_finite;
      continue;
    }
    const double r2 = (p - sensor_origin_world).squaredNorm();
    if (r2 < min_r2) continue;
    scene.push_back(p);
    if (r2 > max_r2) continue;
    if (roi && (p - roi->center_world).squaredNorm() > roi->radius_m * roi->radius_m) continue;
    kept.push_back(p);
  }
  if (kept.empty()) {
    const bool none_valid = result.points_non_finite == static_cast<int>(points_world.size());
    result.status = none_valid ? RingDetectionResult::Status::kNoValidPoints
                               : RingDetectionResult::Status::kNoRing;
    result.message = none_valid ? "every point is NaN or infinite"
                                : "no point within the detection range / region of interest";
    return result;
  }

  // 2. Ground removal: points within ground_height_m of the lowest point of their 2-D cell.
  auto cell_key = [&](const Eigen::Vector3d& p) {
    const std::int64_t ix = static_cast<std::int64_t>(std::floor(p.x() / c.ground_cell_m));
    const std::int64_t iy = static_cast<std::int64_t>(std::floor(p.y() / c.ground_cell_m));
    return static_cast<std::int64_t>((std::uint64_t(ix) << 32) ^ (std::uint64_t(iy) & 0xffffffffu));
  };
  std::unordered_map<std::int64_t, double> lowest;
  lowest.reserve(kept.size() / 4 + 1);
  for (const Eigen::Vector3d& p : kept) {
    auto [it, inserted] = lowest.emplace(cell_key(p), p.z());
    if (!inserted) it->second = std::min(it->second, p.z());
  }
  Points cloud;
  cloud.reserve(kept.size());
  for (const Eigen::Vector3d& p : kept)
    if (p.z() > lowest[cell_key(p)] + c.ground_height_m) cloud.push_back(p);
  result.points_used = static_cast<int>(cloud.size());
  if (static_cast<int>(cloud.size()) < c.min_cluster_points) {
    result.status = RingDetectionResult::Status::kNoRing;
    result.message = "too few points above the ground";
    return result;
  }

  // 3–4. Coarse Euclidean clustering; oversized clusters lose their wall patches and are
  // re-clustered (coarse, then fine); what still exceeds a ring is dropped.
  std::mt19937 rng(c.seed);
  // A cluster near a prior's gate may be smaller (the fragments of an edge-on band).
  const int min_points = priors.empty() ? c.min_cluster_points
                                        : std::min(c.min_cluster_points, c.gated_min_cluster_points);
  const auto near_prior = [&](const std::vector<int>& idx) {
    if (priors.empty()) return false;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (int i : idx) {
      lo = lo.cwiseMin(cloud[static_cast<std::size_t>(i)]);
      hi = hi.cwiseMax(cloud[static_cast<std::size_t>(i)]);
    }
    for (const DetectionPrior& g : priors) {
      const Eigen::Vector3d gap = (lo - g.center_world).cwiseMax(g.center_world - hi).cwiseMax(0.0);
      if (gap.norm() <= g.radius_m + c.ring_radius_m + c.ransac_threshold_m) return true;
    }
    return false;
  };
  std::vector<std::vector<int>> candidates;
  std::vector<char> candidate_near_prior;
  int too_small = 0, too_large = 0;
  struct Pending {
    std::vector<int> idx;
    int stage;  ///< 0: coarse cluster, 1: walls removed (coarse), 2: walls removed (fine)
  };
  std::vector<Pending> pending;
  for (std::vector<int>& cl :
       euclidean_clusters(cloud, c.cluster_tolerance_m, min_points, c.max_cluster_points))
    pending.push_back({std::move(cl), 0});
  while (!pending.empty()) {
    Pending job = std::move(pending.back());
    pending.pop_back();
    const double extent = extent_of(cloud, job.idx);
    auto report = [&](const char* outcome) {
      result.candidates.push_back(candidate_report(cloud, job.idx, outcome));
    };
    const bool gated = near_prior(job.idx);
    if (!gated && static_cast<int>(job.idx.size()) < c.min_cluster_points) continue;
    if (extent < (gated ? std::min(c.gated_min_cluster_extent_m, c.min_cluster_extent_m)
                        : c.min_cluster_extent_m)) {
      ++too_small;
      report("cluster too small");
      continue;
    }
    if (extent <= c.max_cluster_extent_m) {
      candidates.push_back(std::move(job.idx));
      candidate_near_prior.push_back(gated);
      continue;
    }
    if (job.stage == 2) {
      ++too_large;
      report("too large after wall removal");
      continue;
    }
    if (job.stage == 0) result.planes_removed += remove_large_planes(cloud, job.idx, c, rng);
    const double tolerance = job.stage == 0 ? c.cluster_tolerance_m : c.fine_cluster_tolerance_m;
    Points rest;
    rest.reserve(job.idx.size());
    for (int i : job.idx) rest.push_back(cloud[static_cast<std::size_t>(i)]);
    for (const std::vector<int>& sub :
         euclidean_clusters(rest, tolerance, min_points, c.max_cluster_points)) {
      Pending next{{}, job.stage + 1};
      next.idx.reserve(sub.size());
      for (int q : sub) next.idx.push_back(job.idx[static_cast<std::size_t>(q)]);
      pending.push_back(std::move(next));
    }
  }

  // 5–7. Per candidate: circle RANSAC, refinement, band correction, checks.
  std::array<int, kRejectCount> rejected{};
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const std::vector<int>& cand = candidates[k];
    ++result.clusters;
    Points pts;
    pts.reserve(cand.size());
    for (int i : cand) pts.push_back(cloud[static_cast<std::size_t>(i)]);
    int reason = 0;
    const std::optional<RingDetection> det =
        fit_ring(pts, scene, sensor_origin_world, c, usable_range_m_, map, priors,
                 candidate_near_prior[k] != 0, rng, reason);
    result.candidates.push_back(candidate_report(cloud, cand, det ? "accepted" : reject_name(reason)));
    if (det)
      result.rings.push_back(*det);
    else
      ++rejected[static_cast<std::size_t>(reason)];
  }
  std::sort(result.rings.begin(), result.rings.end(),
            [](const RingDetection& a, const RingDetection& b) { return a.score > b.score; });
  // One ring found in two overlapping candidates: keep the better-scored detection.
  std::vector<RingDetection> unique;
  for (const RingDetection& d : result.rings) {
    bool duplicate = false;
    for (const RingDetection& u : unique)
      duplicate = duplicate || (u.center_world - d.center_world).norm() < c.ring_radius_m;
    if (!duplicate) unique.push_back(d);
  }
  result.rings.swap(unique);
  if (!result.rings.empty()) {
    result.status = RingDetectionResult::Status::kDetected;
    return result;
  }
  result.status = RingDetectionResult::Status::kNoRing;
  std::ostringstream msg;
  msg << "no cluster fits a ring of radius " << c.ring_radius_m << " m (" << result.clusters
      << " candidates";
  for (int r = 0; r < kRejectCount; ++r)
    if (rejected[static_cast<std::size_t>(r)] > 0)
      msg << ", " << rejected[static_cast<std::size_t>(r)] << " " << reject_name(r);
  msg << "; " << too_small << " clusters too small, " << too_large
      << " too large after wall removal";
  msg << ")";
  result.message = msg.str();
  return result;
}

}  // namespace earol::tracking
