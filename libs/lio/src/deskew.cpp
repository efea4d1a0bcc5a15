#include "earol/lio/deskew.hpp"

#include <algorithm>

#include "earol/core/error.hpp"

namespace earol::lio {

Vec3 bezier_through(double t0, const Vec3& y0, double t1, const Vec3& y1, double t2,
                    const Vec3& y2, double t) {
  const double span = t2 - t0;
  const double mu_m = (t1 - t0) / span;
  const double mu = (t - t0) / span;
  // Control point that makes B(μ_m) = y1: C = (y1 − (1−μ_m)² y0 − μ_m² y2) / (2 μ_m (1−μ_m)).
  const Vec3 c = (y1 - (1.0 - mu_m) * (1.0 - mu_m) * y0 - mu_m * mu_m * y2) /
                 (2.0 * mu_m * (1.0 - mu_m));
  return (1.0 - mu) * (1.0 - mu) * y0 + 2.0 * mu * (1.0 - mu) * c + mu * mu * y2;
}

namespace {

void push_node(std::vector<MotionNode>& nodes, double t, const Mat3& R, const Vec3& p,
               const Vec3& v, const Vec3& omega, const Vec3& a_world) {
  MotionNode n;
  n.t_s = t;
  n.R_world_imu = R;
  n.p_world_imu = p;
  n.v_world = v;
  n.omega_imu = omega;
  n.a_world = a_world;
  nodes.push_back(n);
}

}  // namespace

namespace {

/// The samples the Bézier curves pass through: every sample except those closer than a
/// quarter of the median spacing to the previously kept one. The segment's ends are
/// interpolated at the scan boundaries and can fall within microseconds of a real sample;
/// a triple with such a middle makes the interpolating control point blow up
/// (C ∝ 1/(2μ_m(1−μ_m)), μ_m → 0).
void curve_samples(const std::vector<ImuSample>& imu, std::vector<std::size_t>& keep) {
  keep.clear();
  std::vector<double> gaps;
  gaps.reserve(imu.size());
  for (std::size_t k = 0; k + 1 < imu.size(); ++k) {
    const double dt = imu[k + 1].stamp_s - imu[k].stamp_s;
    if (dt > 0.0) gaps.push_back(dt);
  }
  if (gaps.empty()) return;
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  const double min_gap = 0.25 * gaps[gaps.size() / 2];
  keep.push_back(0);
  for (std::size_t k = 1; k < imu.size(); ++k) {
    if (imu[k].stamp_s - imu[keep.back()].stamp_s >= min_gap) keep.push_back(k);
  }
}

}  // namespace

void build_motion_table(const std::vector<ImuSample>& imu, const NavState& x0, bool bezier,
                        int substeps, std::vector<MotionNode>& nodes) {
  EAROL_CHECK(imu.size() >= 2, "deskew needs at least two IMU samples, got " << imu.size());
  nodes.clear();
  Mat3 R = x0.R_world_imu;
  Vec3 p = x0.p_world_imu;
  Vec3 v = x0.v_world;
  const std::size_t n = imu.size();
  std::vector<std::size_t> curve;
  if (bezier) curve_samples(imu, curve);
  const bool use_bezier = curve.size() >= 3;
  std::size_t j = 0;  // curve interval [curve[j], curve[j+1]] holding the current time
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double t_a = imu[k].stamp_s;
    const double t_b = imu[k + 1].stamp_s;
    const double dt = t_b - t_a;
    if (dt <= 0.0) continue;
    if (!use_bezier) {
      // FAST-LIO2: the mean of the interval's two samples, held constant.
      const Vec3 omega = 0.5 * (imu[k].gyro_imu + imu[k + 1].gyro_imu) - x0.bias_gyro;
      const Vec3 acc = 0.5 * (imu[k].acc_imu + imu[k + 1].acc_imu) - x0.bias_acc;
      const Vec3 a_world = R * acc + x0.gravity_world;
      push_node(nodes, t_a, R, p, v, omega, a_world);
      p += v * dt + 0.5 * a_world * dt * dt;
      v += a_world * dt;
      R = so3::normalized(R * so3::exp(omega * dt));
      continue;
    }
    const double h = dt / substeps;
    for (int s = 0; s < substeps; ++s) {
      const double t0 = t_a + s * h;
      const double tm = t0 + 0.5 * h;
      while (j + 2 < curve.size() && imu[curve[j + 1]].stamp_s <= tm) ++j;
      // The triple this time belongs to: (j0, j0+1, j0+2) of the curve samples with j0
      // even, the last triple shifted back when the count is odd, so every sample is used.
      std::size_t j0 = j - (j % 2);
      if (j0 + 2 >= curve.size()) j0 = curve.size() - 3;
      const ImuSample& s0 = imu[curve[j0]];
      const ImuSample& s1 = imu[curve[j0 + 1]];
      const ImuSample& s2 = imu[curve[j0 + 2]];
      const Vec3 omega =
          bezier_through(s0.stamp_s, s0.gyro_imu, s1.stamp_s, s1.gyro_imu, s2.stamp_s,
                         s2.gyro_imu, tm) - x0.bias_gyro;
      const Vec3 acc = bezier_through(s0.stamp_s, s0.acc_imu, s1.stamp_s, s1.acc_imu,
                                      s2.stamp_s, s2.acc_imu, tm) - x0.bias_acc;
      // Midpoint rule: the specific force is rotated with the attitude at the step's middle.
      const Mat3 R_mid = R * so3::exp(omega * (0.5 * h));
      const Vec3 a_world = R_mid * acc + x0.gravity_world;
      push_node(nodes, t0, R, p, v, omega, a_world);
      p += v * h + 0.5 * a_world * h * h;
      v += a_world * h;
      R = so3::normalized(R * so3::exp(omega * h));
    }
  }
  // Closing node at the last sample; it holds the last motion for extrapolation.
  const Vec3 omega_last = nodes.empty() ? Vec3(imu.back().gyro_imu - x0.bias_gyro)
                                        : nodes.back().omega_imu;
  const Vec3 a_last = nodes.empty() ? Vec3(R * (imu.back().acc_imu - x0.bias_acc) +
                                           x0.gravity_world)
                                    : nodes.back().a_world;
  push_node(nodes, imu.back().stamp_s, R, p, v, omega_last, a_last);
}

