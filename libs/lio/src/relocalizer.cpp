#include "earol/lio/relocalizer.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"
#include "earol/lio/ieskf.hpp"
#include "earol/lio/registration.hpp"
#include "earol/lio/virtual_views.hpp"
#include "earol/mapping/plane_fit.hpp"
#include "earol/mapping/voxel_filter.hpp"
#include "earol/mapping/voxel_key.hpp"

namespace earol::lio {

namespace {

double yaw_of(const Mat3& R) { return std::atan2(R(1, 0), R(0, 0)); }

// One pose hypothesis of the coarse search: the levelled query placed at p with heading yaw.
struct Hypothesis {
  Vec3 p_world = Vec3::Zero();
  double yaw_rad = 0.0;
  double score = -1.0;  ///< fraction of scored points with a map point near
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// `origin_level`: the LiDAR in the levelled frame, for the view direction of every point.
double score_hypothesis(const std::vector<Vec3>& points_level, const Vec3& origin_level,
                        const Vec3& p_world, double yaw_rad, const mapping::VoxelHashMap& map,
                        double radius_m, mapping::NeighborBuffer& nb) {
  const Mat3 R = so3::rot_z(yaw_rad);
  int hits = 0;
  for (const Vec3& p : points_level) {
    const Vec3 view = R * (origin_level - p);
    if (map.knn(R * p + p_world, view, 1, radius_m, nb) > 0) ++hits;
  }
  return points_level.empty() ? 0.0 : static_cast<double>(hits) / points_level.size();
}

// The grid of hypotheses around `center` (offsets −n…n steps horizontally, −1…1 in yaw and,
// when z_m > 0, vertically), best first; the `keep` best are returned.
std::vector<Hypothesis> grid_search(const std::vector<Vec3>& points_level, const Vec3& origin_level,
                                    const Hypothesis& center, double radius_m, double step_m,
                                    double z_m, double yaw_step_rad, double score_radius_m,
                                    int keep, const mapping::VoxelHashMap& map) {
  mapping::NeighborBuffer nb;
  const int n = static_cast<int>(std::floor(radius_m / step_m + 1e-9));
  std::vector<Hypothesis> all;
  all.reserve(static_cast<std::size_t>((2 * n + 1) * (2 * n + 1) * 9));
  const int nz = z_m > 0.0 ? 1 : 0;
  for (int dyaw = -1; dyaw <= 1; ++dyaw) {
    for (int iz = -nz; iz <= nz; ++iz) {
      for (int ix = -n; ix <= n; ++ix) {
        for (int iy = -n; iy <= n; ++iy) {
          Hypothesis h;
          h.p_world = center.p_world + Vec3(ix * step_m, iy * step_m, iz * z_m);
          h.yaw_rad = center.yaw_rad + dyaw * yaw_step_rad;
          h.score = score_hypothesis(points_level, origin_level, h.p_world, h.yaw_rad, map,
                                     score_radius_m, nb);
          all.push_back(h);
        }
      }
    }
  }
  const std::size_t k = std::min<std::size_t>(all.size(), static_cast<std::size_t>(keep));
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(k), all.end(),
                    [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });
  all.resize(k);
  return all;
}

// The outcome of registering one hypothesis and checking it against the acceptance rule.
struct Verification {
  RelocalizationResult::Reason reason = RelocalizationResult::Reason::kNotConverged;
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  int inliers = 0;
  double inlier_ratio = 0.0;
  double structure_inlier_ratio = 0.0;
  int structure_inliers = 0;
  double free_space_violation = 0.0;
  double mean_abs_residual_m = 0.0;
  double constraint = 0.0;
  int iterations = 0;
};

// The fraction of the rays from the LiDAR to `rays_body` (body frame, with the normals of
// their local planes in the query) at pose x that pass through a mapped surface well before
// their end: a map point within free_space_radius_m of the ray, from min_range_m on. At the
// true pose the rays travel through space the map saw as free; at a wrong pose in a
// similar-looking place they cross its walls. The march stops short of the end by
// max(free_space_end_margin_m, 25 % of the range, 1.5 r / |n·d|): where a ray at incidence
// n·d comes within r of its own surface, or nears the floor. Rays too grazing to check do not
// count.
double free_space_violation(const std::vector<Vec3>& rays_body,
                            const std::vector<Vec3>& normals_body, const NavState& x,
                            const Vec3& origin_body, const mapping::VoxelHashMap& map,
                            const RelocalizerConfig& c) {
  const Vec3 o = x.R_world_imu * origin_body + x.p_world_imu;
  mapping::NeighborBuffer nb;
  int violated = 0, checked = 0;
  for (std::size_t i = 0; i < rays_body.size(); ++i) {
    const Vec3 d_body = rays_body[i] - origin_body;
    const double range = d_body.norm();
    if (range <= 0.0) continue;
    const double incidence = std::abs(normals_body[i].dot(d_body)) / range;
    const double stop = range - std::max({c.free_space_end_margin_m, 0.25 * range,
                                          1.5 * c.free_space_radius_m / std::max(incidence, 1e-3)});
    if (stop <= c.min_range_m) continue;
    ++checked;
    const Vec3 dir = x.R_world_imu * d_body / range;
    for (double s = c.min_range_m; s < stop; s += c.free_space_step_m) {
      if (map.knn(o + s * dir, 1, c.free_space_radius_m, nb) > 0) {
        ++violated;
        break;
      }
    }
  }
  return checked > 0 ? static_cast<double>(violated) / checked : 0.0;
}

// `structure[i]`: point i is not on a horizontal surface of the query (floor, ground, roof):
// the points that tell one place from another, where the floor matches anywhere.
Verification register_and_verify(const std::vector<Vec3>& points_body,
                                 const std::vector<std::uint8_t>& structure,
                                 const std::vector<Vec3>& rays_body,
                                 const std::vector<Vec3>& ray_normals_body,
                                 const Mat3& R_level_body, const Vec3& gravity_unit_body,
                                 const Hypothesis& start, const mapping::VoxelHashMap& map,
                                 const RelocalizerConfig& c) {
  using Reason = RelocalizationResult::Reason;
  MatchOptions opt;
  opt.num_neighbors = c.num_neighbors;
  opt.max_neighbor_dist_m = c.max_neighbor_dist_m;
  opt.plane_thickness_m = c.plane_thickness_m;
  opt.robust_scale_m = c.robust_scale_m;
  opt.lidar_origin_imu = c.lidar_origin_body;
  opt.view_consistent = true;  // only where the map keeps view directions

  NavState x;
  x.p_world_imu = start.p_world;
  x.R_world_imu = so3::rot_z(start.yaw_rad) * R_level_body;
  const NavState x_start = x;
  // A flat prior: the iterated update of the LIO becomes Gauss–Newton on the pose.
  Mat18 P = Mat18::Identity() * 1e-6;
  P.topLeftCorner<6, 6>() = Mat6::Identity() * 1e4;
  MatchCache cache;
  // Early abandonment: from iteration `abandon_after_iterations` on, a registration whose
  // inliers (all, or on structure) are below `abandon_inlier_fraction` of what the rule
  // needs is stopped and refused as too few inliers (a start in the wrong place seldom
  // gains them in the remaining iterations, and runs all of them).
  int total_structure = 0;
  for (const std::uint8_t s : structure) total_structure += s;
  const double needed_inliers =
      std::max(static_cast<double>(c.min_inliers), c.min_inlier_ratio * points_body.size());
  const double needed_structure = std::max(static_cast<double>(c.min_structure_inliers),
                                           c.min_structure_inlier_ratio * total_structure);
  int iteration = 0;
  bool abandoned = false;
  const IeskfResult r = iterated_update(
      x, P, c.max_iterations, c.convergence_eps, c.min_inliers,
      [&](const NavState& xi, LinearizedMeasurement& lin) {
        linearize_point_to_plane(xi, points_body, map, nullptr, opt, true, cache, lin);
        if (c.abandon_after_iterations > 0 && ++iteration > c.abandon_after_iterations) {
          int inliers = 0, structure_inliers = 0;
          for (std::size_t i = 0; i < points_body.size(); ++i) {
            if (!cache.ok[i]) continue;
            const PlaneFit& pl = cache.planes[i];
            const double res =
                pl.normal.dot(xi.R_world_imu * points_body[i] + xi.p_world_imu - pl.centroid);
            if (std::abs(res) > c.inlier_distance_m) continue;
            ++inliers;
            structure_inliers += structure[i];
          }
          if (inliers < c.abandon_inlier_fraction * needed_inliers ||
              structure_inliers < c.abandon_inlier_fraction * needed_structure) {
            abandoned = true;
            return false;
          }
        }
        return lin.num_matches > 0;
      },
      [](const LinearizedMeasurement&) { return Mat6::Zero(); });

  Verification v;
  v.iterations = r.iterations;
  v.T_world_body.linear() = x.R_world_imu;
  v.T_world_body.translation() = x.p_world_imu;
  if (abandoned) {
    v.reason = Reason::kTooFewInliers;
    return v;
  }
  if (r.status != IeskfResult::Status::kConverged) return v;

  // The matches at the converged pose (planes searched again there).
  LinearizedMeasurement lin;
  const MatchStats st =
      linearize_point_to_plane(x, points_body, map, nullptr, opt, true, cache, lin);
  int structure_points = 0, structure_inliers = 0;
  for (std::size_t i = 0; i < points_body.size(); ++i) {
    structure_points += structure[i];
    if (!cache.ok[i]) continue;
    const PlaneFit& pl = cache.planes[i];
    const double res = pl.normal.dot(x.R_world_imu * points_body[i] + x.p_world_imu - pl.centroid);
    if (std::abs(res) > c.inlier_distance_m) continue;
    ++v.inliers;
    structure_inliers += structure[i];
  }
  v.structure_inliers = structure_inliers;
  v.inlier_ratio = static_cast<double>(v.inliers) / std::max<std::size_t>(points_body.size(), 1);
  v.structure_inlier_ratio = static_cast<double>(structure_inliers) / std::max(structure_points, 1);
  v.mean_abs_residual_m = st.mean_abs_residual_m;
  const Mat3 H_tt = lin.HtWH.topLeftCorner<3, 3>();
  const double trace = H_tt.trace();
  if (trace > 0.0) {
    v.constraint = Eigen::SelfAdjointEigenSolver<Mat3>(H_tt / trace, Eigen::EigenvaluesOnly)
                       .eigenvalues()
                       .minCoeff();
  }
  if (v.inliers < c.min_inliers || v.inlier_ratio < c.min_inlier_ratio ||
      structure_inliers < c.min_structure_inliers ||
      v.structure_inlier_ratio < c.min_structure_inlier_ratio) {
    v.reason = Reason::kTooFewInliers;
    return v;
  }
  if (v.mean_abs_residual_m > c.max_mean_residual_m) {
    v.reason = Reason::kLargeResidual;
    return v;
  }
  if (v.constraint < c.min_constraint) {
    v.reason = Reason::kUnconstrained;
    return v;
  }
  const Vec3 g_registered_body = x.R_world_imu.transpose() * Vec3(0.0, 0.0, -1.0);
  const double tilt = std::acos(std::clamp(g_registered_body.dot(gravity_unit_body), -1.0, 1.0));
  if (tilt > deg_to_rad(c.max_tilt_deg)) {
    v.reason = Reason::kInconsistentTilt;
    return v;
  }
  const double moved_m = (x.p_world_imu - x_start.p_world_imu).norm();
  const double turned = so3::log(x_start.R_world_imu.transpose() * x.R_world_imu).norm();
  if (moved_m > c.max_correction_m || turned > deg_to_rad(c.max_correction_deg)) {
    v.reason = Reason::kLargeCorrection;
    return v;
  }
  v.free_space_violation =
      free_space_violation(rays_body, ray_normals_body, x, c.lidar_origin_body, map, c);
  if (v.free_space_violation > c.max_free_space_violation) {
    v.reason = Reason::kFreeSpaceViolated;
    return v;
  }
  v.reason = Reason::kNone;
  return v;
}

// View coverage: of the map's structure that the sensor would see at `T_world_body` (the map
// points within view_coverage_range_m rendered with occlusion through `fov`, on a local map
// plane that is not horizontal, up to view_coverage_points of them), the fraction with a
// query point within view_coverage_radius_m. The other checks ask whether the query's points
// lie on the map; this asks whether what the map holds there was seen: in a look-alike place
// the map has walls where the query has none.
double view_coverage(const Eigen::Isometry3d& T_world_body, const mapping::VoxelHashMap& map,
                     const mapping::VoxelHashMap& query_map_body, const FieldOfView& fov,
                     const RelocalizerConfig& c) {
  const Vec3 p = T_world_body.translation();
  const double voxel = map.config().voxel_size_m;
  const double inv = 1.0 / voxel;
  const double R = c.view_coverage_range_m;
  const mapping::VoxelKey lo = mapping::voxel_key(p - Vec3(R, R, 4.0), inv);
  const mapping::VoxelKey hi = mapping::voxel_key(p + Vec3(R, R, 4.0), inv);
  std::vector<Vec3> near;
  for (int x = lo.x; x <= hi.x; ++x)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int z = lo.z; z <= hi.z; ++z) map.voxel_points(mapping::VoxelKey{x, y, z}, near);
  VirtualViewConfig vc;
  vc.max_range_m = R;
  vc.point_spacing_m = 0.1;
  const Vec3 sensor = T_world_body * c.lidar_origin_body;
  const std::vector<Vec3> seen = render_visible_points(near, sensor, vc);
  const Mat3& R_wb = T_world_body.linear();
  const double yaw = std::atan2(R_wb(1, 0), R_wb(0, 0));
  std::vector<Vec3> predicted;
  for (const Vec3& q : seen) {
    if ((q - sensor).norm() >= c.min_range_m && fov(q - p, yaw)) predicted.push_back(q);
  }
  mapping::NeighborBuffer nb;
  mapping::PlaneFitConfig pc;
  pc.max_point_distance_m = 2.0 * c.plane_thickness_m;
  const double stride =
      std::max(1.0, static_cast<double>(predicted.size()) / (4.0 * c.view_coverage_points));
  int checked = 0, covered = 0;
  const Eigen::Isometry3d T_body_world = T_world_body.inverse();
  for (double k = 0.0;
       k < static_cast<double>(predicted.size()) && checked < c.view_coverage_points; k += stride) {
    const Vec3& q = predicted[static_cast<std::size_t>(k)];
    if (map.knn(q, 6, 0.5, nb) < 5) continue;
    const mapping::PlaneFit pl = mapping::fit_plane(nb, pc);
    if (!pl.valid || std::abs(pl.normal.z()) > c.horizontal_normal_cos) continue;
    ++checked;
    covered += query_map_body.knn(T_body_world * q, 1, c.view_coverage_radius_m, nb) > 0;
  }
  return checked > 0 ? static_cast<double>(covered) / checked : 1.0;
}

}  // namespace

