// Quadrotor dynamics: hover, rate-loop time constant, ground contact, saturation, errors.
#include <gtest/gtest.h>

#include <cmath>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/sim/quadrotor.hpp"

namespace earol::sim {
namespace {

QuadrotorState hovering_at(const Quadrotor& q, const Eigen::Vector3d& p) {
  QuadrotorState s;
  s.p_world = p;
  s.rotor_thrust_n.setConstant(q.mass_kg() * kGravity / 4.0);
  return s;
}

ControlCommand cmd(double thrust, const Eigen::Vector3d& rates = Eigen::Vector3d::Zero()) {
  ControlCommand c;
  c.thrust_n = thrust;
  c.body_rate_rads = rates;
  return c;
}

TEST(Quadrotor, HoverUnderWeightThrustStaysPut) {
  const PlatformParams platform;
  Quadrotor q(platform);
  const Eigen::Vector3d p0(1.0, -2.0, 1.5);
  q.reset(hovering_at(q, p0));
  EXPECT_FALSE(q.state().on_ground);
  for (int i = 0; i < 10000; ++i) q.step(cmd(platform.hover_thrust_n()), 1e-3);
  EXPECT_NEAR(q.state().t_s, 10.0, 1e-9);
  EXPECT_LT((q.state().p_world - p0).norm(), 1e-9);
  EXPECT_LT(q.state().v_world.norm(), 1e-9);
  EXPECT_LT((q.state().R_world_body - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  // The accelerometer reads +g along body z while hovering.
  EXPECT_NEAR((q.specific_force_body() - Eigen::Vector3d(0, 0, kGravity)).norm(), 0.0, 1e-9);
}

TEST(Quadrotor, FreeFallAndThrustSaturation) {
  const PlatformParams platform;
  QuadrotorConfig cfg;
  cfg.drag = false;
  Quadrotor q(platform, cfg);
  q.reset(hovering_at(q, Eigen::Vector3d(0, 0, 50)));
  // Full throttle and beyond: the acceleration is capped at max thrust / mass − g.
  for (int i = 0; i < 1000; ++i) q.step(cmd(10.0 * platform.max_thrust_n), 1e-3);
  const double a_max = platform.max_thrust_n / platform.mass_kg - kGravity;
  EXPECT_NEAR(q.acceleration_world().z(), a_max, 1e-6);
  EXPECT_LE(q.state().rotor_thrust_n.maxCoeff(), platform.max_thrust_n / 4.0 + 1e-12);
  // Mass mismatch: the same thrust lifts a heavier vehicle less.
  QuadrotorConfig heavy = cfg;
  heavy.mass_scale = 1.2;
  Quadrotor h(platform, heavy);
  QuadrotorState s = hovering_at(q, Eigen::Vector3d(0, 0, 50));
  h.reset(s);
  for (int i = 0; i < 1000; ++i) h.step(cmd(platform.hover_thrust_n()), 1e-3);
  const double expected_az = platform.hover_thrust_n() / (1.2 * platform.mass_kg) - kGravity;
  EXPECT_NEAR(h.acceleration_world().z(), expected_az, 1e-6);
  EXPECT_NEAR(h.state().v_world.z(), expected_az * 1.0, 0.02);
}

TEST(Quadrotor, BodyRateStepFollowsTheConfiguredTimeConstant) {
  const PlatformParams platform;
  for (bool lag : {true, false}) {
    QuadrotorConfig cfg;
    cfg.motor_lag = lag;
    for (int axis = 0; axis < 3; ++axis) {
      Quadrotor q(platform, cfg);
      q.reset(hovering_at(q, Eigen::Vector3d(0, 0, 20)));
      Eigen::Vector3d rate = Eigen::Vector3d::Zero();
      rate[axis] = 0.5;
      double t63 = -1.0;
      double prev = 0.0;
      for (int i = 1; i <= 3000; ++i) {
        q.step(cmd(platform.hover_thrust_n(), rate), 1e-4);
        const double w = q.state().omega_body[axis];
        if (t63 < 0.0 && w >= (1.0 - std::exp(-1.0)) * 0.5) {
          // Interpolate the crossing inside the step.
          const double frac = ((1.0 - std::exp(-1.0)) * 0.5 - prev) / (w - prev);
          t63 = (i - 1 + frac) * 1e-4;
        }
        prev = w;
      }
      ASSERT_GT(t63, 0.0);
      EXPECT_NEAR(t63, platform.body_rate_time_constant_s, 0.03 * platform.body_rate_time_constant_s)
          << "axis " << axis << " motor lag " << lag;
      EXPECT_NEAR(q.state().omega_body[axis], 0.5, 5e-3);
    }
  }
}

TEST(Quadrotor, RestOnGroundDoesNotSinkOrDrift) {
  const PlatformParams platform;
  Quadrotor q(platform);
  QuadrotorState s;
  s.p_world = Eigen::Vector3d(3.0, 4.0, 0.0);
  s.R_world_body = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.on_ground = true;
  q.reset(s);
  const Eigen::Vector3d rest = q.state().p_world;
  EXPECT_NEAR(rest.z(), q.config().gear_height_m, 1e-12);
  // Idle, then thrust just below the weight with rate commands: still resting.
  for (int i = 0; i < 5000; ++i) q.step(cmd(0.0), 1e-3);
  for (int i = 0; i < 5000; ++i) q.step(cmd(0.95 * platform.hover_thrust_n(), Eigen::Vector3d(0.3, -0.2, 0.5)), 1e-3);
  EXPECT_TRUE(q.state().on_ground);
  EXPECT_EQ((q.state().p_world - rest).norm(), 0.0);
  EXPECT_EQ(q.state().v_world.norm(), 0.0);
  EXPECT_NEAR(std::atan2(q.state().R_world_body(1, 0), q.state().R_world_body(0, 0)), 0.7, 1e-12);
  EXPECT_NEAR((q.specific_force_body() - Eigen::Vector3d(0, 0, kGravity)).norm(), 0.0, 1e-12);
  // Take off above the weight, then cut the thrust: it lands and rests again.
  for (int i = 0; i < 1000; ++i) q.step(cmd(1.3 * platform.hover_thrust_n()), 1e-3);
  EXPECT_FALSE(q.state().on_ground);
  EXPECT_GT(q.state().p_world.z(), rest.z() + 0.1);
  for (int i = 0; i < 3000; ++i) q.step(cmd(0.5 * platform.hover_thrust_n()), 1e-3);
  EXPECT_TRUE(q.state().on_ground);
  EXPECT_NEAR(q.state().p_world.z(), rest.z(), 1e-12);
  EXPECT_LT((q.state().p_world.head<2>() - rest.head<2>()).norm(), 1e-6);
}

TEST(Quadrotor, TouchDownImpulseIsVisibleToAnIntegratingAccelerometer) {
  // Dropped from 1 m with the rotors off: the velocity an IMU integrates from the sampled
  // accelerations (every 5 ms, as the flight stack samples it) must return to zero once the
  // vehicle rests on the ground. Without the contact impulse it would end at −√(2 g h).
  const PlatformParams platform;
  QuadrotorConfig config;
  config.drag = false;
  Quadrotor q(platform, config);
  QuadrotorState s;
  s.p_world = Eigen::Vector3d(0, 0, config.gear_height_m + 1.0);
  q.reset(s);
  const double dt_imu = 5e-3;
  Eigen::Vector3d v_integrated = Eigen::Vector3d::Zero();
  double v_min = 0.0;
  for (int i = 0; i < 1000; ++i) {
    q.step(cmd(0.0), dt_imu);
    v_integrated += dt_imu * (q.acceleration_world() + q.take_contact_delta_v_world() / dt_imu);
    v_min = std::min(v_min, v_integrated.z());
  }
  ASSERT_TRUE(q.state().on_ground);
  EXPECT_NEAR(v_min, -std::sqrt(2.0 * kGravity * 1.0), 0.06);  // it did fall
  EXPECT_LT(v_integrated.norm(), 0.06);                         // and the IMU saw it stop
  EXPECT_LT(q.take_contact_delta_v_world().norm(), 1e-12);      // taken once
}

TEST(Quadrotor, MixerRoundTripAndDrag) {
  const PlatformParams platform;
  const Quadrotor q(platform);
  const Eigen::Vector3d tau(0.05, -0.03, 0.01);
  const Eigen::Vector4d f = q.mix(18.0, tau);
  double T = 0.0;
  Eigen::Vector3d tau_back;
  q.unmix(f, &T, &tau_back);
  EXPECT_NEAR(T, 18.0, 1e-12);
  EXPECT_NEAR((tau_back - tau).norm(), 0.0, 1e-12);
  // Drag: in steady wind the hovering vehicle drifts downwind, accelerating at D·v/m first.
  QuadrotorConfig cfg;
  cfg.wind_world = Eigen::Vector3d(2.0, 0, 0);
  Quadrotor w(platform, cfg);
  w.reset(hovering_at(w, Eigen::Vector3d(0, 0, 10)));
  w.step(cmd(platform.hover_thrust_n()), 1e-3);
  EXPECT_NEAR(w.acceleration_world().x(), platform.linear_drag_nspm.x() * 2.0 / platform.mass_kg, 1e-3);
}

TEST(Quadrotor, BadInputIsAnError) {
  const PlatformParams platform;
  QuadrotorConfig cfg;
  cfg.step_s = 0.0;
  EXPECT_THROW(Quadrotor(platform, cfg), Error);
  PlatformParams slow_rate = platform;
  slow_rate.body_rate_time_constant_s = 0.01;  // faster than the motors
  EXPECT_THROW(Quadrotor(slow_rate, QuadrotorConfig{}), Error);
  Quadrotor q(platform);
  EXPECT_THROW(q.step(cmd(std::nan("")), 1e-3), Error);
  EXPECT_THROW(q.step(cmd(1.0), -1.0), Error);
}

}  // namespace
}  // namespace earol::sim
