// IMU propagation: analytic Jacobians against finite differences on the manifold, the
// sparse covariance update against the dense one, and dead reckoning on the real EuRoC
// MH_01 IMU against the data README's reference drift figures.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>

#include "common/data_dir.hpp"
#include "common/jacobian_tester.hpp"
#include "earol/core/sensor_data.hpp"
#include "earol/lio/imu_propagation.hpp"

namespace earol::lio {
namespace {

NavState random_state(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  auto v3 = [&](double s) -> Vec3 { return Vec3(n(rng), n(rng), n(rng)) * s; };
  NavState x;
  x.p_world_imu = v3(3.0);
  x.R_world_imu = so3::exp(v3(1.0));
  x.v_world = v3(2.0);
  x.bias_acc = v3(0.1);
  x.bias_gyro = v3(0.02);
  x.gravity_world = Vec3(0.0, 0.0, -9.81) + v3(0.05);
  return x;
}

TEST(Propagation, StateJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    const NavState x = random_state(rng);
    const Vec3 gyro(n(rng), n(rng), n(rng));
    const Vec3 acc = Vec3(n(rng), n(rng), 9.81 + n(rng));
    const double dt = 0.005 + 0.02 * trial;
    Mat18 F;
    Mat18x12 G;
    propagation_jacobians(x, gyro, acc, dt, &F, &G);
    const Eigen::MatrixXd F_num = testing::numeric_jacobian<NavState, NavState>(
        x, kStateDim, kStateDim,
        [&](const NavState& s) { return propagate_state(s, gyro, acc, dt); },
        [](const NavState& s, const Eigen::VectorXd& d) { return s.boxplus(Vec18(d)); },
        [](const NavState& a, const NavState& b) -> Eigen::VectorXd { return a.boxminus(b); });
    EXPECT_TRUE(testing::jacobians_match(F, F_num, 1e-6)) << "trial " << trial;
    // Noise Jacobian: the noise enters as −n_g on the rate and −n_a on the specific force;
    // the bias walks add n·dt to the biases.
    using In = Eigen::Matrix<double, 12, 1>;
    const Eigen::MatrixXd G_num = testing::numeric_jacobian<In, NavState>(
        In::Zero(), 12, kStateDim,
        [&](const In& w) {
          NavState s = propagate_state(x, gyro - w.segment<3>(0), acc - w.segment<3>(3), dt);
          s.bias_gyro += w.segment<3>(6) * dt;
          s.bias_acc += w.segment<3>(9) * dt;
          return s;
        },
        [](const In& w, const Eigen::VectorXd& d) { return In(w + d); },
        [](const NavState& a, const NavState& b) -> Eigen::VectorXd { return a.boxminus(b); });
    EXPECT_TRUE(testing::jacobians_match(G, G_num, 1e-6)) << "trial " << trial;
  }
}

TEST(Propagation, SparseCovarianceUpdateEqualsDense) {
  std::mt19937 rng(3);
  const NavState x = random_state(rng);
  Mat18 F;
  Mat18x12 G;
  propagation_jacobians(x, Vec3(0.3, -0.2, 0.5), Vec3(0.5, 0.1, 9.7), 0.005, &F, &G);
  Eigen::Matrix<double, 18, 18> A = Eigen::Matrix<double, 18, 18>::Random();
  Mat18 P = A * A.transpose() + Mat18::Identity();
  ImuNoise q;
  Eigen::Matrix<double, 12, 1> qd;
  qd << Vec3::Constant(q.gyr_cov), Vec3::Constant(q.acc_cov), Vec3::Constant(q.b_gyr_cov),
      Vec3::Constant(q.b_acc_cov);
  const Mat18 dense = F * P * F.transpose() + G * qd.asDiagonal() * G.transpose();
  propagate_covariance(F, G, q, P);
  EXPECT_LT((P - dense).cwiseAbs().maxCoeff(), 1e-9 * dense.cwiseAbs().maxCoeff());
}

// --- EuRoC MH_01 dead reckoning ------------------------------------------------------------

struct GtPose {
  double t;
  Vec3 p;
  Eigen::Quaterniond q;
};

std::vector<GtPose> read_gt(const std::string& path) {
  std::ifstream in(path);
  std::vector<GtPose> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    GtPose g;
    double qx, qy, qz, qw;
    s >> g.t >> g.p.x() >> g.p.y() >> g.p.z() >> qx >> qy >> qz >> qw;
    g.q = Eigen::Quaterniond(qw, qx, qy, qz).normalized();
    out.push_back(g);
  }
  return out;
}

std::vector<ImuSample> read_imu(const std::string& path) {
  std::ifstream in(path);
  std::vector<ImuSample> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream s(line);
    long long ns;
    ImuSample m;
    s >> ns >> m.gyro_imu.x() >> m.gyro_imu.y() >> m.gyro_imu.z() >> m.acc_imu.x() >>
        m.acc_imu.y() >> m.acc_imu.z();
    m.stamp_s = seconds_from_ns(ns);
    out.push_back(m);
  }
  return out;
}

