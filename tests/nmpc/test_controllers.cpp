// The NMPC solver and the geometric baseline in isolation: optimality of the converged
// solve (finite-difference gradient of the true rollout cost is zero in the free inputs),
// input bounds and the saturated status, invalid states and references, warm starting,
// and the geometric controller's feed-forward at zero error.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <vector>

#include "earol/core/so3.hpp"
#include "earol/nmpc/geometric_controller.hpp"
#include "earol/nmpc/nmpc_controller.hpp"
#include "earol/nmpc/reference_trajectories.hpp"

namespace earol::nmpc {
namespace {

using Clock = std::chrono::steady_clock;

OdometryState odometry_at(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                          const Eigen::Matrix3d& R, double t) {
  OdometryState s;
  s.stamp_s = t;
  s.T_world_body.linear() = R;
  s.T_world_body.translation() = p;
  s.v_world = v;
  s.health = OdometryHealth::kOk;
  return s;
}

TEST(NmpcSolver, ConvergedSolutionIsStationaryForTheTrueCost) {
  Config cfg;
  cfg.max_iterations = 50;
  cfg.cost_tolerance = 1e-12;
  PlatformParams pf;
  NmpcSolver solver(cfg, pf);
  FigureEight f8;
  const Trajectory traj = f8.trajectory();
  ReferenceHorizon ref;
  sample_horizon(traj, constant_yaw(0.2), 1.0, solver.dt_s(), ref);
  ModelParams params;
  // Start 0.3 m off, tilted: a real optimisation problem, yet no bound active.
  const State x0 =
      make_state(ref.nodes[0].p_world + Eigen::Vector3d(0.3, -0.2, 0.1), ref.nodes[0].v_world,
                 Eigen::Quaterniond(so3::rot_x(0.1) * so3::rot_y(-0.1)));
  const auto r = solver.solve(x0, ref, params, Clock::now() + std::chrono::seconds(10));
  EXPECT_GE(r.iterations, 2);
  EXPECT_TRUE(std::isfinite(r.cost));
  auto u = solver.predicted_inputs();
  const double j0 = solver.rollout_cost(x0, u, params);
  EXPECT_NEAR(j0, r.cost, 1e-9 * std::max(1.0, r.cost));
  // Central differences of the rollout cost in every input of every stage.
  double max_grad = 0.0, max_u = 0.0;
  for (int k = 0; k < kHorizonSteps; ++k) {
    for (int i = 0; i < kInputDim; ++i) {
      const double h = 1e-5;
      const bool at_bound =
          u[k](i) <= solver.input_lower()(i) + 1e-6 || u[k](i) >= solver.input_upper()(i) - 1e-6;
      if (at_bound) continue;
      auto up = u, down = u;
      up[k](i) += h;
      down[k](i) -= h;
      const double g =
          (solver.rollout_cost(x0, up, params) - solver.rollout_cost(x0, down, params)) / (2 * h);
      max_grad = std::max(max_grad, std::abs(g));
      max_u = std::max(max_u, std::abs(u[k](i)));
    }
  }
  // Gauss–Newton converges to a true stationary point of the nonlinear cost; the initial
  // cost gradient is of order 10², so 1e-3 is six orders below.
  EXPECT_LT(max_grad, 1e-3) << "cost " << r.cost;
}

TEST(NmpcSolver, EachIterationLowersTheCost) {
  PlatformParams pf;
  ModelParams params;
  const ReferenceHorizon ref = hold_horizon(Eigen::Vector3d(1.0, 0.0, 2.0), 0.0, 0.0, 0.05);
  const State x0 = make_state(Eigen::Vector3d(0, 0, 1.5), Eigen::Vector3d::Zero(),
                              Eigen::Quaterniond::Identity());
  // The cost of the cold start (the reference's feed-forward inputs, hover here) from the
  // rollout itself: a solver that never takes a step returns exactly this.
  std::array<Input, kHorizonSteps> u_cold;
  for (int k = 0; k < kHorizonSteps; ++k) {
    const FlatState fs = flat_state(ref.nodes[k], params);
    u_cold[k] << fs.thrust_n, fs.body_rate_rads;
  }
  double initial = 0.0;
  {
    Config cfg;
    cfg.max_iterations = 1;
    NmpcSolver probe(cfg, pf);
    probe.solve(x0, ref, params, Clock::now() + std::chrono::seconds(10));
    initial = probe.rollout_cost(x0, u_cold, params);
  }
  ASSERT_TRUE(std::isfinite(initial));
  ASSERT_GT(initial, 1.0);  // 0.5 m off in x and z: far from the optimum
  std::vector<double> costs;
  for (int iters = 1; iters <= 5; ++iters) {
    Config cfg;
    cfg.max_iterations = iters;
    cfg.cost_tolerance = 0.0;
    NmpcSolver solver(cfg, pf);
    const auto r = solver.solve(x0, ref, params, Clock::now() + std::chrono::seconds(10));
    EXPECT_EQ(r.iterations, iters);
    // The returned cost is the cost of the returned inputs.
    EXPECT_NEAR(solver.rollout_cost(x0, solver.predicted_inputs(), params), r.cost,
                1e-9 * std::max(1.0, r.cost));
    costs.push_back(r.cost);
  }
  // Each iteration lowers the cost (the line search accepts only strict descent; here by
  // 3-30 % each), and five of them remove a substantial part of it.
  EXPECT_LT(costs[0], 0.9 * initial) << "cold start " << initial;
  EXPECT_LT(costs.back(), 0.5 * initial) << "cold start " << initial;
  for (std::size_t i = 1; i < costs.size(); ++i) {
    EXPECT_LT(costs[i], costs[i - 1]) << i + 1 << " iterations";
  }
}

TEST(NmpcController, ThrustBeyondTheLimitIsSaturatedNotNan) {
  Config cfg;
  PlatformParams pf;
  NmpcController nmpc(cfg, pf);
  GeometricController geo(cfg, pf);
  // A reference accelerating upwards at 3 g needs 4 × the weight: beyond 50.485 N.
  Trajectory::Coefficients c = Trajectory::Coefficients::Zero(3, 3);
  c.col(0) = Eigen::Vector3d(0, 0, 1);
  c.col(2) = Eigen::Vector3d(0, 0, 0.5 * 3.0 * kGravity);
  Trajectory up;
  up.add_piece(3.0, c);
  for (Controller* ctl : {static_cast<Controller*>(&nmpc), static_cast<Controller*>(&geo)}) {
    const SolveResult r = ctl->track(odometry_at(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(),
                                                 Eigen::Matrix3d::Identity(), 0.0),
                                     up, constant_yaw(0.0));
    EXPECT_TRUE(r.saturated) << ctl->name();
    EXPECT_EQ(r.status, Status::kSaturated) << ctl->name();
    EXPECT_TRUE(std::isfinite(r.command.thrust_n) && r.command.body_rate_rads.allFinite());
    EXPECT_LE(r.command.thrust_n, pf.max_thrust_n + 1e-12);
    EXPECT_NEAR(r.command.thrust_n, pf.max_thrust_n, 1e-6) << ctl->name();
    EXPECT_LE(r.command.body_rate_rads.cwiseAbs().maxCoeff(), pf.max_body_rate_rads + 1e-12);
  }
  for (const Input& u : nmpc.solver().predicted_inputs()) {
    EXPECT_TRUE((u.array() >= nmpc.solver().input_lower().array() - 1e-12).all());
    EXPECT_TRUE((u.array() <= nmpc.solver().input_upper().array() + 1e-12).all());
  }
}

TEST(NmpcController, NanStateAndNanReferenceAreStatuses) {
  Config cfg;
  PlatformParams pf;
  NmpcController nmpc(cfg, pf);
  GeometricController geo(cfg, pf);
  const ReferenceHorizon ref = hold_horizon(Eigen::Vector3d(0, 0, 1), 0.0, 0.0, 0.05);
  OdometryState bad = odometry_at(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(),
                                  Eigen::Matrix3d::Identity(), 0.0);
  bad.v_world.y() = std::nan("");
  ReferenceHorizon bad_ref = ref;
  bad_ref.nodes[7].a_world.z() = std::nan("");
  const OdometryState good = odometry_at(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(),
                                         Eigen::Matrix3d::Identity(), 0.0);
  for (Controller* ctl : {static_cast<Controller*>(&nmpc), static_cast<Controller*>(&geo)}) {
    SolveResult r = ctl->compute(bad, ref);
    EXPECT_EQ(r.status, Status::kInvalidState) << ctl->name();
    EXPECT_TRUE(std::isfinite(r.command.thrust_n) && r.command.body_rate_rads.allFinite());
    EXPECT_LT(r.command.thrust_n, pf.hover_thrust_n());
    EXPECT_EQ(r.command.body_rate_rads.norm(), 0.0);
    bad_ref.nodes[0].p_world.x() = ctl == &geo ? std::nan("") : 0.0;  // geometric reads node 0
    r = ctl->compute(good, bad_ref);
    EXPECT_EQ(r.status, Status::kInvalidReference) << ctl->name();
    EXPECT_TRUE(std::isfinite(r.command.thrust_n));
  }
}

TEST(NmpcController, HoverAtTheReferenceCommandsHoverThrust) {
  Config cfg;
  cfg.input_delay_s = 0.0;
  PlatformParams pf;
  NmpcController nmpc(cfg, pf);
  GeometricController geo(cfg, pf);
  const ReferenceHorizon ref = hold_horizon(Eigen::Vector3d(1, 2, 3), 0.5, 0.0, 0.05);
  const OdometryState s =
      odometry_at(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Zero(), so3::rot_z(0.5), 0.0);
  for (Controller* ctl : {static_cast<Controller*>(&nmpc), static_cast<Controller*>(&geo)}) {
    const SolveResult r = ctl->compute(s, ref);
    EXPECT_NEAR(r.command.thrust_n, pf.hover_thrust_n(), 1e-6) << ctl->name();
    EXPECT_LT(r.command.body_rate_rads.norm(), 1e-6) << ctl->name();
    EXPECT_FALSE(r.saturated);
  }
}

TEST(GeometricController, ZeroErrorGivesTheFlatnessFeedForward) {
  Config cfg;
  PlatformParams pf;
  GeometricController geo(cfg, pf);
  FigureEight f8;
  const Trajectory traj = f8.trajectory();
  ReferenceHorizon ref;
  const auto yaw = [](double t) { return YawSample{0.5 * t, 0.5}; };
  sample_horizon(traj, yaw, 2.0, 0.05, ref);
  const FlatState fs = flat_state(ref.nodes[0], ModelParams{});
  const OdometryState s = odometry_at(ref.nodes[0].p_world, ref.nodes[0].v_world,
                                      fs.q_world_body.toRotationMatrix(), 2.0);
  const SolveResult r = geo.compute(s, ref);
  EXPECT_NEAR(r.command.thrust_n, fs.thrust_n, 1e-9);
  EXPECT_LT((r.command.body_rate_rads - fs.body_rate_rads).norm(), 1e-9);
}

TEST(NmpcController, WarmStartNeedsFewerIterationsThanAColdStart) {
  Config cfg;
  cfg.max_iterations = 20;
  cfg.max_solve_ms = 1e4;  // iteration counts only: no wall-clock budget on a loaded machine
  cfg.cost_tolerance = 1e-8;
  cfg.input_delay_s = 0.0;
  PlatformParams pf;
  FigureEight f8;
  const Trajectory traj = f8.trajectory();
  NmpcController warm(cfg, pf);
  ReferencePoint r0 = sample_reference(traj, constant_yaw(0.0), 0.0);
  const FlatState fs = flat_state(r0, ModelParams{});
  OdometryState s = odometry_at(r0.p_world + Eigen::Vector3d(0.2, 0, 0), r0.v_world,
                                fs.q_world_body.toRotationMatrix(), 0.0);
  warm.track(s, traj, constant_yaw(0.0));
  // Next call 20 ms later at the state the plan predicted.
  const State x1 = warm.solver().predicted_states()[0];
  const auto& xs = warm.solver().predicted_states();
  const State x_pred = xs[0] + 0.4 * (xs[1] - xs[0]);
  (void)x1;
  OdometryState s1 = odometry_at(x_pred.segment<3>(kPos), x_pred.segment<3>(kVel),
                                 state_quaternion(x_pred).normalized().toRotationMatrix(), 0.02);
  const SolveResult rw = warm.track(s1, traj, constant_yaw(0.0));
  NmpcController cold(cfg, pf);
  const SolveResult rc = cold.track(s1, traj, constant_yaw(0.0));
  EXPECT_LT(rw.iterations, rc.iterations);
  EXPECT_NEAR(rw.cost, rc.cost, 0.05 * rc.cost + 1e-6);
}

TEST(NmpcController, ConfigValidation) {
  PlatformParams pf;
  Config c;
  c.weight_thrust = 0.0;
  EXPECT_THROW(NmpcController(c, pf), Error);
  c = Config{};
  c.max_iterations = 0;
  EXPECT_THROW(NmpcController(c, pf), Error);
  c = Config{};
  c.min_thrust_n = pf.max_thrust_n + 1.0;
  EXPECT_THROW(NmpcController(c, pf), Error);
}

}  // namespace
}  // namespace earol::nmpc
