// References: the flatness map against the model (feed-forward inputs reproduce the
// trajectory open-loop), the figure-8 pieces against its closed form, and the smoothing
// fit against the exact curve it samples.
#include <gtest/gtest.h>

#include <random>

#include "earol/core/so3.hpp"
#include "earol/nmpc/reference.hpp"
#include "earol/nmpc/reference_trajectories.hpp"

namespace earol::nmpc {
namespace {

TEST(Reference, FlatnessFeedForwardReproducesTheTrajectoryOpenLoop) {
  FigureEight f8;
  const Trajectory traj = f8.trajectory();
  ModelParams params;
  params.thrust_scale = 0.92;
  params.accel_disturbance_world = Eigen::Vector3d(0.4, -0.3, 0.2);
  const auto yaw = [](double t) { return YawSample{0.3 * std::sin(t), 0.3 * std::cos(t)}; };
  // Integrate the model with the flatness inputs at 1 kHz for 1.5 s from the exact state.
  const double dt = 1e-3;
  ReferencePoint r = sample_reference(traj, yaw, 0.0);
  FlatState fs = flat_state(r, params);
  State x = make_state(r.p_world, r.v_world, fs.q_world_body);
  for (int i = 0; i < 1500; ++i) {
    const double t = i * dt;
    // Inputs at the interval midpoint (second-order accurate zero-order hold).
    fs = flat_state(sample_reference(traj, yaw, t + 0.5 * dt), params);
    Input u;
    u << fs.thrust_n, fs.body_rate_rads;
    x = rk4_step(x, u, dt, params);
  }
  r = sample_reference(traj, yaw, 1.5);
  EXPECT_LT((x.segment<3>(kPos) - r.p_world).norm(), 5e-3);
  EXPECT_LT((x.segment<3>(kVel) - r.v_world).norm(), 1e-2);
  const FlatState expected = flat_state(r, params);
  EXPECT_LT(expected.q_world_body.angularDistance(state_quaternion(x).normalized()), 5e-3);
}

TEST(Reference, HoverFeedForwardIsWeightOverThrustScale) {
  ReferencePoint r;
  r.yaw_rad = 1.0;
  ModelParams params;
  params.thrust_scale = 0.9;
  const FlatState fs = flat_state(r, params);
  EXPECT_NEAR(fs.thrust_n, params.mass_kg * kGravity / 0.9, 1e-12);
  EXPECT_LT(fs.body_rate_rads.norm(), 1e-12);
  EXPECT_NEAR(so3::roll_pitch_yaw(fs.q_world_body.toRotationMatrix()).z(), 1.0, 1e-12);
}

TEST(Reference, FigureEightPiecesMatchTheClosedForm) {
  FigureEight f8;
  f8.laps = 1.0;
  const Trajectory traj = f8.trajectory();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> t_dist(0.0, traj.duration());
  double peak_speed = 0.0;
  for (int i = 0; i < 200; ++i) {
    const double t = t_dist(rng);
    Eigen::Vector3d p, v, a, j;
    f8.evaluate(t, p, v, a, j);
    EXPECT_LT((traj.position(t) - p).norm(), 1e-6);
    EXPECT_LT((traj.velocity(t) - v).norm(), 1e-4);
    EXPECT_LT((traj.acceleration(t) - a).norm(), 1e-2);
    peak_speed = std::max(peak_speed, v.norm());
  }
  EXPECT_LE(peak_speed, f8.peak_speed_mps + 1e-9);
  EXPECT_NEAR(traj.velocity(0.0).norm(), f8.peak_speed_mps, 1e-9);
}

TEST(Reference, SmoothingFitRecoversASampledCurve) {
  FigureEight f8;
  f8.peak_speed_mps = 2.0;
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1e-3);  // 1 mm, like motion capture
  for (int i = 0; i <= 2000; ++i) {
    const double ti = 100.0 + i * 0.005;  // absolute stamps, 200 Hz, 10 s
    Eigen::Vector3d pi, vi, ai, ji;
    f8.evaluate(ti - 100.0, pi, vi, ai, ji);
    t.push_back(ti);
    p.push_back(pi + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  const Trajectory fit = fit_trajectory(t, p);
  EXPECT_DOUBLE_EQ(fit.start_time_s(), 100.0);
  double max_p = 0.0, max_v = 0.0, max_a = 0.0;
  for (double tau = 0.5; tau < 9.5; tau += 0.01) {
    Eigen::Vector3d pi, vi, ai, ji;
    f8.evaluate(tau, pi, vi, ai, ji);
    max_p = std::max(max_p, (fit.position(tau) - pi).norm());
    max_v = std::max(max_v, (fit.velocity(tau) - vi).norm());
    max_a = std::max(max_a, (fit.acceleration(tau) - ai).norm());
  }
  EXPECT_LT(max_p, 3e-3);
  EXPECT_LT(max_v, 3e-2);
  EXPECT_LT(max_a, 0.3);
}

TEST(Reference, BadInputIsAnError) {
  std::vector<double> t{0.0, 1.0, 1.0};
  std::vector<Eigen::Vector3d> p(3, Eigen::Vector3d::Zero());
  EXPECT_THROW(fit_trajectory(t, p), Error);
  std::vector<double> t2;
  std::vector<Eigen::Vector3d> p2;
  for (int i = 0; i < 100; ++i) {
    t2.push_back(i * 0.05);
    p2.push_back(Eigen::Vector3d::Zero());
  }
  t2[50] = t2[49];  // duplicate stamp
  EXPECT_THROW(fit_trajectory(t2, p2), Error);
  t2[50] = 2.5;
  p2[10].x() = std::nan("");
  EXPECT_THROW(fit_trajectory(t2, p2), Error);
  ReferenceHorizon h;
  EXPECT_THROW(sample_horizon(Trajectory{}, constant_yaw(0.0), 0.0, 0.05, h), Error);
  EXPECT_THROW(
      sample_horizon(Trajectory::hold(Eigen::Vector3d::Zero(), 1.0), YawProfile{}, 0.0, 0.05, h),
      Error);
}

}  // namespace
}  // namespace earol::nmpc
