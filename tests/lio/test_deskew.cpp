// Deskew: the Bézier curve reproduces a quadratic angular-rate profile exactly, both motion
// tables undo the motion of points seen from a moving sensor, and on a fast rotation with a
// varying rate the Bézier table leaves smaller point-to-plane residuals than the baseline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "earol/lio/deskew.hpp"

namespace earol::lio {
namespace {

Vec3 quadratic_rate(double t) {
  return Vec3(0.2 + 1.5 * t - 4.0 * t * t, -0.5 + 3.0 * t * t, 0.8 - 2.0 * t + 6.0 * t * t);
}

TEST(Bezier, ReproducesQuadraticRateExactly) {
  // Unequal spacing too: the control point is chosen for the actual middle time.
  for (const double tm : {0.005, 0.0061}) {
    const double t0 = 0.0, t2 = 0.01;
    for (int i = 0; i <= 20; ++i) {
      const double t = t0 + (t2 - t0) * i / 20.0;
      const Vec3 b = bezier_through(t0, quadratic_rate(t0), tm, quadratic_rate(tm), t2,
                                    quadratic_rate(t2), t);
      EXPECT_LT((b - quadratic_rate(t)).norm(), 1e-12) << "t = " << t;
    }
  }
  // The piecewise-constant baseline cannot: its held mean differs from the midpoint rate.
  const Vec3 mean = 0.5 * (quadratic_rate(0.0) + quadratic_rate(0.01));
  EXPECT_GT((mean - quadratic_rate(0.005)).norm(), 1e-5);
}

/// Samples of a motion with quadratic yaw rate about z, at rest in translation.
std::vector<ImuSample> quadratic_yaw_imu(double t_end, double dt, const Vec3& g) {
  std::vector<ImuSample> imu;
  for (double t = 0.0; t <= t_end + 1e-9; t += dt) {
    ImuSample s;
    s.stamp_s = t;
    s.gyro_imu = Vec3(0.0, 0.0, 2.0 + 30.0 * t - 200.0 * t * t);
    s.acc_imu = -g;  // level, so the specific force is −g in the IMU frame
    imu.push_back(s);
  }
  return imu;
}

double yaw_integral(double t) { return 2.0 * t + 15.0 * t * t - 200.0 / 3.0 * t * t * t; }

TEST(Bezier, RotationFollowsQuadraticYawRate) {
  const Vec3 g(0.0, 0.0, -9.81);
  const std::vector<ImuSample> imu = quadratic_yaw_imu(0.1, 0.005, g);
  NavState x0;
  x0.gravity_world = g;
  std::vector<MotionNode> bezier, constant;
  build_motion_table(imu, x0, true, 8, bezier);
  build_motion_table(imu, x0, false, 1, constant);
  double err_bezier = 0.0, err_const = 0.0;
  for (double t = 0.0; t <= 0.1; t += 0.0013) {
    Mat3 R;
    Vec3 p;
    const double truth = yaw_integral(t);
    pose_at(bezier, t, R, p);
    err_bezier = std::max(err_bezier, std::abs(so3::log(R).z() - truth));
    EXPECT_LT(p.norm(), 1e-9);
    pose_at(constant, t, R, p);
    err_const = std::max(err_const, std::abs(so3::log(R).z() - truth));
  }
  // Midpoint integration of the exact rate: error O(h²·ω'') per step, far below the baseline.
  EXPECT_LT(err_bezier, 2e-5);
  EXPECT_LT(err_bezier, 0.2 * err_const);
}

TEST(Bezier, FastRotationLeavesSmallerPointToPlaneResidualsThanPiecewiseConstant) {
  // A sensor spinning about z at 2–3.1 rad/s with a quadratic rate (the IMU above, 200 Hz) in
  // a closed-form box room, one 0.1 s scan. Every return is cast at its own time from the true
  // attitude; deskewed to the scan end and placed with the true end pose, it should lie on
  // the wall it hit. Residual = distance to that wall.
  const Vec3 g(0.0, 0.0, -9.81);
  const std::vector<ImuSample> imu = quadratic_yaw_imu(0.1, 0.005, g);
  NavState x0;
  x0.gravity_world = g;
  const Vec3 lo(-4.0, -5.0, -1.5), hi(6.0, 3.0, 2.5);
  std::mt19937 rng(9);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> ut(0.0, 0.1);
  std::vector<Vec3> pts;
  std::vector<double> ts;
  std::vector<int> hit_axis;
  std::vector<double> hit_coord;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 d = Vec3(n01(rng), n01(rng), n01(rng)).normalized();
    const double t = ut(rng);
    const Vec3 d_world = so3::rot_z(yaw_integral(t)) * d;
    double range = 1e9;
    int axis = 0;
    double coord = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double bound = d_world[a] > 0.0 ? hi[a] : lo[a];
      if (std::abs(d_world[a]) < 1e-12) continue;
      const double r = bound / d_world[a];
      if (r < range) {
        range = r;
        axis = a;
        coord = bound;
      }
    }
    pts.push_back(range * d);
    ts.push_back(t);
    hit_axis.push_back(axis);
    hit_coord.push_back(coord);
  }
  const Mat3 R_end = so3::rot_z(yaw_integral(0.1));
  double rms[2] = {0.0, 0.0}, worst[2] = {0.0, 0.0};
  for (const bool bezier : {false, true}) {
    std::vector<MotionNode> nodes;
    build_motion_table(imu, x0, bezier, bezier ? 8 : 1, nodes);
    std::vector<Vec3> p = pts;
    deskew_points(nodes, 0.1, ts, p);
    double sum2 = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double r = std::abs((R_end * p[i])[hit_axis[i]] - hit_coord[i]);
      sum2 += r * r;
      worst[bezier] = std::max(worst[bezier], r);
    }
    rms[bezier] = std::sqrt(sum2 / static_cast<double>(p.size()));
  }
  // At this rate change the baseline leaves ≈ 0.1 mm RMS, far below a MID360's 2 cm range
  // noise: the gain is real but small at 3 rad/s; it grows with range and rate change.
  EXPECT_LT(rms[1], 0.2 * rms[0]) << "bezier " << rms[1] << " m, constant " << rms[0] << " m";
  EXPECT_LT(worst[1], 0.2 * worst[0]) << "bezier " << worst[1] << " m, constant " << worst[0] << " m";
  EXPECT_GT(rms[0], 5e-5);  // the case is hard enough to tell them apart
}