namespace {
/// The node that holds at t: the last with t_j ≤ t (the first when t precedes the table).
std::size_t node_at(const std::vector<MotionNode>& nodes, double t_s) {
  const auto it = std::upper_bound(nodes.begin(), nodes.end(), t_s,
                                   [](double t, const MotionNode& n) { return t < n.t_s; });
  return it == nodes.begin() ? 0 : static_cast<std::size_t>(it - nodes.begin()) - 1;
}

void pose_from_node(const MotionNode& n, double t_s, Mat3& R_world_imu, Vec3& p_world_imu) {
  const double dt = t_s - n.t_s;
  R_world_imu = n.R_world_imu * so3::exp(n.omega_imu * dt);
  p_world_imu = n.p_world_imu + n.v_world * dt + 0.5 * n.a_world * dt * dt;
}
}  // namespace

void pose_at(const std::vector<MotionNode>& nodes, double t_s, Mat3& R_world_imu,
             Vec3& p_world_imu) {
  EAROL_ASSERT(!nodes.empty());
  pose_from_node(nodes[node_at(nodes, t_s)], t_s, R_world_imu, p_world_imu);
}

void deskew_points(const std::vector<MotionNode>& nodes, double t_end_s,
                   const std::vector<double>& t_s, std::vector<Vec3>& p_imu) {
  EAROL_CHECK(t_s.size() == p_imu.size(), "deskew: " << t_s.size() << " stamps for "
                                                     << p_imu.size() << " points");
  EAROL_ASSERT(!nodes.empty());
  Mat3 R_end;
  Vec3 p_end;
  pose_at(nodes, t_end_s, R_end, p_end);
  const Mat3 R_end_T = R_end.transpose();
  // Each node's motion expressed in the end frame once, so that a point at τ = t_j + dt is
  //   R_endᵀ(R_j Exp(ω_j dt) p + p_j + v_j dt + ½ a_j dt² − p_end)
  //   = A_j Exp(ω_j dt) p + b_j + c_j dt + d_j dt²,
  // with only the rotation of the point itself left per point.
  struct InEnd {
    Mat3 A;
    Vec3 b, c, d;
  };
  std::vector<InEnd> in_end(nodes.size());
  for (std::size_t j = 0; j < nodes.size(); ++j) {
    const MotionNode& n = nodes[j];
    in_end[j] = InEnd{R_end_T * n.R_world_imu, R_end_T * (n.p_world_imu - p_end),
                      R_end_T * n.v_world, 0.5 * (R_end_T * n.a_world)};
  }
  // Scans arrive in time order, so the node of the previous point usually holds for the
  // next one too; the search runs only when the time leaves its interval.
  std::size_t j = 0;
  for (std::size_t i = 0; i < p_imu.size(); ++i) {
    const double t = t_s[i];
    const bool in_interval = (j == 0 || nodes[j].t_s <= t) &&
                             (j + 1 == nodes.size() || t < nodes[j + 1].t_s);
    if (!in_interval) j = node_at(nodes, t);
    const double dt = t - nodes[j].t_s;
    const InEnd& e = in_end[j];
    p_imu[i] = e.A * so3::rotate(nodes[j].omega_imu * dt, p_imu[i]) + e.b + dt * (e.c + dt * e.d);
  }
}

}  // namespace earol::lio
