#include "earol/lio/degeneracy.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "earol/core/odometry_state.hpp"

namespace earol::lio {

double eigenvalue_entropy(const Vec3& gamma) {
  double h = 0.0;
  for (int i = 0; i < 3; ++i)
    if (gamma(i) > 0.0) h -= gamma(i) * std::log(gamma(i));
  return h;
}

namespace {
void analyse_block(const Mat3& block, int offset, double h_th, double g_th, double lambda,
                   double min_info, double& entropy, Vec3& gamma, DegeneracyResult& out) {
  Eigen::SelfAdjointEigenSolver<Mat3> es;
  es.computeDirect(0.5 * (block + block.transpose()));
  const Vec3 ev = es.eigenvalues().cwiseMax(0.0);
  const double sum = ev.sum();
  gamma = sum > 0.0 ? Vec3(ev / sum) : Vec3::Zero();
  entropy = sum > 0.0 ? eigenvalue_entropy(gamma) : 0.0;
  if (sum > 0.0 && entropy >= h_th) return;
  for (int i = 0; i < 3; ++i) {
    if (sum > 0.0 && (gamma(i) >= g_th || ev(i) >= min_info)) continue;
    Vec6 d = Vec6::Zero();
    d.segment<3>(offset) = es.eigenvectors().col(i);
    out.directions.push_back(d);
    out.P_degen += d * d.transpose();
    out.damping += lambda * std::max(ev(2), 1.0) * d * d.transpose();
  }
}
}  // namespace

DegeneracyResult detect_degeneracy(const Mat6& information, const DegeneracyOptions& o) {
  DegeneracyResult r;
  analyse_block(information.topLeftCorner<3, 3>(), 0, o.entropy_threshold, o.gamma_threshold,
                o.lambda, 1.0 / (o.max_std_translation_m * o.max_std_translation_m),
                r.entropy_translation, r.gamma_translation, r);
  analyse_block(information.bottomRightCorner<3, 3>(), 3, o.entropy_threshold,
                o.gamma_threshold, o.lambda, 1.0 / (o.max_std_rotation_rad * o.max_std_rotation_rad),
                r.entropy_rotation, r.gamma_rotation, r);
  return r;
}

unsigned degenerate_axes(const std::vector<Vec6>& directions, const Mat3& R_body_translation,
                         const Mat3& R_body_rotation) {
  // Eigenvectors of a repeated eigenvalue are arbitrary within their subspace, so an axis is
  // named when more than half of it lies in the degenerate subspace of its block.
  Mat3 P_t = Mat3::Zero(), P_r = Mat3::Zero();
  for (const Vec6& d : directions) {
    const Vec3 t = R_body_translation * d.head<3>();
    const Vec3 r = R_body_rotation * d.tail<3>();
    P_t += t * t.transpose();
    P_r += r * r.transpose();
  }
  unsigned axes = 0;
  for (int i = 0; i < 3; ++i) {
    if (P_t(i, i) > 0.5) axes |= 1u << i;
    if (P_r(i, i) > 0.5) axes |= 1u << (i + 3);
  }
  return axes;
}

}  // namespace earol::lio