void RelocalizerConfig::validate() const {
  sh.validate();
  scan_context.validate();
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  EAROL_CHECK(
      sh_candidates >= 0 && scan_context_candidates >= 0 &&
          sh_candidates + scan_context_candidates >= 1,
      "reloc: sh_candidates and scan_context_candidates must be >= 0 with a positive sum, got "
          << sh_candidates << " and " << scan_context_candidates);
  EAROL_CHECK(ring_key_candidates >= 0,
              "reloc.ring_key_candidates must be >= 0, got " << ring_key_candidates);
  EAROL_CHECK(std::isfinite(min_range_m) && min_range_m >= 0.0,
              "reloc.min_range_m must be >= 0, got " << min_range_m);
  EAROL_CHECK(positive(scan_voxel_m), "reloc.scan_voxel_m must be positive, got " << scan_voxel_m);
  EAROL_CHECK(max_registration_points >= 10,
              "reloc.max_registration_points must be >= 10, got " << max_registration_points);
  EAROL_CHECK(max_score_points >= 10,
              "reloc.max_score_points must be >= 10, got " << max_score_points);
  EAROL_CHECK(std::isfinite(search_radius_m) && search_radius_m >= 0.0,
              "reloc.search_radius_m must be >= 0, got " << search_radius_m);
  EAROL_CHECK(positive(search_step_m),
              "reloc.search_step_m must be positive, got " << search_step_m);
  EAROL_CHECK(std::isfinite(search_z_m) && search_z_m >= 0.0,
              "reloc.search_z_m must be >= 0, got " << search_z_m);
  EAROL_CHECK(std::isfinite(search_yaw_deg) && search_yaw_deg >= 0.0,
              "reloc.search_yaw_deg must be >= 0, got " << search_yaw_deg);
  EAROL_CHECK(positive(score_radius_m),
              "reloc.score_radius_m must be positive, got " << score_radius_m);
  EAROL_CHECK(max_iterations >= 1, "reloc.max_iterations must be >= 1, got " << max_iterations);
  EAROL_CHECK(positive(convergence_eps),
              "reloc.convergence_eps must be positive, got " << convergence_eps);
  EAROL_CHECK(num_neighbors >= 3 && num_neighbors <= mapping::kMaxNeighbors,
              "reloc.num_neighbors must be in [3, " << mapping::kMaxNeighbors << "], got "
                                                    << num_neighbors);
  EAROL_CHECK(positive(max_neighbor_dist_m),
              "reloc.max_neighbor_dist_m must be positive, got " << max_neighbor_dist_m);
  EAROL_CHECK(positive(plane_thickness_m),
              "reloc.plane_thickness_m must be positive, got " << plane_thickness_m);
  EAROL_CHECK(std::isfinite(robust_scale_m) && robust_scale_m >= 0.0,
              "reloc.robust_scale_m must be >= 0, got " << robust_scale_m);
  EAROL_CHECK(positive(inlier_distance_m),
              "reloc.inlier_distance_m must be positive, got " << inlier_distance_m);
  EAROL_CHECK(min_inliers >= 1, "reloc.min_inliers must be >= 1, got " << min_inliers);
  EAROL_CHECK(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0,
              "reloc.min_inlier_ratio must be in [0, 1], got " << min_inlier_ratio);
  EAROL_CHECK(positive(max_mean_residual_m),
              "reloc.max_mean_residual_m must be positive, got " << max_mean_residual_m);
  EAROL_CHECK(min_constraint >= 0.0 && min_constraint <= 1.0 / 3.0,
              "reloc.min_constraint must be in [0, 1/3], got " << min_constraint);
  EAROL_CHECK(positive(max_tilt_deg), "reloc.max_tilt_deg must be positive, got " << max_tilt_deg);
  EAROL_CHECK(positive(max_correction_m),
              "reloc.max_correction_m must be positive, got " << max_correction_m);
  EAROL_CHECK(positive(max_correction_deg),
              "reloc.max_correction_deg must be positive, got " << max_correction_deg);
  EAROL_CHECK(lidar_origin_body.allFinite(), "reloc.lidar_origin_body must be finite");
  EAROL_CHECK(std::isfinite(ambiguity_margin) && ambiguity_margin >= 0.0,
              "reloc.ambiguity_margin must be >= 0, got " << ambiguity_margin);
  EAROL_CHECK(positive(distinct_m), "reloc.distinct_m must be positive, got " << distinct_m);
  EAROL_CHECK(positive(distinct_deg), "reloc.distinct_deg must be positive, got " << distinct_deg);
  EAROL_CHECK(std::isfinite(descriptor_voxel_m) && descriptor_voxel_m >= 0.0,
              "reloc.descriptor_voxel_m must be >= 0, got " << descriptor_voxel_m);
  EAROL_CHECK(horizontal_normal_cos > 0.0 && horizontal_normal_cos < 1.0,
              "reloc.horizontal_normal_cos must be in (0, 1), got " << horizontal_normal_cos);
  EAROL_CHECK(
      min_structure_inlier_ratio >= 0.0 && min_structure_inlier_ratio <= 1.0,
      "reloc.min_structure_inlier_ratio must be in [0, 1], got " << min_structure_inlier_ratio);
  EAROL_CHECK(descriptor_agreement_rank >= 1,
              "reloc.descriptor_agreement_rank must be >= 1, got " << descriptor_agreement_rank);
  EAROL_CHECK(std::isfinite(descriptor_agreement_m) && descriptor_agreement_m >= 0.0,
              "reloc.descriptor_agreement_m must be >= 0, got " << descriptor_agreement_m);
  EAROL_CHECK(min_structure_inliers >= 0,
              "reloc.min_structure_inliers must be >= 0, got " << min_structure_inliers);
  EAROL_CHECK(max_free_space_rays >= 1,
              "reloc.max_free_space_rays must be >= 1, got " << max_free_space_rays);
  EAROL_CHECK(positive(free_space_step_m),
              "reloc.free_space_step_m must be positive, got " << free_space_step_m);
  EAROL_CHECK(positive(free_space_radius_m),
              "reloc.free_space_radius_m must be positive, got " << free_space_radius_m);
  EAROL_CHECK(std::isfinite(free_space_end_margin_m) && free_space_end_margin_m >= 0.0,
              "reloc.free_space_end_margin_m must be >= 0, got " << free_space_end_margin_m);
  EAROL_CHECK(min_view_coverage >= 0.0 && min_view_coverage <= 1.0,
              "reloc.min_view_coverage must be in [0, 1], got " << min_view_coverage);
  EAROL_CHECK(std::isfinite(view_coverage_range_m) && view_coverage_range_m > 0.0,
              "reloc.view_coverage_range_m must be positive, got " << view_coverage_range_m);
  EAROL_CHECK(std::isfinite(view_coverage_radius_m) && view_coverage_radius_m > 0.0,
              "reloc.view_coverage_radius_m must be positive, got " << view_coverage_radius_m);
  EAROL_CHECK(view_coverage_points >= 1,
              "reloc.view_coverage_points must be >= 1, got " << view_coverage_points);
  EAROL_CHECK(max_free_space_violation >= 0.0 && max_free_space_violation <= 1.0,
              "reloc.max_free_space_violation must be in [0, 1], got " << max_free_space_violation);
  EAROL_CHECK(abandon_after_iterations >= 0,
              "reloc.abandon_after_iterations must be >= 0, got " << abandon_after_iterations);
  EAROL_CHECK(abandon_inlier_fraction >= 0.0 && abandon_inlier_fraction <= 1.0,
              "reloc.abandon_inlier_fraction must be in [0, 1], got " << abandon_inlier_fraction);
  EAROL_CHECK(max_registrations >= 1,
              "reloc.max_registrations must be >= 1, got " << max_registrations);
  EAROL_CHECK(std::isfinite(register_score_margin) && register_score_margin >= 0.0,
              "reloc.register_score_margin must be >= 0, got " << register_score_margin);
}

