// RingDetector: crop → ground removal → Euclidean clustering → RANSAC of a 3-D circle
// through 3 sampled points (the model of PCL's SACMODEL_CIRCLE3D, written here so that it is
// deterministic, quiet — PCL's sampler prints on degenerate samples — and radius-aware before
// scoring) → Gauss–Newton refinement and plausibility checks.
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
#include <unordered_map>

#include "earol/core/error.hpp"

namespace earol::tracking {

void RingDetectorConfig::validate() const {
  EAROL_CHECK(ring_radius_m > 0.0, "ring_detector.ring_radius_m must be positive, got " << ring_radius_m);
  EAROL_CHECK(radius_tolerance_m > 0.0 && radius_tolerance_m < ring_radius_m,
              "ring_detector.radius_tolerance_m must be in (0, ring_radius_m), got " << radius_tolerance_m);
  EAROL_CHECK(ring_band_m >= 0.0, "ring_detector.ring_band_m must be >= 0, got " << ring_band_m);
  EAROL_CHECK(max_range_m > min_range_m && min_range_m >= 0.0,
              "ring_detector: need 0 <= min_range_m < max_range_m, got " << min_range_m << ", " << max_range_m);
  EAROL_CHECK(ground_cell_m > 0.0, "ring_detector.ground_cell_m must be positive");
  EAROL_CHECK(ground_height_m >= 0.0, "ring_detector.ground_height_m must be >= 0");
  EAROL_CHECK(cluster_tolerance_m > 0.0, "ring_detector.cluster_tolerance_m must be positive");
  EAROL_CHECK(min_cluster_points >= 3 && max_cluster_points >= min_cluster_points,
              "ring_detector: need 3 <= min_cluster_points <= max_cluster_points");
  EAROL_CHECK(max_cluster_extent_m > 2.0 * ring_radius_m,
              "ring_detector.max_cluster_extent_m must exceed the ring diameter, got " << max_cluster_extent_m);
  EAROL_CHECK(ransac_threshold_m > 0.0, "ring_detector.ransac_threshold_m must be positive");
  EAROL_CHECK(ransac_iterations >= 1, "ring_detector.ransac_iterations must be >= 1");
  EAROL_CHECK(min_inliers >= 3, "ring_detector.min_inliers must be >= 3");
  EAROL_CHECK(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0, "ring_detector.min_inlier_ratio must be in [0, 1]");
  EAROL_CHECK(min_arc_coverage >= 0.0 && min_arc_coverage <= 1.0, "ring_detector.min_arc_coverage must be in [0, 1]");
  EAROL_CHECK(max_rms_m > 0.0, "ring_detector.max_rms_m must be positive");
  EAROL_CHECK(max_hole_fraction >= 0.0, "ring_detector.max_hole_fraction must be >= 0");
  EAROL_CHECK(min_inplane_spread_m >= 0.0 && min_inplane_spread_m < ring_radius_m,
              "ring_detector.min_inplane_spread_m must be in [0, ring_radius_m)");
}

const char* to_string(RingDetectionResult::Status status) {
  switch (status) {
    case RingDetectionResult::Status::kDetected: return "detected";
    case RingDetectionResult::Status::kNoRing: return "no ring";
    case RingDetectionResult::Status::kEmptyScan: return "empty scan";
    case RingDetectionResult::Status::kNoValidPoints: return "no valid points";
    case RingDetectionResult::Status::kInvalidOrigin: return "invalid sensor origin";
  }
  return "unknown";
}

namespace {

/// Two unit vectors completing n to an orthonormal basis.
void tangent_basis(const Eigen::Vector3d& n, Eigen::Vector3d& u, Eigen::Vector3d& v) {
  const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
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

struct CircleModel {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double radius = 0.0;
  int inliers = 0;
};

/// RANSAC over minimal 3-point samples; hypotheses outside the radius limits are discarded
/// before scoring. Adaptive iteration count for 99 % confidence, capped at max_iterations.
CircleModel ransac_circle(const std::vector<Eigen::Vector3d>& pts, double r_min, double r_max,
                          double threshold, int max_iterations, std::mt19937& rng) {
  CircleModel best;
  const int n = static_cast<int>(pts.size());
  if (n < 3) return best;
  std::uniform_int_distribution<int> pick(0, n - 1);
  int needed = max_iterations;
  for (int it = 0; it < needed && it < max_iterations; ++it) {
    const int i = pick(rng), j = pick(rng), k = pick(rng);
    if (i == j || j == k || i == k) continue;
    CircleModel m;
    if (!circle_through(pts[static_cast<std::size_t>(i)], pts[static_cast<std::size_t>(j)],
                        pts[static_cast<std::size_t>(k)], m.center, m.normal, m.radius))
      continue;
    if (m.radius < r_min || m.radius > r_max) continue;
    for (const Eigen::Vector3d& p : pts) m.inliers += point_to_circle_distance(p, m.center, m.normal, m.radius) <= threshold;
    if (m.inliers > best.inliers) {
      best = m;
      const double w = static_cast<double>(best.inliers) / n;
      const double denom = std::log(std::max(1e-12, 1.0 - w * w * w));
      needed = denom < 0.0 ? static_cast<int>(std::ceil(std::log(0.01) / denom)) : max_iterations;
    }
  }
  return best;
}

}  // namespace

std::vector<std::vector<int>> euclidean_clusters(const std::vector<Eigen::Vector3d>& points, double tolerance_m,
                                                 int min_points, int max_points) {
  EAROL_CHECK(tolerance_m > 0.0, "euclidean_clusters: tolerance must be positive, got " << tolerance_m);
  const int n = static_cast<int>(points.size());
  std::vector<std::vector<int>> out;
  if (n == 0) return out;
  const double edge = tolerance_m / std::sqrt(3.0);
  const double tol2 = tolerance_m * tolerance_m;
  auto key_of = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<std::uint64_t>((x & 0x1fffff) | ((y & 0x1fffff) << 21) | ((z & 0x1fffff) << 42));
  };
  std::vector<Eigen::Matrix<std::int64_t, 3, 1>> cell_of(static_cast<std::size_t>(n));
  std::vector<std::pair<std::uint64_t, int>> keyed(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d q = points[static_cast<std::size_t>(i)] / edge;
    cell_of[static_cast<std::size_t>(i)] = {static_cast<std::int64_t>(std::floor(q.x())), static_cast<std::int64_t>(std::floor(q.y())),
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
    if (i == 0 || keyed[static_cast<std::size_t>(i)].first != keyed[static_cast<std::size_t>(i - 1)].first) {
      cell_index.emplace(keyed[static_cast<std::size_t>(i)].first, static_cast<int>(cell_begin.size()));
      cell_begin.push_back(i);
    }
  const int cells = static_cast<int>(cell_begin.size());
  cell_begin.push_back(n);
  std::vector<int> parent(static_cast<std::size_t>(cells));
  for (int c = 0; c < cells; ++c) parent[static_cast<std::size_t>(c)] = c;
  auto find = [&](int a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
      parent[static_cast<std::size_t>(a)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
      a = parent[static_cast<std::size_t>(a)];
    }
    return a;
  };
  for (int c = 0; c < cells; ++c) {
    const auto& base = cell_of[static_cast<std::size_t>(keyed[static_cast<std::size_t>(cell_begin[static_cast<std::size_t>(c)])].second)];
    for (int dz = -2; dz <= 2; ++dz)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          // Only cells whose boxes can hold points within the tolerance.
          const int gx = std::max(0, std::abs(dx) - 1), gy = std::max(0, std::abs(dy) - 1), gz = std::max(0, std::abs(dz) - 1);
          if (gx * gx + gy * gy + gz * gz >= 3) continue;
          const auto it = cell_index.find(key_of(base.x() + dx, base.y() + dy, base.z() + dz));
          if (it == cell_index.end() || it->second <= c) continue;  // each pair once
          const int d = it->second;
          if (find(c) == find(d)) continue;
          bool linked = false;
          for (int i = cell_begin[static_cast<std::size_t>(c)]; i < cell_begin[static_cast<std::size_t>(c) + 1] && !linked; ++i)
            for (int j = cell_begin[static_cast<std::size_t>(d)]; j < cell_begin[static_cast<std::size_t>(d) + 1]; ++j)
              if ((points[static_cast<std::size_t>(keyed[static_cast<std::size_t>(i)].second)] -
                   points[static_cast<std::size_t>(keyed[static_cast<std::size_t>(j)].second)]).squaredNorm() <= tol2) {
                linked = true;
                break;
              }
          if (linked) parent[static_cast<std::size_t>(find(c))] = find(d);
        }
  }
  std::unordered_map<int, std::vector<int>> groups;
  for (int c = 0; c < cells; ++c) {
    std::vector<int>& g = groups[find(c)];
    for (int i = cell_begin[static_cast<std::size_t>(c)]; i < cell_begin[static_cast<std::size_t>(c) + 1]; ++i)
      g.push_back(keyed[static_cast<std::size_t>(i)].second);
  }
  for (auto& [root, g] : groups) {
    (void)root;
    if (static_cast<int>(g.size()) < min_points || static_cast<int>(g.size()) > max_points) continue;
    std::sort(g.begin(), g.end());
    out.push_back(std::move(g));
  }
  std::sort(out.begin(), out.end(), [](const std::vector<int>& a, const std::vector<int>& b) { return a.front() < b.front(); });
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
      Ja << -normal.transpose(), d.transpose() * B, 0.0;        // ∂a/∂(c, δn, r)
      Jr << -qh.transpose(), -a * qh.transpose() * B, -1.0;     // ∂(ρ − r)/∂(c, δn, r)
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

RingDetector::RingDetector(const RingDetectorConfig& config) : config_(config) { config_.validate(); }

RingDetectionResult RingDetector::detect(const std::vector<Eigen::Vector3d>& points_world,
                                         const Eigen::Vector3d& sensor_origin_world,
                                         const std::optional<RegionOfInterest>& roi) const {
  RingDetectionResult result;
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
  const RingDetectorConfig& c = config_;

  // 1. Crop by range (and the tracker's region of interest).
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(points_world.size());
  const double min_r2 = c.min_range_m * c.min_range_m, max_r2 = c.max_range_m * c.max_range_m;
  for (const Eigen::Vector3d& p : points_world) {
    if (!p.allFinite()) {
      ++result.points_non_finite;
      continue;
    }
    const double r2 = (p - sensor_origin_world).squaredNorm();
    if (r2 < min_r2 || r2 > max_r2) continue;
    if (roi && (p - roi->center_world).squaredNorm() > roi->radius_m * roi->radius_m) continue;
    kept.push_back(p);
  }
  if (kept.empty()) {
    result.status = result.points_non_finite == static_cast<int>(points_world.size())
                        ? RingDetectionResult::Status::kNoValidPoints
                        : RingDetectionResult::Status::kNoRing;
    result.message = result.status == RingDetectionResult::Status::kNoValidPoints
                         ? "every point is NaN or infinite"
                         : "no point within the detection range / region of interest";
    return result;
  }

  // 2. Ground removal: points within ground_height_m of the lowest point of their 2-D cell.
  auto cell_key = [&](const Eigen::Vector3d& p) {
    const std::int64_t ix = static_cast<std::int64_t>(std::floor(p.x() / c.ground_cell_m));
    const std::int64_t iy = static_cast<std::int64_t>(std::floor(p.y() / c.ground_cell_m));
    return (ix << 32) ^ (iy & 0xffffffff);
  };
  std::unordered_map<std::int64_t, double> lowest;
  lowest.reserve(kept.size() / 4 + 1);
  for (const Eigen::Vector3d& p : kept) {
    auto [it, inserted] = lowest.emplace(cell_key(p), p.z());
    if (!inserted) it->second = std::min(it->second, p.z());
  }
  std::vector<Eigen::Vector3d> cloud;
  cloud.reserve(kept.size());
  for (const Eigen::Vector3d& p : kept)
    if (p.z() > lowest[cell_key(p)] + c.ground_height_m) cloud.push_back(p);
  result.points_used = static_cast<int>(cloud.size());
  if (static_cast<int>(cloud.size()) < c.min_cluster_points) {
    result.status = RingDetectionResult::Status::kNoRing;
    result.message = "too few points above the ground";
    return result;
  }

  // 3. Euclidean clustering.
  const std::vector<std::vector<int>> clusters =
      euclidean_clusters(cloud, c.cluster_tolerance_m, c.min_cluster_points, c.max_cluster_points);

  // 4. Per plausible cluster: RANSAC circle, refinement, checks.
  std::mt19937 rng(c.seed);
  for (const std::vector<int>& cluster : clusters) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = Eigen::Vector3d::Constant(-1e30);
    for (int i : cluster) {
      lo = lo.cwiseMin(cloud[static_cast<std::size_t>(i)]);
      hi = hi.cwiseMax(cloud[static_cast<std::size_t>(i)]);
    }
    const double extent = (hi - lo).maxCoeff();
    // Walls and trees are larger; the visible part of a ring (even cropped at 1.5 m in the maze)
    // spans at least ~1.4 radii, a chassis or a bush less.
    if (extent > c.max_cluster_extent_m || extent < 1.4 * c.ring_radius_m) continue;
    ++result.clusters;

    std::vector<Eigen::Vector3d> pts;
    pts.reserve(cluster.size());
    for (int i : cluster) pts.push_back(cloud[static_cast<std::size_t>(i)]);
    const CircleModel model = ransac_circle(pts, c.ring_radius_m - c.radius_tolerance_m, c.ring_radius_m + c.radius_tolerance_m,
                                            c.ransac_threshold_m, c.ransac_iterations, rng);
    if (model.inliers < c.min_inliers) continue;
    Eigen::Vector3d center = model.center, normal = model.normal;
    double radius = model.radius;
    std::vector<Eigen::Vector3d> inlier_pts;
    for (const Eigen::Vector3d& p : pts)
      if (point_to_circle_distance(p, center, normal, radius) <= c.ransac_threshold_m) inlier_pts.push_back(p);
    // The ring's radius is known: refine centre and normal with it fixed (robust with the few
    // returns of a far ring), then measure the radius as the mean in-plane distance.
    radius = c.ring_radius_m;
    refine_circle(inlier_pts, center, normal, radius, 10, true);
    // Re-select inliers with the refined circle.
    std::vector<Eigen::Vector3d> refined;
    for (const Eigen::Vector3d& p : pts)
      if (point_to_circle_distance(p, center, normal, radius) <= c.ransac_threshold_m) refined.push_back(p);
    if (static_cast<int>(refined.size()) < c.min_inliers) continue;
    double rho_sum = 0.0;
    for (const Eigen::Vector3d& p : refined) {
      const Eigen::Vector3d d = p - center;
      rho_sum += (d - d.dot(normal) * normal).norm();
    }
    const double measured_radius = rho_sum / static_cast<double>(refined.size());
    const double ratio = static_cast<double>(refined.size()) / static_cast<double>(pts.size());
    if (ratio < c.min_inlier_ratio) continue;
    if (std::abs(measured_radius - c.ring_radius_m) > c.radius_tolerance_m) continue;
    double ss = 0.0;
    for (const Eigen::Vector3d& p : refined) ss += std::pow(point_to_circle_distance(p, center, normal, radius), 2);
    const double rms = std::sqrt(ss / static_cast<double>(refined.size()));
    if (rms > c.max_rms_m) continue;
    // Angular coverage of the inliers around the circle (36 bins of 10°).
    Eigen::Vector3d u, v;
    tangent_basis(normal, u, v);
    std::array<bool, 36> bins{};
    for (const Eigen::Vector3d& p : refined) {
      const Eigen::Vector3d d = p - center;
      const double ang = std::atan2(d.dot(v), d.dot(u));
      const int b = std::clamp(static_cast<int>((ang + M_PI) / (2.0 * M_PI) * 36.0), 0, 35);
      bins[static_cast<std::size_t>(b)] = true;
    }
    const double coverage = std::count(bins.begin(), bins.end(), true) / 36.0;
    if (coverage < c.min_arc_coverage) continue;
    // The inliers must span the circle in both in-plane directions (not one short arc): the
    // smaller standard deviation of their in-plane coordinates (a full circle: r/√2).
    Eigen::Vector2d mean2 = Eigen::Vector2d::Zero();
    Eigen::Matrix2d cov2 = Eigen::Matrix2d::Zero();
    for (const Eigen::Vector3d& p : refined) mean2 += Eigen::Vector2d((p - center).dot(u), (p - center).dot(v));
    mean2 /= static_cast<double>(refined.size());
    for (const Eigen::Vector3d& p : refined) {
      const Eigen::Vector2d q = Eigen::Vector2d((p - center).dot(u), (p - center).dot(v)) - mean2;
      cov2 += q * q.transpose();
    }
    cov2 /= static_cast<double>(refined.size());
    const double spread = std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov2).eigenvalues()(0)));
    if (spread < c.min_inplane_spread_m) continue;
    // A ring has a hole: a planar patch (wall, container side) holds a circle of inliers too,
    // but also returns inside it. Reject when the disk inside 0.6 r holds many in-plane points.
    int in_hole = 0;
    for (const Eigen::Vector3d& p : pts) {
      const Eigen::Vector3d d = p - center;
      const double a = d.dot(normal);
      if (std::abs(a) < 0.1 && (d - a * normal).norm() < 0.6 * radius) ++in_hole;
    }
    if (in_hole > c.max_hole_fraction * static_cast<double>(refined.size())) continue;