TEST(Bezier, SampleMicrosecondsFromAnotherDoesNotBreakTheCurve) {
  // The odometry cuts the IMU at scan ends by interpolation; the cut can land within
  // microseconds of a real sample. Such a triple middle once blew the control point up and
  // sent the deskewed scan kilometres away. With the near-duplicate, the table must match
  // the one without it.
  const Vec3 g(0.0, 0.0, -9.81);
  std::vector<ImuSample> imu = quadratic_yaw_imu(0.1, 0.005, g);
  std::vector<ImuSample> with_cut = imu;
  ImuSample cut = imu[7];
  cut.stamp_s += 1e-7;
  with_cut.insert(with_cut.begin() + 8, cut);
  NavState x0;
  x0.gravity_world = g;
  std::vector<MotionNode> a, b;
  build_motion_table(imu, x0, true, 4, a);
  build_motion_table(with_cut, x0, true, 4, b);
  for (double t = 0.0; t <= 0.1; t += 0.0017) {
    Mat3 Ra, Rb;
    Vec3 pa, pb;
    pose_at(a, t, Ra, pa);
    pose_at(b, t, Rb, pb);
    EXPECT_LT(so3::log(Ra.transpose() * Rb).norm(), 1e-4) << "t = " << t;
    EXPECT_LT((pa - pb).norm(), 1e-6) << "t = " << t;
  }
}

