#include "earol/lio/point_to_plane.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace earol::lio {

namespace {
bool finish_fit(const Mat3& cov, const Vec3& centroid, double max_eig_ratio, PlaneFit& out) {
  Eigen::SelfAdjointEigenSolver<Mat3> es;
  es.computeDirect(cov);
  const Vec3 ev = es.eigenvalues();
  if (!(ev(1) > 0.0) || !std::isfinite(ev(2))) return false;  // collinear or degenerate
  if (ev(0) > max_eig_ratio * ev(1)) return false;            // no dominant plane
  out.normal = es.eigenvectors().col(0).normalized();
  out.centroid = centroid;
  out.covariance = cov;
  out.eigenvalues[0] = std::max(0.0, ev(0));
  out.eigenvalues[1] = ev(1);
  out.eigenvalues[2] = ev(2);
  return true;
}
}  // namespace

bool fit_plane(const Vec3* points, int n, double max_thickness_m, PlaneFit& out) {
  if (n < 3) return false;
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < n; ++i) c += points[i];
  c /= n;
  Mat3 cov = Mat3::Zero();
  for (int i = 0; i < n; ++i) {
    const Vec3 d = points[i] - c;
    cov.noalias() += d * d.transpose();
  }
  cov /= n;
  if (!finish_fit(cov, c, 0.25, out)) return false;
  for (int i = 0; i < n; ++i) {
    if (std::abs(out.normal.dot(points[i] - c)) > max_thickness_m) return false;
  }
  return true;
}

bool fit_plane_from_moments(double count, const Vec3& sum, const Mat3& sum_outer,
                            double max_thickness_m, PlaneFit& out) {
  if (count < 5.0) return false;
  const Vec3 c = sum / count;
  const Mat3 cov = sum_outer / count - c * c.transpose();
  if (!finish_fit(cov, c, 0.1, out)) return false;
  // Thickness from the spread along the normal (2σ within the allowed half-thickness).
  return 2.0 * std::sqrt(out.eigenvalues[0]) <= max_thickness_m;
}

}  // namespace earol::lio
