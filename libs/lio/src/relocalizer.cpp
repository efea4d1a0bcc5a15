#include "earol/lio/relocalizer.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"
#include "earol/lio/ieskf.hpp"
#include "earol/lio/registration.hpp"
#include "earol/mapping/voxel_filter.hpp"

namespace earol::lio {

namespace {

double yaw_of(const Mat3& R) { return std::atan2(R(1, 0), R(0, 0)); }

// One pose hypothesis of the coarse search: the levelled query placed at p with heading yaw.
struct Hypothesis {
  Vec3 p_world = Vec3::Zero();
  double yaw_rad = 0.0;
  double score = -1.0;  ///< fraction of scored points with a map point near
};

double score_hypothesis(const std::vector<Vec3>& points_level, const Vec3& p_world, double yaw_rad,
                        const mapping::VoxelHashMap& map, double radius_m,
                        mapping::NeighborBuffer& nb) {
  const Mat3 R = so3::rot_z(yaw_rad);
  int hits = 0;
  for (const Vec3& p : points_level) {
    if (map.knn(R * p + p_world, 1, radius_m, nb) > 0) ++hits;
  }
  return points_level.empty() ? 0.0 : static_cast<double>(hits) / points_level.size();
}

// The grid of hypotheses around `center` (offsets −n…n steps horizontally, −1…1 vertically
// and in yaw), best first; the `keep` best are returned.
std::vector<Hypothesis> grid_search(const std::vector<Vec3>& points_level, const Hypothesis& center,
                                    double radius_m, double step_m, double z_m, double yaw_step_rad,
                                    double score_radius_m, int keep,
                                    const mapping::VoxelHashMap& map) {
  mapping::NeighborBuffer nb;
  const int n = static_cast<int>(std::floor(radius_m / step_m + 1e-9));
  std::vector<Hypothesis> all;
  all.reserve(static_cast<std::size_t>((2 * n + 1) * (2 * n + 1) * 9));
  for (int dyaw = -1; dyaw <= 1; ++dyaw) {
    for (int iz = -1; iz <= 1; ++iz) {
      for (int ix = -n; ix <= n; ++ix) {
        for (int iy = -n; iy <= n; ++iy) {
          Hypothesis h;
          h.p_world = center.p_world + Vec3(ix * step_m, iy * step_m, iz * z_m);
          h.yaw_rad = center.yaw_rad + dyaw * yaw_step_rad;
          h.score = score_hypothesis(points_level, h.p_world, h.yaw_rad, map, score_radius_m, nb);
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
  double mean_abs_residual_m = 0.0;
  double constraint = 0.0;
  int iterations = 0;
};

Verification register_and_verify(const std::vector<Vec3>& points_body, const Mat3& R_level_body,
                                 const Vec3& gravity_unit_body, const Hypothesis& start,
                                 const mapping::VoxelHashMap& map, const RelocalizerConfig& c) {
  using Reason = RelocalizationResult::Reason;
  MatchOptions opt;
  opt.num_neighbors = c.num_neighbors;
  opt.max_neighbor_dist_m = c.max_neighbor_dist_m;
  opt.plane_thickness_m = c.plane_thickness_m;
  opt.robust_scale_m = c.robust_scale_m;
  opt.lidar_origin_imu = Vec3::Zero();

  NavState x;
  x.p_world_imu = start.p_world;
  x.R_world_imu = so3::rot_z(start.yaw_rad) * R_level_body;
  const NavState x_start = x;
  // A flat prior: the iterated update of the LIO becomes Gauss–Newton on the pose.
  Mat18 P = Mat18::Identity() * 1e-6;
  P.topLeftCorner<6, 6>() = Mat6::Identity() * 1e4;
  MatchCache cache;
  const IeskfResult r = iterated_update(
      x, P, c.max_iterations, c.convergence_eps, c.min_inliers,
      [&](const NavState& xi, LinearizedMeasurement& lin) {
        linearize_point_to_plane(xi, points_body, map, nullptr, opt, true, cache, lin);
        return lin.num_matches > 0;
      },
      [](const LinearizedMeasurement&) { return Mat6::Zero(); });

  Verification v;
  v.iterations = r.iterations;
  v.T_world_body.linear() = x.R_world_imu;
  v.T_world_body.translation() = x.p_world_imu;
  if (r.status != IeskfResult::Status::kConverged) return v;

  // The matches at the converged pose (planes searched again there).
  LinearizedMeasurement lin;
  const MatchStats st = linearize_point_to_plane(x, points_body, map, nullptr, opt, true, cache, lin);
  for (std::size_t i = 0; i < points_body.size(); ++i) {
    if (!cache.ok[i]) continue;
    const PlaneFit& pl = cache.planes[i];
    const double res = pl.normal.dot(x.R_world_imu * points_body[i] + x.p_world_imu - pl.centroid);
    if (std::abs(res) <= c.inlier_distance_m) ++v.inliers;
  }
  v.inlier_ratio = static_cast<double>(v.inliers) / std::max<std::size_t>(points_body.size(), 1);
  v.mean_abs_residual_m = st.mean_abs_residual_m;
  const Mat3 H_tt = lin.HtWH.topLeftCorner<3, 3>();
  const double trace = H_tt.trace();
  if (trace > 0.0) {
    v.constraint = Eigen::SelfAdjointEigenSolver<Mat3>(H_tt / trace, Eigen::EigenvaluesOnly)
                       .eigenvalues()
                       .minCoeff();
  }
  if (v.inliers < c.min_inliers || v.inlier_ratio < c.min_inlier_ratio) {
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
  v.reason = Reason::kNone;
  return v;
}

}  // namespace

void RelocalizerConfig::validate() const {
  sh.validate();
  scan_context.validate();
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  EAROL_CHECK(sh_candidates >= 0 && scan_context_candidates >= 0 &&
                  sh_candidates + scan_context_candidates >= 1,
              "reloc: sh_candidates and scan_context_candidates must be >= 0 with a positive sum, got "
                  << sh_candidates << " and " << scan_context_candidates);
  EAROL_CHECK(ring_key_candidates >= 0, "reloc.ring_key_candidates must be >= 0, got " << ring_key_candidates);
  EAROL_CHECK(std::isfinite(min_range_m) && min_range_m >= 0.0,
              "reloc.min_range_m must be >= 0, got " << min_range_m);
  EAROL_CHECK(positive(scan_voxel_m), "reloc.scan_voxel_m must be positive, got " << scan_voxel_m);
  EAROL_CHECK(max_registration_points >= 10,
              "reloc.max_registration_points must be >= 10, got " << max_registration_points);
  EAROL_CHECK(max_score_points >= 10, "reloc.max_score_points must be >= 10, got " << max_score_points);
  EAROL_CHECK(std::isfinite(search_radius_m) && search_radius_m >= 0.0,
              "reloc.search_radius_m must be >= 0, got " << search_radius_m);
  EAROL_CHECK(positive(search_step_m), "reloc.search_step_m must be positive, got " << search_step_m);
  EAROL_CHECK(std::isfinite(search_z_m) && search_z_m >= 0.0, "reloc.search_z_m must be >= 0, got " << search_z_m);
  EAROL_CHECK(std::isfinite(search_yaw_deg) && search_yaw_deg >= 0.0,
              "reloc.search_yaw_deg must be >= 0, got " << search_yaw_deg);
  EAROL_CHECK(positive(score_radius_m), "reloc.score_radius_m must be positive, got " << score_radius_m);
  EAROL_CHECK(refine_hypotheses >= 1, "reloc.refine_hypotheses must be >= 1, got " << refine_hypotheses);
  EAROL_CHECK(max_iterations >= 1, "reloc.max_iterations must be >= 1, got " << max_iterations);
  EAROL_CHECK(positive(convergence_eps), "reloc.convergence_eps must be positive, got " << convergence_eps);
  EAROL_CHECK(num_neighbors >= 3 && num_neighbors <= mapping::kMaxNeighbors,
              "reloc.num_neighbors must be in [3, " << mapping::kMaxNeighbors << "], got " << num_neighbors);
  EAROL_CHECK(positive(max_neighbor_dist_m), "reloc.max_neighbor_dist_m must be positive, got " << max_neighbor_dist_m);
  EAROL_CHECK(positive(plane_thickness_m), "reloc.plane_thickness_m must be positive, got " << plane_thickness_m);
  EAROL_CHECK(std::isfinite(robust_scale_m) && robust_scale_m >= 0.0,
              "reloc.robust_scale_m must be >= 0, got " << robust_scale_m);
  EAROL_CHECK(positive(inlier_distance_m), "reloc.inlier_distance_m must be positive, got " << inlier_distance_m);
  EAROL_CHECK(min_inliers >= 1, "reloc.min_inliers must be >= 1, got " << min_inliers);
  EAROL_CHECK(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0,
              "reloc.min_inlier_ratio must be in [0, 1], got " << min_inlier_ratio);
  EAROL_CHECK(positive(max_mean_residual_m), "reloc.max_mean_residual_m must be positive, got " << max_mean_residual_m);
  EAROL_CHECK(min_constraint >= 0.0 && min_constraint <= 1.0 / 3.0,
              "reloc.min_constraint must be in [0, 1/3], got " << min_constraint);
  EAROL_CHECK(positive(max_tilt_deg), "reloc.max_tilt_deg must be positive, got " << max_tilt_deg);
  EAROL_CHECK(positive(max_correction_m), "reloc.max_correction_m must be positive, got " << max_correction_m);
  EAROL_CHECK(positive(max_correction_deg), "reloc.max_correction_deg must be positive, got " << max_correction_deg);
}

const char* to_string(RelocalizationResult::Reason reason) {
  using R = RelocalizationResult::Reason;
  switch (reason) {
    case R::kNone: return "none";
    case R::kNotConverged: return "not_converged";
    case R::kTooFewInliers: return "too_few_inliers";
    case R::kLargeResidual: return "large_residual";
    case R::kUnconstrained: return "unconstrained";
    case R::kInconsistentTilt: return "inconsistent_tilt";
    case R::kLargeCorrection: return "large_correction";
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

Keyframe make_keyframe(const std::vector<Vec3>& points_body, const Eigen::Isometry3d& T_world_body,
                       const RelocalizerConfig& config) {
  config.validate();
  EAROL_CHECK(T_world_body.matrix().allFinite(), "make_keyframe: non-finite pose");
  Keyframe kf;
  kf.T_world_body = T_world_body;
  const Mat3 R_world_body = T_world_body.linear();
  kf.R_level_body = level_from_gravity(R_world_body.transpose() * Vec3(0.0, 0.0, -1.0));
  std::vector<Vec3> level;
  level.reserve(points_body.size());
  for (const Vec3& p : points_body) {
    if (p.allFinite() && p.norm() >= config.min_range_m) level.push_back(kf.R_level_body * p);
  }
  kf.sh = spherical_harmonic_descriptor(level, config.sh);
  kf.scan_context = make_scan_context(level, config.scan_context);
  return kf;
}

Relocalizer::Relocalizer(const RelocalizerConfig& config, const KeyframeDatabase& keyframes,
                         const mapping::VoxelHashMap& map)
    : config_(config), keyframes_(&keyframes), map_(&map) {
  config_.validate();
}

RelocalizationResult Relocalizer::relocalize(const std::vector<Vec3>& points_body,
                                             const Vec3& gravity_body) const {
  using Status = RelocalizationResult::Status;
  const RelocalizerConfig& c = config_;
  RelocalizationResult result;
  if (keyframes_->empty()) return result;  // kNoKeyframes

  // 1. Level with the gravity estimate.
  const Mat3 R_level_body = level_from_gravity(gravity_body);
  const Vec3 g_unit_body = gravity_body.normalized();
  // The scene: finite points outside the airframe.
  std::vector<Vec3> scene_body, level;
  scene_body.reserve(points_body.size());
  level.reserve(points_body.size());
  for (const Vec3& p : points_body) {
    if (!p.allFinite() || p.norm() < c.min_range_m) continue;
    scene_body.push_back(p);
    level.push_back(R_level_body * p);
  }

  // Registration points (body frame) and scoring points (levelled): voxel-downsampled, then
  // a uniform stride down to the caps.
  mapping::VoxelDownsampler down;
  std::vector<Vec3> reg_body;
  down.apply(scene_body, c.scan_voxel_m, reg_body);
  if (static_cast<int>(reg_body.size()) < c.min_inliers) {
    result.status = Status::kTooFewPoints;
    return result;
  }
  const auto strided = [](const std::vector<Vec3>& in, int cap) {
    if (static_cast<int>(in.size()) <= cap) return in;
    std::vector<Vec3> out;
    out.reserve(static_cast<std::size_t>(cap));
    const double stride = static_cast<double>(in.size()) / cap;
    for (int i = 0; i < cap; ++i) out.push_back(in[static_cast<std::size_t>(i * stride)]);
    return out;
  };
  reg_body = strided(reg_body, c.max_registration_points);
  std::vector<Vec3> score_level = strided(reg_body, c.max_score_points);
  for (Vec3& p : score_level) p = R_level_body * p;

  // 2. Descriptors, 3. candidates.
  const SphericalHarmonicDescriptor sh = spherical_harmonic_descriptor(level, c.sh);
  const ScanContext sc = make_scan_context(level, c.scan_context);
  result.sh_candidates = keyframes_->nearest_spherical_harmonic(sh, c.sh_candidates);
  result.scan_context_candidates =
      keyframes_->nearest_scan_context(sc, c.scan_context_candidates, c.ring_key_candidates);
  std::vector<int> order;
  for (std::size_t rank = 0;
       rank < std::max(result.sh_candidates.size(), result.scan_context_candidates.size()); ++rank) {
    for (const auto* list : {&result.scan_context_candidates, &result.sh_candidates}) {
      if (rank < list->size()) {
        const int idx = (*list)[rank].index;
        if (std::find(order.begin(), order.end(), idx) == order.end()) order.push_back(idx);
      }
    }
  }

  result.status = Status::kRejected;
  result.reason = RelocalizationResult::Reason::kNotConverged;
  double best_rejected_ratio = -1.0;
  for (const int idx : order) {
    const Keyframe& kf = (*keyframes_)[static_cast<std::size_t>(idx)];
    // 4. Yaw from the column shift against this keyframe; the keyframe's levelled heading.
    const ScanContextMatch m = scan_context_distance(sc, kf.scan_context);
    const Mat3 R_world_level_kf = kf.T_world_body.linear() * kf.R_level_body.transpose();
    Hypothesis center;
    center.p_world = kf.T_world_body.translation();
    center.yaw_rad = yaw_of(R_world_level_kf) + m.yaw_rad;
    const std::vector<Hypothesis> coarse =
        grid_search(score_level, center, c.search_radius_m, c.search_step_m, c.search_z_m,
                    deg_to_rad(c.search_yaw_deg), c.score_radius_m, 1, *map_);
    std::vector<Hypothesis> fine =
        grid_search(score_level, coarse.front(), 0.5 * c.search_step_m, 0.5 * c.search_step_m,
                    0.5 * c.search_z_m, 0.5 * deg_to_rad(c.search_yaw_deg), 0.5 * c.score_radius_m,
                    c.refine_hypotheses, *map_);
    // 5.–6. Register the best hypotheses and verify.
    for (const Hypothesis& h : fine) {
      const Verification v = register_and_verify(reg_body, R_level_body, g_unit_body, h, *map_, c);
      ++result.candidates_tried;
      if (v.reason == RelocalizationResult::Reason::kNone || v.inlier_ratio > best_rejected_ratio) {
        result.reason = v.reason;
        result.keyframe = idx;
        result.inliers = v.inliers;
        result.inlier_ratio = v.inlier_ratio;
        result.mean_abs_residual_m = v.mean_abs_residual_m;
        result.constraint = v.constraint;
        result.iterations = v.iterations;
        best_rejected_ratio = v.inlier_ratio;
      }
      if (v.reason == RelocalizationResult::Reason::kNone) {
        result.status = Status::kAccepted;
        result.T_world_body = v.T_world_body;
        return result;
      }
    }
  }
  return result;
}

}  // namespace earol::lio