TEST(Deskew, UndoesConstantMotion) {
  // The sensor moves at constant velocity and yaw rate; a static world point seen at time τ
  // must map to where the sensor at the end time sees it.
  const Vec3 g(0.0, 0.0, -9.81);
  const Vec3 v(2.0, -1.0, 0.3);
  const double w = 1.2;
  std::vector<ImuSample> imu;
  for (double t = 0.0; t <= 0.1 + 1e-9; t += 0.005) {
    ImuSample s;
    s.stamp_s = t;
    s.gyro_imu = Vec3(0.0, 0.0, w);
    // Constant world velocity with zero acceleration: the specific force is −g in the IMU
    // frame at every attitude, since the rotation is about the gravity axis.
    s.acc_imu = -g;
    imu.push_back(s);
  }
  NavState x0;
  x0.v_world = v;
  x0.gravity_world = g;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-10.0, 10.0), ut(0.0, 0.1);
  for (const bool bezier : {false, true}) {
    std::vector<MotionNode> nodes;
    build_motion_table(imu, x0, bezier, 4, nodes);
    std::vector<Vec3> pts;
    std::vector<double> ts;
    std::vector<Vec3> world;
    for (int i = 0; i < 200; ++i) {
      const Vec3 pw(u(rng), u(rng), u(rng));
      const double t = ut(rng);
      const Mat3 R = so3::rot_z(w * t);
      const Vec3 p = v * t;
      pts.push_back(R.transpose() * (pw - p));
      ts.push_back(t);
      world.push_back(pw);
    }
    deskew_points(nodes, 0.1, ts, pts);
    const Mat3 R_end = so3::rot_z(w * 0.1);
    const Vec3 p_end = v * 0.1;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      EXPECT_LT((pts[i] - R_end.transpose() * (world[i] - p_end)).norm(), 1e-6)
          << (bezier ? "bezier" : "constant");
    }
  }
}

TEST(Deskew, TimeOrderedScanMatchesPosePerPoint) {
  // deskew_points follows the node table along a time-ordered scan instead of searching it
  // per point; on a scan in time order, with stamps exactly on nodes, repeated stamps, a
  // step back in time and stamps outside the table, it must give what pose_at gives.
  std::vector<ImuSample> imu;
  for (int k = 0; k <= 20; ++k) {
    ImuSample s;
    s.stamp_s = 0.005 * k;
    s.gyro_imu = quadratic_rate(s.stamp_s);
    s.acc_imu = Vec3(0.3 * std::sin(30.0 * s.stamp_s), 9.81, 0.2);
    imu.push_back(s);
  }
  NavState x0;
  x0.v_world = Vec3(1.0, 0.5, -0.2);
  x0.gravity_world = Vec3(0.0, 0.0, -9.81);
  std::vector<double> ts = {-0.01, 0.0, 0.0, 0.0025};
  for (int i = 0; i < 400; ++i) ts.push_back(0.00025 * i);
  ts.push_back(0.05);
  ts.push_back(0.02);  // a step back
  ts.push_back(0.1);
  ts.push_back(0.12);  // after the table
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-8.0, 8.0);
  for (const bool bezier : {false, true}) {
    std::vector<MotionNode> nodes;
    build_motion_table(imu, x0, bezier, 4, nodes);
    std::vector<Vec3> pts;
    for (std::size_t i = 0; i < ts.size(); ++i) pts.push_back(Vec3(u(rng), u(rng), u(rng)));
    const std::vector<Vec3> raw = pts;
    deskew_points(nodes, 0.1, ts, pts);
    Mat3 R_end, R;
    Vec3 p_end, p;
    pose_at(nodes, 0.1, R_end, p_end);
    for (std::size_t i = 0; i < ts.size(); ++i) {
      pose_at(nodes, ts[i], R, p);
      const Vec3 expected = R_end.transpose() * (R * raw[i] + p - p_end);
      EXPECT_LT((pts[i] - expected).norm(), 1e-12) << (bezier ? "bezier" : "constant") << " t=" << ts[i];
    }
  }
}

}  // namespace
}  // namespace earol::lio
