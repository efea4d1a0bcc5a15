// IMU simulation: exact kinematics, dead-reckoning consistency, Allan deviation of the noise.
#include <gtest/gtest.h>

#include <cmath>

#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"
#include "earol/sim/imu_sim.hpp"
#include "earol/sim/recording.hpp"

namespace earol::sim {
namespace {

TEST(Imu, NoiselessRecordingEqualsSplineDerivatives) {
  const World world = World::builtin("maze");
  const FlightPath path = FlightPath::builtin("maze", 3);
  VehicleConfig vehicle;
  RecordConfig cfg;
  cfg.imu_noise = false;
  cfg.max_duration_s = 14.0;
  cfg.lidar.airframe_returns = false;
  // Only the IMU matters here: a sparse LiDAR keeps the test fast.
  vehicle.lidar.points_per_second = 2000.0;
  const Recording rec = record_flight(world, path, vehicle, cfg);
  ASSERT_EQ(rec.imu.size(), 14u * 200u + 1u);
  const Eigen::Isometry3d T_body_imu = vehicle.lidar.T_body_imu();
  const Eigen::Vector3d r = T_body_imu.translation();
  const Eigen::Matrix3d R_body_imu = T_body_imu.linear();
  const Trajectory& traj = path.position();
  double worst_acc = 0.0, worst_gyro = 0.0;
  for (const ImuSample& s : rec.imu) {
    const double t = s.stamp_s - rec.start_stamp_s;
    const double tp = std::clamp(t - cfg.rest_s, 0.0, path.duration_s());
    const KinematicState k = path.evaluate(tp);
    // Reference straight from the spline: a = p̈(t); lever arm through ω, ω̇ of the attitude.
    const Eigen::Vector3d a_world = traj.acceleration(tp);
    const Eigen::Vector3d a_imu = a_world + k.R_world_body * (k.omega_dot_body.cross(r) +
                                                              k.omega_body.cross(k.omega_body.cross(r)));
    const Eigen::Vector3d f = (k.R_world_body * R_body_imu).transpose() *
                              (a_imu + Eigen::Vector3d(0, 0, kGravity));
    worst_acc = std::max(worst_acc, (s.acc_imu - f).norm());
    worst_gyro = std::max(worst_gyro, (s.gyro_imu - R_body_imu.transpose() * k.omega_body).norm());
  }
  EXPECT_LT(worst_acc, 1e-9);
  EXPECT_LT(worst_gyro, 1e-9);
  // The first 2 s are at rest on level ground: the accelerometer reads gravity only.
  for (std::size_t i = 0; i < 400; ++i) {
    EXPECT_NEAR(rec.imu[i].acc_imu.norm(), kGravity, 1e-9);
    EXPECT_NEAR(rec.imu[i].gyro_imu.norm(), 0.0, 1e-12);
  }
}

TEST(Imu, AttitudeRatesAreDerivativesOfTheAttitude) {
  const FlightPath path = FlightPath::builtin("outdoor", 0);
  double worst_w = 0.0, worst_wd = 0.0, worst_v = 0.0;
  const double h = 1e-5;
  for (double t = 0.5; t < path.duration_s() - 0.5; t += 0.37) {
    const KinematicState k = path.evaluate(t);
    const KinematicState kp = path.evaluate(t + h), km = path.evaluate(t - h);
    // Ṙ ≈ (R(t+h) − R(t−h)) / 2h;  ω = vee(Rᵀ Ṙ).
    const Eigen::Matrix3d Rd = (kp.R_world_body - km.R_world_body) / (2 * h);
    const Eigen::Vector3d w_fd = so3::vee(k.R_world_body.transpose() * Rd);
    worst_w = std::max(worst_w, (w_fd - k.omega_body).norm());
    worst_wd = std::max(worst_wd, ((kp.omega_body - km.omega_body) / (2 * h) - k.omega_dot_body).norm());
    worst_v = std::max(worst_v, ((kp.p_world - km.p_world) / (2 * h) - k.v_world).norm());
    // Flatness: the thrust axis (body z) is parallel to a + g ẑ.
    const Eigen::Vector3d thrust = k.a_world + Eigen::Vector3d(0, 0, kGravity);
    EXPECT_NEAR(k.R_world_body.col(2).dot(thrust.normalized()), 1.0, 1e-12);
  }
  EXPECT_LT(worst_w, 1e-7);
  EXPECT_LT(worst_wd, 1e-5);
  EXPECT_LT(worst_v, 1e-7);
}

TEST(Imu, MidpointIntegrationAt200HzTracksGroundTruth) {
  const FlightPath path = FlightPath::builtin("maze", 0);
  const VehicleConfig vehicle;
  const Eigen::Isometry3d T_body_imu = vehicle.lidar.T_body_imu();
  ImuSimConfig cfg;
  cfg.noise = false;
  ImuSimulator imu(vehicle.imu, T_body_imu, cfg);
  // 10 s in the middle of the corridor traverse, corners included.
  const double t0 = 5.0, T = 10.0, dt = 1.0 / 200.0;
  auto imu_pose = [&](double t) { return Eigen::Isometry3d(path.evaluate(t).T_world_body() * T_body_imu); };
  auto imu_velocity = [&](double t) {
    const KinematicState k = path.evaluate(t);
    return Eigen::Vector3d(k.v_world + k.R_world_body * k.omega_body.cross(T_body_imu.translation()));
  };
  Eigen::Matrix3d R = imu_pose(t0).linear();
  Eigen::Vector3d p = imu_pose(t0).translation();
  Eigen::Vector3d v = imu_velocity(t0);
  const Eigen::Vector3d g(0, 0, -kGravity);
  ImuSample prev = imu.measure(path.evaluate(t0));
  const int n = static_cast<int>(std::round(T / dt));
  double path_len = 0.0;
  for (int i = 1; i <= n; ++i) {
    KinematicState k = path.evaluate(t0 + i * dt);
    const ImuSample cur = imu.measure(k);
    // Midpoint rule: rotation with the mean rate, acceleration as the mean of both ends.
    const Eigen::Matrix3d R_next = R * so3::exp(0.5 * (prev.gyro_imu + cur.gyro_imu) * dt);
    const Eigen::Vector3d a = 0.5 * (R * prev.acc_imu + R_next * cur.acc_imu) + g;
    p += v * dt + 0.5 * a * dt * dt;
    v += a * dt;
    R = R_next;
    path_len += k.v_world.norm() * dt;
    prev = cur;
  }
  const double err = (p - imu_pose(t0 + T).translation()).norm();
  std::printf("midpoint dead reckoning over %.0f s (%.1f m flown): %.2f mm\n", T, path_len, 1e3 * err);
  EXPECT_GT(path_len, 5.0);
  EXPECT_LT(err, 0.03);
}

// Overlapping Allan deviation at cluster size m of a rate series y (sample time dt).
double allan_deviation(const std::vector<double>& y, int m) {
  const std::size_t n = y.size();
  std::vector<double> cum(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) cum[i + 1] = cum[i] + y[i];
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t k = 0; k + 2 * m <= n; ++k) {
    const double a1 = (cum[k + m] - cum[k]) / m;
    const double a2 = (cum[k + 2 * m] - cum[k + m]) / m;
    sum += (a2 - a1) * (a2 - a1);
    ++count;
  }
  return std::sqrt(0.5 * sum / count);
}

TEST(Imu, AllanDeviationMatchesConfiguredDensities) {
  ImuParams params;
  ImuSimConfig cfg;
  cfg.seed = 11;
  ImuSimulator imu(params, Eigen::Isometry3d::Identity(), cfg);
  // Four hours at rest; the three axes of each sensor are independent realisations, so the
  // Allan variance is averaged over them (the long-τ end is what limits the K estimate).
  const int n = 4 * 3600 * 200;
  const double dt = 1.0 / params.rate_hz;
  std::vector<std::vector<double>> series(6, std::vector<double>(n));
  KinematicState rest;
  for (int i = 0; i < n; ++i) {
    rest.t_s = i * dt;
    const ImuSample s = imu.measure(rest);
    for (int a = 0; a < 3; ++a) {
      series[a][i] = s.gyro_imu[a];
      series[3 + a][i] = s.acc_imu[a];
    }
  }
  // Fit σ²(τ) = N²/τ + K²τ/3 (white noise + random walk) by weighted least squares over τ in
  // 0.05…200 s on a log grid; compare N, K with the configured densities.
  for (int which = 0; which < 2; ++which) {
    const double N_true = which == 0 ? params.gyro_noise_density : params.acc_noise_density;
    const double K_true = which == 0 ? params.gyro_bias_random_walk : params.acc_bias_random_walk;
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    for (double tau = 0.05; tau <= 200.0; tau *= 1.5) {
      const int m = static_cast<int>(std::round(tau / dt));
      double avar = 0.0;
      for (int a = 0; a < 3; ++a) avar += std::pow(allan_deviation(series[3 * which + a], m), 2) / 3.0;
      const double tau_m = m * dt;
      // Relative residuals: weight 1/σ⁴ so every τ counts alike.
      const Eigen::Vector2d phi(1.0 / tau_m, tau_m / 3.0);
      const double w = 1.0 / (avar * avar);
      A += w * phi * phi.transpose();
      b += w * avar * phi;
    }
    const Eigen::Vector2d x = A.ldlt().solve(b);
    const double N = std::sqrt(x[0]), K = std::sqrt(x[1]);
    std::printf("%s: N = %.3e (configured %.3e), K = %.3e (configured %.3e)\n",
                which == 0 ? "gyro" : "acc", N, N_true, K, K_true);
    EXPECT_NEAR(N, N_true, 0.1 * N_true);
    EXPECT_NEAR(K, K_true, 0.1 * K_true);
  }
}

TEST(Imu, BadConfigIsAnError) {
  ImuParams params;
  params.rate_hz = -1.0;
  EXPECT_THROW(ImuSimulator(params, Eigen::Isometry3d::Identity()), Error);
  ImuSimConfig cfg;
  cfg.initial_acc_bias_std_mps2 = -1.0;
  EXPECT_THROW(ImuSimulator(ImuParams{}, Eigen::Isometry3d::Identity(), cfg), Error);
}

}  // namespace
}  // namespace earol::sim
