// The output curve: interpolation, C¹ continuity, derivatives and the yaw-rate bound.
#include <gtest/gtest.h>

#include <random>

#include "earol/core/error.hpp"
#include "earol/yaw/angles.hpp"
#include "earol/yaw/yaw_spline.hpp"

namespace {

using earol::yaw::YawSpline;

TEST(YawSpline, PassesThroughKnotsAndIsC1) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<double> knots{2.9};
  for (int k = 0; k < 12; ++k) knots.push_back(knots.back() + u(rng));
  YawSpline s;
  const double dt = 0.2, t0 = 5.0;
  s.build(t0, dt, knots, 0.4, 3.0);
  for (std::size_t k = 0; k < knots.size(); ++k) {
    EXPECT_NEAR(s.sample(t0 + k * dt).yaw_unwrapped_rad, knots[k], 1e-12);
    EXPECT_NEAR(s.sample(t0 + k * dt).yaw_rad, earol::yaw::wrap_angle(knots[k]), 1e-12);
  }
  // Rate is continuous at the interior knots, and the derivatives match finite differences.
  const double h = 1e-6;
  for (std::size_t k = 1; k + 1 < knots.size(); ++k) {
    const double tk = t0 + k * dt;
    EXPECT_NEAR(s.sample(tk - 1e-9).yaw_rate_rads, s.sample(tk + 1e-9).yaw_rate_rads, 1e-6);
  }
  for (double t = t0 + 0.013; t < s.end_time_s() - 0.01; t += 0.037) {
    const double fd =
        (s.sample(t + h).yaw_unwrapped_rad - s.sample(t - h).yaw_unwrapped_rad) / (2 * h);
    EXPECT_NEAR(s.sample(t).yaw_rate_rads, fd, 1e-5);
    const double fd2 = (s.sample(t + h).yaw_rate_rads - s.sample(t - h).yaw_rate_rads) / (2 * h);
    EXPECT_NEAR(s.sample(t).yaw_acc_rads2, fd2, 1e-4);
  }
  EXPECT_NEAR(s.sample(t0).yaw_rate_rads, 0.4, 1e-12);  // anchored at the current rate
  EXPECT_EQ(s.sample(s.end_time_s() + 1.0).yaw_rate_rads, 0.0);
  EXPECT_NEAR(s.sample(s.end_time_s() + 1.0).yaw_unwrapped_rad, knots.back(), 1e-12);
}

TEST(YawSpline, RateNeverExceedsTheLimitWhenSecantsRespectTwoThirds) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double omega = 1.5, dt = 0.2;
  const double max_secant_step = 2.0 / 3.0 * omega * dt;
  YawSpline s;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<double> knots{u(rng) * 3.0};
    for (int k = 0; k < 10; ++k) {
      // Mix of extreme steps (±max), zero steps and random ones, the hardest patterns.
      const int kind = (trial + k) % 3;
      const double step = kind == 0 ? (u(rng) > 0 ? 1.0 : -1.0) : (kind == 1 ? 0.0 : u(rng));
      knots.push_back(knots.back() + step * max_secant_step);
    }
    const double rate0 = u(rng) * omega;  // any current rate within the limit, either sign
    s.build(0.0, dt, knots, rate0, omega);
    EXPECT_LE(s.max_abs_rate(), omega * (1 + 1e-9)) << "trial " << trial;
    double dense_max = 0.0;
    for (double t = 0.0; t <= s.end_time_s(); t += 0.0005)
      dense_max = std::max(dense_max, std::abs(s.sample(t).yaw_rate_rads));
    EXPECT_LE(dense_max, omega * (1 + 1e-9)) << "trial " << trial;
    EXPECT_NEAR(dense_max, s.max_abs_rate(), 1e-3);  // the analytic maximum is the true one
  }
}

TEST(YawSpline, RejectsBadInput) {
  YawSpline s;
  EXPECT_THROW(s.build(0.0, 0.0, {0.0, 1.0}, 0.0, 1.0), earol::Error);
  EXPECT_THROW(s.build(0.0, 0.1, {}, 0.0, 1.0), earol::Error);
}

}  // namespace