/// Ground truth interpolated at t (index hint advanced monotonically).
GtPose gt_at(const std::vector<GtPose>& gt, double t) {
  auto it = std::lower_bound(gt.begin(), gt.end(), t,
                             [](const GtPose& g, double tt) { return g.t < tt; });
  if (it == gt.begin()) return gt.front();
  if (it == gt.end()) return gt.back();
  const GtPose& b = *it;
  const GtPose& a = *(it - 1);
  const double w = (t - a.t) / (b.t - a.t);
  return GtPose{t, (1 - w) * a.p + w * b.p, a.q.slerp(w, b.q)};
}

TEST(Propagation, EurocMh01DriftWithinReference) {
  EAROL_REQUIRE_DATA("euroc_mh01", dir);
  const std::vector<ImuSample> imu = read_imu(dir + "/imu.csv");
  const std::vector<GtPose> gt = read_gt(dir + "/groundtruth.tum");
  ASSERT_GT(imu.size(), 30000u);
  ASSERT_GT(gt.size(), 30000u);
  const Vec3 g(0.0, 0.0, -9.81);
  // Biases "taken from ground truth": the gyro bias the data README gives; the accelerometer
  // bias as the mean of ã − Rᵀ(a_gt − g) with a_gt the second difference of GT positions
  // over ±50 ms (independent of the propagation under test).
  const Vec3 bias_gyro(-0.003, 0.021, 0.078);
  Vec3 sum_ba = Vec3::Zero();
  int n_ba = 0;
  const double h = 0.05;
  for (std::size_t i = 0; i < imu.size(); i += 5) {
    const double t = imu[i].stamp_s;
    if (t - h < gt.front().t || t + h > gt.back().t) continue;
    const GtPose a = gt_at(gt, t - h), b = gt_at(gt, t), c = gt_at(gt, t + h);
    const Vec3 acc_world = (a.p - 2.0 * b.p + c.p) / (h * h);
    sum_ba += imu[i].acc_imu - b.q.toRotationMatrix().transpose() * (acc_world - g);
    ++n_ba;
  }
  const Vec3 bias_acc = sum_ba / n_ba;
  EXPECT_LT(bias_acc.norm(), 0.3);  // a sane accelerometer bias

  std::vector<double> drift1, drift2, drift5;
  const ImuNoise noise;
  for (double start = gt.front().t + 5.0; start + 6.0 < gt.back().t; start += 7.0) {
    std::size_t k = std::lower_bound(imu.begin(), imu.end(), start,
                                     [](const ImuSample& s, double t) { return s.stamp_s < t; }) -
                    imu.begin();
    const double t0 = imu[k].stamp_s;
    const GtPose g0 = gt_at(gt, t0);
    NavState x;
    x.p_world_imu = g0.p;
    x.R_world_imu = g0.q.toRotationMatrix();
    x.v_world = (gt_at(gt, t0 + 0.01).p - gt_at(gt, t0 - 0.01).p) / 0.02;
    x.bias_acc = bias_acc;
    x.bias_gyro = bias_gyro;
    x.gravity_world = g;
    Mat18 P = Mat18::Identity() * 1e-6;
    bool done1 = false, done2 = false;
    for (; k + 1 < imu.size(); ++k) {
      const double dt = imu[k + 1].stamp_s - imu[k].stamp_s;
      propagate(x, P, 0.5 * (imu[k].gyro_imu + imu[k + 1].gyro_imu),
                0.5 * (imu[k].acc_imu + imu[k + 1].acc_imu), dt, noise);
      const double elapsed = imu[k + 1].stamp_s - t0;
      const double err = (x.p_world_imu - gt_at(gt, imu[k + 1].stamp_s).p).norm();
      if (!done1 && elapsed >= 1.0) { drift1.push_back(err); done1 = true; }
      if (!done2 && elapsed >= 2.0) { drift2.push_back(err); done2 = true; }
      if (elapsed >= 5.0) { drift5.push_back(err); break; }
    }
    EXPECT_TRUE(P.allFinite());
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  ASSERT_GE(drift5.size(), 15u);
  const double m1 = median(drift1), m2 = median(drift2), m5 = median(drift5);
  RecordProperty("median_drift_1s_m", std::to_string(m1));
  RecordProperty("median_drift_2s_m", std::to_string(m2));
  RecordProperty("median_drift_5s_m", std::to_string(m5));
  std::cout << "EuRoC MH_01 median drift: 1 s " << m1 << " m, 2 s " << m2 << " m, 5 s " << m5
            << " m over " << drift5.size() << " windows (reference 0.018 / 0.054 / 0.29)\n";
  // The reference figures of the data README, with a margin of 1.5× for the window choice.
  EXPECT_LT(m1, 1.5 * 0.018);
  EXPECT_LT(m2, 1.5 * 0.054);
  EXPECT_LT(m5, 1.5 * 0.29);
}

}  // namespace
}  // namespace earol::lio
