// The quadrotor model: analytic Jacobians of the continuous dynamics and of the RK4 step
// against finite differences (shared tester), and the RK4 step against closed forms.
#include <gtest/gtest.h>

#include <random>

#include "common/jacobian_tester.hpp"
#include "earol/nmpc/model.hpp"

namespace earol::nmpc {
namespace {

State random_state(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return make_state(Eigen::Vector3d(n(rng), n(rng), n(rng)),
                    Eigen::Vector3d(n(rng), n(rng), n(rng)) * 2.0, q);
}

Input random_input(std::mt19937& rng) {
  std::uniform_real_distribution<double> thrust(5.0, 45.0);
  std::normal_distribution<double> rate(0.0, 2.0);
  Input u;
  u << thrust(rng), rate(rng), rate(rng), rate(rng);
  return u;
}

ModelParams perturbed_params() {
  ModelParams p;
  p.thrust_scale = 0.93;
  p.accel_disturbance_world = Eigen::Vector3d(0.3, -0.2, 0.5);
  return p;
}

using testing::jacobians_match;
using testing::numeric_jacobian;
using testing::vector_local;
using testing::vector_retract;

TEST(Model, ContinuousJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(7);
  const ModelParams params = perturbed_params();
  for (int trial = 0; trial < 20; ++trial) {
    const State x = random_state(rng);
    const Input u = random_input(rng);
    StateMatrix Fx;
    InputMatrix Fu;
    dynamics(x, u, params, &Fx, &Fu);
    const Eigen::MatrixXd Nx = numeric_jacobian<Eigen::VectorXd, Eigen::VectorXd>(
        x, kStateDim, kStateDim,
        [&](const Eigen::VectorXd& xx) -> Eigen::VectorXd {
          return dynamics(State(xx), u, params);
        },
        vector_retract, vector_local);
    const Eigen::MatrixXd Nu = numeric_jacobian<Eigen::VectorXd, Eigen::VectorXd>(
        u, kInputDim, kStateDim,
        [&](const Eigen::VectorXd& uu) -> Eigen::VectorXd {
          return dynamics(x, Input(uu), params);
        },
        vector_retract, vector_local);
    EXPECT_TRUE(jacobians_match(Fx, Nx, 1e-7)) << "trial " << trial;
    EXPECT_TRUE(jacobians_match(Fu, Nu, 1e-7)) << "trial " << trial;
  }
}

TEST(Model, Rk4JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(11);
  const ModelParams params = perturbed_params();
  for (const double dt : {0.01, 0.05, 0.1}) {
    for (int trial = 0; trial < 10; ++trial) {
      const State x = random_state(rng);
      const Input u = random_input(rng);
      StateMatrix A;
      InputMatrix B;
      const State next = rk4_step(x, u, dt, params, &A, &B);
      EXPECT_TRUE(next.isApprox(rk4_step(x, u, dt, params), 1e-14));
      const Eigen::MatrixXd Nx = numeric_jacobian<Eigen::VectorXd, Eigen::VectorXd>(
          x, kStateDim, kStateDim,
          [&](const Eigen::VectorXd& xx) -> Eigen::VectorXd {
            return rk4_step(State(xx), u, dt, params);
          },
          vector_retract, vector_local);
      const Eigen::MatrixXd Nu = numeric_jacobian<Eigen::VectorXd, Eigen::VectorXd>(
          u, kInputDim, kStateDim,
          [&](const Eigen::VectorXd& uu) -> Eigen::VectorXd {
            return rk4_step(x, Input(uu), dt, params);
          },
          vector_retract, vector_local);
      EXPECT_TRUE(jacobians_match(A, Nx, 1e-7)) << "dt " << dt;
      EXPECT_TRUE(jacobians_match(B, Nu, 1e-7)) << "dt " << dt;
    }
  }
}

TEST(Model, HoverIsAnEquilibrium) {
  ModelParams params;
  params.thrust_scale = 0.9;
  const State x = make_state(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Zero(),
                             Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ())));
  Input u;
  u << params.mass_kg * kGravity / params.thrust_scale, 0.0, 0.0, 0.0;
  const State next = rk4_step(x, u, 0.05, params);
  EXPECT_LT((next - x).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Model, ConstantRateRotationMatchesClosedForm) {
  // With constant ω the attitude is q(t) = q0 ⊗ Exp(ω t); RK4 at 10 ms matches to 1e-9.
  ModelParams params;
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  State x = make_state(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), q0);
  const Eigen::Vector3d omega(0.8, -1.1, 2.0);
  Input u;
  u << 0.0, omega;
  for (int i = 0; i < 100; ++i) x = rk4_step(x, u, 0.01, params);
  const Eigen::Quaterniond expected =
      q0 * Eigen::Quaterniond(Eigen::AngleAxisd(omega.norm() * 1.0, omega.normalized()));
  EXPECT_LT((state_quaternion(x).coeffs() - expected.coeffs()).norm(), 1e-9);
  // Free fall with zero thrust: p = ½ g t².
  EXPECT_NEAR(x(kPos + 2), -0.5 * kGravity, 1e-9);
}

}  // namespace
}  // namespace earol::nmpc
