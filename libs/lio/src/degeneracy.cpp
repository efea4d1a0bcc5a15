#include "earol/lio/degeneracy.hpp"

#include <Eigen/Cholesky>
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

/// S = A − B C⁻¹ Bᵀ: the information of one block with the other block free. C is made
/// invertible by a relative floor (a C without information leaves A as it is along it).
Mat3 schur_complement(const Mat3& A, const Mat3& B, const Mat3& C) {
  const double floor = 1e-12 * std::max(C.trace(), 1e-300);
  const Mat3 C_reg = 0.5 * (C + C.transpose()) + floor * Mat3::Identity();
  const Mat3 S = A - B * C_reg.ldlt().solve(B.transpose());
  return 0.5 * (S + S.transpose());
}

/// One block: entropy of the normalised eigenvalues, then the degenerate eigenvectors (γ
/// below θ_th and the normalised information below its floor), embedded at `offset`. A block
/// whose whole information is below the floors has no meaningful γ: all of its weak
/// directions are degenerate.
void analyse_block(const Mat3& block, int offset, double weight_sum, const DegeneracyOptions& o,
                   double min_info, double& entropy, Vec3& gamma, Vec3& info,
                   DegeneracyResult& out) {
  Eigen::SelfAdjointEigenSolver<Mat3> es;
  es.computeDirect(block);
  const Vec3 ev = es.eigenvalues().cwiseMax(0.0);
  info = ev;
  const double sum = ev.sum();
  gamma = sum > 0.0 ? Vec3(ev / sum) : Vec3::Zero();
  entropy = sum > 0.0 ? eigenvalue_entropy(gamma) : 0.0;
  const bool weak_block = sum < 3.0 * min_info;
  if (!weak_block && entropy >= o.entropy_threshold) return;
  for (int i = 0; i < 3; ++i) {
    if (ev(i) >= min_info || (!weak_block && gamma(i) >= o.gamma_threshold)) continue;
    Vec6 d = Vec6::Zero();
    d.segment<3>(offset) = es.eigenvectors().col(i);
    out.directions.push_back(d);
    out.P_degen += d * d.transpose();
    // λ relative to the block's largest eigenvalue, back in the units of HᵀWH.
    out.damping += o.lambda * std::max(ev(2) * weight_sum, 1.0) * d * d.transpose();
  }
}

}  // namespace

DegeneracyResult detect_degeneracy(const Mat6& information, double weight_sum,
                                   const DegeneracyOptions& o) {
  DegeneracyResult r;
  // Per unit weight: the same geometry seen through more (or duplicated) points is the same
  // geometry. Each translation row is a unit normal, so the translation block's trace is at
  // most 1; the rotation block's is the mean squared lever arm [m²].
  const Mat6 I = weight_sum > 0.0 ? Mat6(information / weight_sum) : Mat6::Zero();
  const Mat3 I_tt = I.topLeftCorner<3, 3>(), I_rr = I.bottomRightCorner<3, 3>();
  const Mat3 I_tr = I.topRightCorner<3, 3>();
  // Schur complements: what constrains translation when the rotation is free, and back
  // (a corridor wall seen on one side only couples a sideways shift with a yaw).
  const Mat3 S_t = schur_complement(I_tt, I_tr, I_rr);
  const Mat3 S_r = schur_complement(I_rr, I_tr.transpose(), I_tt);
  analyse_block(S_t, 0, weight_sum, o, o.min_info_translation, r.entropy_translation,
                r.gamma_translation, r.info_translation, r);
  analyse_block(S_r, 3, weight_sum, o, o.min_info_rotation_m2, r.entropy_rotation, r.gamma_rotation,
                r.info_rotation, r);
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