    // Orient the normal towards the sensor, then correct the axial position: the surface seen
    // first lies ring_band_m/2 in front of the ring's mid-plane (face-on, only the front face
    // returns), so place the centre half a band behind the nearest inliers.
    if (normal.dot(sensor_origin_world - center) < 0.0) normal = -normal;
    if (c.ring_band_m > 0.0) {
      std::vector<double> axial;
      axial.reserve(refined.size());
      for (const Eigen::Vector3d& p : refined) axial.push_back((p - center).dot(normal));
      const std::size_t k = static_cast<std::size_t>(0.9 * static_cast<double>(axial.size() - 1));
      std::nth_element(axial.begin(), axial.begin() + static_cast<std::ptrdiff_t>(k), axial.end());
      const double near = axial[k];
      center += normal * (near - 0.5 * c.ring_band_m);
    }

    RingDetection det;
    det.center_world = center;
    det.normal_world = normal;
    det.radius_m = measured_radius;
    det.inliers = static_cast<int>(refined.size());
    det.cluster_points = static_cast<int>(pts.size());
    det.rms_m = rms;
    det.arc_coverage = coverage;
    result.rings.push_back(det);
  }
  std::sort(result.rings.begin(), result.rings.end(),
            [](const RingDetection& a, const RingDetection& b) { return a.inliers > b.inliers; });
  if (result.rings.empty()) {
    result.status = RingDetectionResult::Status::kNoRing;
    result.message = "no cluster fits a ring of radius " + std::to_string(c.ring_radius_m) + " m";
  } else {
    result.status = RingDetectionResult::Status::kDetected;
  }
  return result;
}

}  // namespace earol::tracking