const char* to_string(RelocalizationResult::Reason reason) {
  using R = RelocalizationResult::Reason;
  switch (reason) {
    case R::kNone:
      return "none";
    case R::kNotConverged:
      return "not_converged";
    case R::kTooFewInliers:
      return "too_few_inliers";
    case R::kLargeResidual:
      return "large_residual";
    case R::kUnconstrained:
      return "unconstrained";
    case R::kInconsistentTilt:
      return "inconsistent_tilt";
    case R::kLargeCorrection:
      return "large_correction";
    case R::kFreeSpaceViolated:
      return "free_space_violated";
    case R::kViewNotCovered:
      return "view_not_covered";
    case R::kAmbiguous:
      return "ambiguous";
    case R::kDisagreesWithDescriptors:
      return "disagrees_with_descriptors";
  }
  return "unknown";
}

Mat3 level_from_gravity(const Vec3& gravity_body) {
  EAROL_CHECK(gravity_body.allFinite() && gravity_body.norm() > 1e-9,
              "relocalization: the gravity estimate must be finite and non-zero, got "
                  << gravity_body.transpose());
  return Eigen::Quaterniond::FromTwoVectors(gravity_body.normalized(), Vec3(0.0, 0.0, -1.0))
      .toRotationMatrix();
}

namespace {

// The cloud the descriptors see: finite points outside the airframe, levelled, downsampled
// (so that the descriptors weigh surfaces, not the scan pattern's density).
std::vector<Vec3> descriptor_cloud(const std::vector<Vec3>& points_body, const Mat3& R_level_body,
                                   const RelocalizerConfig& c) {
  std::vector<Vec3> level;
  level.reserve(points_body.size());
  for (const Vec3& p : points_body) {
    if (p.allFinite() && p.norm() >= c.min_range_m) level.push_back(R_level_body * p);
  }
  if (c.descriptor_voxel_m > 0.0) level = mapping::voxel_downsample(level, c.descriptor_voxel_m);
  return level;
}

// The points of `level` (levelled) not on a horizontal local plane: the ground, which looks
// the same everywhere, removed (points without a plane are kept).
std::vector<Vec3> without_horizontal(const std::vector<Vec3>& level, const RelocalizerConfig& c) {
  mapping::VoxelMapConfig qc;
  qc.voxel_size_m = 1.0;
  qc.max_points_per_voxel = 200;
  qc.min_point_spacing_m = 0.0;
  mapping::VoxelHashMap m(qc);
  m.insert(level);
  mapping::NeighborBuffer nb;
  mapping::PlaneFitConfig pc;
  pc.max_point_distance_m = 2.0 * c.plane_thickness_m;
  const double radius = std::max(0.3, 3.0 * c.descriptor_voxel_m);
  std::vector<Vec3> out;
  out.reserve(level.size());
  for (const Vec3& p : level) {
    if (m.knn(p, 6, radius, nb) >= 5) {
      const mapping::PlaneFit pl = mapping::fit_plane(nb, pc);
      if (pl.valid && std::abs(pl.normal.z()) > c.horizontal_normal_cos) continue;
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace

Keyframe make_keyframe(const std::vector<Vec3>& points_body, const Eigen::Isometry3d& T_world_body,
                       const RelocalizerConfig& config) {
  config.validate();
  EAROL_CHECK(T_world_body.matrix().allFinite(), "make_keyframe: non-finite pose");
  Keyframe kf;
  kf.T_world_body = T_world_body;
  const Mat3 R_world_body = T_world_body.linear();
  kf.R_level_body = level_from_gravity(R_world_body.transpose() * Vec3(0.0, 0.0, -1.0));
  const std::vector<Vec3> level = descriptor_cloud(points_body, kf.R_level_body, config);
  kf.sh = spherical_harmonic_descriptor(
      config.sh_without_ground ? without_horizontal(level, config) : level, config.sh);
  kf.scan_context = make_scan_context(level, config.scan_context);
  return kf;
}

Relocalizer::Relocalizer(const RelocalizerConfig& config, const KeyframeDatabase& keyframes,
                         const mapping::VoxelHashMap& map, FieldOfView fov)
    : config_(config), keyframes_(&keyframes), map_(&map), fov_(std::move(fov)) {
  config_.validate();
}

RelocalizationResult Relocalizer::relocalize(const std::vector<Vec3>& points_body,
                                             const Vec3& gravity_body) const {
  using Status = RelocalizationResult::Status;
  using Reason = RelocalizationResult::Reason;
  using SteadyClock = std::chrono::steady_clock;
  const RelocalizerConfig& c = config_;
  RelocalizationResult result;
  if (keyframes_->empty()) return result;  // kNoKeyframes
  const auto t_start = SteadyClock::now();

  // 1. Level with the gravity estimate.
  const Mat3 R_level_body = level_from_gravity(gravity_body);
  const Vec3 g_unit_body = gravity_body.normalized();
  std::vector<Vec3> scene_body;
  scene_body.reserve(points_body.size());
  for (const Vec3& p : points_body) {
    if (p.allFinite() && p.norm() >= c.min_range_m) scene_body.push_back(p);
  }

  // Registration points (body frame): voxel-downsampled.
  std::vector<Vec3> reg_body = mapping::voxel_downsample(scene_body, c.scan_voxel_m);
  if (static_cast<int>(reg_body.size()) < c.min_inliers) {
    result.status = Status::kTooFewPoints;
    return result;
  }
  // Which registration points are structure: on a local plane of the query (from its
  // neighbours in the query) that is not horizontal. Points without a plane (sparse far
  // returns, vegetation) are not counted as structure: on open ground they are mostly far
  // ground, which matches anywhere.
  std::vector<std::uint8_t> structure(reg_body.size(), 0);
  std::vector<Vec3> normals_body(reg_body.size(), Vec3::Zero());
  // Every registration point before the cap (body frame), also for the view coverage.
  mapping::VoxelMapConfig qc;
  qc.voxel_size_m = 1.0;
  qc.max_points_per_voxel = 64;
  qc.min_point_spacing_m = 0.0;
  mapping::VoxelHashMap query_map(qc);
  query_map.insert(reg_body);
  {
    mapping::NeighborBuffer nb;
    mapping::PlaneFitConfig pc;
    pc.max_point_distance_m = 2.0 * c.plane_thickness_m;
    for (std::size_t i = 0; i < reg_body.size(); ++i) {
      if (query_map.knn(reg_body[i], 6, 2.0 * c.scan_voxel_m + 0.1, nb) < 5) continue;
      const mapping::PlaneFit pl = mapping::fit_plane(nb, pc);
      if (!pl.valid) continue;
      normals_body[i] = pl.normal;
      structure[i] = std::abs((R_level_body * pl.normal).z()) <= c.horizontal_normal_cos;
    }
  }
  // To the cap: with `structure_first`, every structure point up to half the cap (strided
  // beyond), the rest strided from the others; otherwise one uniform stride over all.
  if (static_cast<int>(reg_body.size()) > c.max_registration_points) {
    std::vector<std::size_t> picked;
    const auto stride_into = [&picked](const std::vector<std::size_t>& from, std::size_t n) {
      const double stride = static_cast<double>(from.size()) / std::max<std::size_t>(n, 1);
      for (std::size_t k = 0; k < n && k < from.size(); ++k) {
        picked.push_back(from[static_cast<std::size_t>(k * stride)]);
      }
    };
    const auto cap = static_cast<std::size_t>(c.max_registration_points);
    if (c.structure_first) {
      std::vector<std::size_t> on, off;
      for (std::size_t i = 0; i < reg_body.size(); ++i) (structure[i] ? on : off).push_back(i);
      const std::size_t n_on = std::min(on.size(), cap / 2);
      stride_into(on, n_on);
      stride_into(off, cap - n_on);
    } else {
      std::vector<std::size_t> all(reg_body.size());
      for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
      stride_into(all, cap);
    }
    std::sort(picked.begin(), picked.end());
    std::vector<Vec3> kept_points, kept_normals;
    std::vector<std::uint8_t> kept_structure;
    for (const std::size_t i : picked) {
      kept_points.push_back(reg_body[i]);
      kept_normals.push_back(normals_body[i]);
      kept_structure.push_back(structure[i]);
    }
    reg_body.swap(kept_points);
    normals_body.swap(kept_normals);
    structure.swap(kept_structure);
  }
  // Scoring points (levelled): structure points, strided to the cap (all points when the
  // query has too little structure to score with).
  // The same points (body frame, up to max_free_space_rays of them) are the rays of the
  // free-space check.
  std::vector<Vec3> score_level, rays_body, ray_normals_body;
  {
    std::vector<std::size_t> pool;
    for (std::size_t i = 0; i < reg_body.size(); ++i) {
      if (structure[i]) pool.push_back(i);
    }
    if (static_cast<int>(pool.size()) < c.max_score_points / 2) {
      pool.resize(reg_body.size());
      for (std::size_t i = 0; i < reg_body.size(); ++i) pool[i] = i;
    }
    double stride = std::max(1.0, static_cast<double>(pool.size()) / c.max_score_points);
    for (double k = 0.0; k < static_cast<double>(pool.size()); k += stride) {
      score_level.push_back(R_level_body * reg_body[pool[static_cast<std::size_t>(k)]]);
    }
    // Rays need the normal of their end point's surface.
    std::vector<std::size_t> with_normal;
    for (const std::size_t i : pool) {
      if (!normals_body[i].isZero()) with_normal.push_back(i);
    }
    stride = std::max(1.0, static_cast<double>(with_normal.size()) / c.max_free_space_rays);
    for (double k = 0.0; k < static_cast<double>(with_normal.size()); k += stride) {
      const std::size_t i = with_normal[static_cast<std::size_t>(k)];
      rays_body.push_back(reg_body[i]);
      ray_normals_body.push_back(normals_body[i]);
    }
  }

  // 2. Descriptors, 3. candidates, interleaved by rank.
  const std::vector<Vec3> level = descriptor_cloud(points_body, R_level_body, c);
  const SphericalHarmonicDescriptor sh = spherical_harmonic_descriptor(
      c.sh_without_ground ? without_horizontal(level, c) : level, c.sh);
  const ScanContext sc = make_scan_context(level, c.scan_context);
  result.sh_candidates = keyframes_->nearest_spherical_harmonic(sh, c.sh_candidates);
  result.scan_context_candidates =
      keyframes_->nearest_scan_context(sc, c.scan_context_candidates, c.ring_key_candidates);
  std::vector<int> order;
  for (std::size_t rank = 0;
       rank < std::max(result.sh_candidates.size(), result.scan_context_candidates.size());
       ++rank) {
    for (const auto* list : {&result.scan_context_candidates, &result.sh_candidates}) {
      if (rank < list->size()) {
        const int idx = (*list)[rank].index;
        if (std::find(order.begin(), order.end(), idx) == order.end()) order.push_back(idx);
      }
    }
  }
  result.descriptor_ms = ms_since(t_start);

  // 4. Per candidate: the yaw from the column shift against it, then the coarse search.
  auto t0 = SteadyClock::now();
  const Vec3 origin_level = R_level_body * c.lidar_origin_body;
  struct Start {
    int keyframe;
    Hypothesis center;  ///< from the descriptor
    Hypothesis h;       ///< after the coarse search
  };
  std::vector<Start> starts;
  for (const int idx : order) {
    const Keyframe& kf = (*keyframes_)[static_cast<std::size_t>(idx)];
    const ScanContextMatch m = scan_context_distance(sc, kf.scan_context);
    const Mat3 R_world_level_kf = kf.T_world_body.linear() * kf.R_level_body.transpose();
    // The column shift's yaw and, with `search_flipped_yaw`, the opposite heading (a corridor
    // seen from either end gives nearly the same context at both shifts).
    for (int flip = 0; flip <= (c.search_flipped_yaw ? 1 : 0); ++flip) {
      Hypothesis center;
      center.p_world = kf.T_world_body.translation();
      center.yaw_rad = so3::wrap_angle(yaw_of(R_world_level_kf) + m.yaw_rad + flip * kPi);
      // A neighbour of a keyframe already searched, with nearly the same yaw, starts in the
      // same basin: skip it and spend the time on other places.
      const bool searched = std::any_of(starts.begin(), starts.end(), [&](const Start& st) {
        return (st.center.p_world - center.p_world).head<2>().norm() < c.search_radius_m &&
               std::abs(so3::wrap_angle(st.center.yaw_rad - center.yaw_rad)) <
                   deg_to_rad(3.0 * c.search_yaw_deg);
      });
      if (searched) continue;
      const std::vector<Hypothesis> coarse =
          grid_search(score_level, origin_level, center, c.search_radius_m, c.search_step_m, 0.0,
                      deg_to_rad(c.search_yaw_deg), c.score_radius_m, 1, *map_);
      const std::vector<Hypothesis> fine = grid_search(
          score_level, origin_level, coarse.front(), 0.5 * c.search_step_m, 0.5 * c.search_step_m,
          c.search_z_m, 0.5 * deg_to_rad(c.search_yaw_deg), 0.5 * c.score_radius_m, 1, *map_);
      starts.push_back({idx, center, fine.front()});
    }
  }
  std::stable_sort(starts.begin(), starts.end(),
                   [](const Start& a, const Start& b) { return a.h.score > b.h.score; });
  result.search_ms = ms_since(t0);

  // 5.–6. Register the best-scoring starts (those within `register_score_margin` of the best,
  // at most `max_registrations`) and verify each.
  t0 = SteadyClock::now();
  struct Passed {
    int keyframe;
    Verification v;
    double coverage = 0.0;
    double score = 0.0;
  };
  std::vector<Passed> passed;
  Verification best_rejected;
  best_rejected.inlier_ratio = -1.0;
  int best_rejected_keyframe = -1;
  for (const Start& s : starts) {
    if (result.candidates_tried >= c.max_registrations ||
        s.h.score < starts.front().h.score - c.register_score_margin) {
      break;
    }
    Verification v = register_and_verify(reg_body, structure, rays_body, ray_normals_body,
                                         R_level_body, g_unit_body, s.h, *map_, c);
    ++result.candidates_tried;
    if (v.reason == Reason::kNone) {
      passed.push_back({s.keyframe, v});
    } else if (v.inlier_ratio > best_rejected.inlier_ratio) {
      best_rejected = v;
      best_rejected_keyframe = s.keyframe;
    }
  }
  result.registration_ms = ms_since(t0);

  const auto report = [&](const Verification& v, int keyframe) {
    result.reason = v.reason;
    result.keyframe = keyframe;
    result.inliers = v.inliers;
    result.inlier_ratio = v.inlier_ratio;
    result.structure_inlier_ratio = v.structure_inlier_ratio;
    result.structure_inliers = v.structure_inliers;
    result.free_space_violation = v.free_space_violation;
    result.mean_abs_residual_m = v.mean_abs_residual_m;
    result.constraint = v.constraint;
    result.iterations = v.iterations;
  };
  result.hypotheses_passed = static_cast<int>(passed.size());
  result.status = Status::kRejected;
  if (passed.empty()) {
    report(best_rejected, best_rejected_keyframe);
    result.T_world_body = best_rejected.T_world_body;
    return result;
  }
  // The score that ranks passing poses and decides uniqueness: the structure inlier ratio,
  // plus the view coverage with `rank_by_view_coverage` (both in [0, 1]).
  const bool with_coverage = fov_ && c.rank_by_view_coverage;
  for (Passed& p : passed) {
    p.coverage = with_coverage ? view_coverage(p.v.T_world_body, *map_, query_map, fov_, c) : 0.0;
    p.score = p.v.structure_inlier_ratio + p.coverage;
  }
  std::stable_sort(passed.begin(), passed.end(),
                   [](const Passed& a, const Passed& b) { return a.score > b.score; });
  const Passed& best = passed.front();
  report(best.v, best.keyframe);
  result.T_world_body = best.v.T_world_body;
  for (std::size_t i = 1; i < passed.size(); ++i) {
    const Eigen::Isometry3d& T = passed[i].v.T_world_body;
    const bool distinct =
        (T.translation() - best.v.T_world_body.translation()).norm() > c.distinct_m ||
        so3::log(T.linear().transpose() * best.v.T_world_body.linear()).norm() >
            deg_to_rad(c.distinct_deg);
    if (distinct && best.score - passed[i].score < c.ambiguity_margin) {
      result.reason = Reason::kAmbiguous;
      return result;
    }
  }
  if (c.descriptor_agreement_m > 0.0) {
    // The verified pose must lie near the first choices of one of the descriptors: a pose
    // that only a lower-ranked candidate leads to, far from the first choices, is more
    // often a look-alike place than the right one.
    bool agrees = false;
    for (const auto* list : {&result.scan_context_candidates, &result.sh_candidates}) {
      for (std::size_t k = 0;
           k < list->size() && k < static_cast<std::size_t>(c.descriptor_agreement_rank); ++k) {
        const Keyframe& top = (*keyframes_)[static_cast<std::size_t>((*list)[k].index)];
        agrees =
            agrees || (top.T_world_body.translation() - best.v.T_world_body.translation()).norm() <=
                          c.descriptor_agreement_m;
      }
    }
    if (!agrees) {
      result.reason = Reason::kDisagreesWithDescriptors;
      return result;
    }
  }
  // View coverage of the unique best pose (after uniqueness: a look-alike that passes the
  // geometric checks still makes the query ambiguous, whatever its coverage).
  if (fov_) {
    result.view_coverage = with_coverage
                               ? best.coverage
                               : view_coverage(best.v.T_world_body, *map_, query_map, fov_, c);
    if (result.view_coverage < c.min_view_coverage) {
      result.reason = Reason::kViewNotCovered;
      return result;
    }
  }
  result.status = Status::kAccepted;
  return result;
}

}  // namespace earol::lio
