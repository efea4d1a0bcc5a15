// Short closed loops (a few seconds of simulated flight): offset-free hover under mass
// mismatch, drag and a steady push; the figure-8 at 3 m/s against the independent test plant
// and, when earol::sim is built, against the simulator's quadrotor; a climb beyond the
// thrust limit.
#include <gtest/gtest.h>

#include <memory>

#include "earol/nmpc/geometric_controller.hpp"
#include "earol/nmpc/nmpc_controller.hpp"
#include "earol/nmpc/reference_trajectories.hpp"
#include "lag_plant.hpp"
#ifdef EAROL_HAVE_SIM
#include "earol/sim/quadrotor.hpp"
#endif

namespace earol::nmpc {
namespace {

struct LoopStats {
  double rmse_m = 0.0;
  double max_err_m = 0.0;
  double final_err_m = 0.0;
  int saturated_calls = 0;
  bool finite = true;
};

/// Run `controller` at 50 Hz on `plant` (anything with odometry() and step()) from t0 to t1.
template <typename Plant>
LoopStats fly(Plant& plant, Controller& controller, const Trajectory& traj, const YawProfile& yaw,
              double duration_s, double eval_from_s = 0.0) {
  LoopStats out;
  double sq = 0.0;
  long n = 0;
  const double t_start = plant.odometry().stamp_s;
  while (plant.odometry().stamp_s < t_start + duration_s - 1e-9) {
    const SolveResult r = controller.track(plant.odometry(), traj, yaw);
    out.finite =
        out.finite && std::isfinite(r.command.thrust_n) && r.command.body_rate_rads.allFinite();
    out.saturated_calls += r.saturated;
    for (int i = 0; i < 20; ++i) {
      plant.step(r.command, 1e-3);
      const OdometryState s = plant.odometry();
      const double e =
          (s.T_world_body.translation() - traj.position(s.stamp_s - traj.start_time_s())).norm();
      out.final_err_m = e;
      if (s.stamp_s - t_start < eval_from_s) continue;
      sq += e * e;
      ++n;
      out.max_err_m = std::max(out.max_err_m, e);
    }
  }
  out.rmse_m = std::sqrt(sq / std::max<long>(n, 1));
  return out;
}

std::vector<std::unique_ptr<Controller>> both(const Config& cfg, const PlatformParams& pf) {
  std::vector<std::unique_ptr<Controller>> v;
  v.push_back(std::make_unique<NmpcController>(cfg, pf));
  v.push_back(std::make_unique<GeometricController>(cfg, pf));
  return v;
}

TEST(ClosedLoop, HoverIsOffsetFreeUnderMassMismatchDragAndAPush) {
  const PlatformParams pf;
  const Trajectory hold = Trajectory::hold(Eigen::Vector3d(0.5, 0.0, 2.2), 10.0);
  for (const bool estimate : {true, false}) {
    Config cfg;
    cfg.estimate_disturbance = estimate;
    for (auto& ctl : both(cfg, pf)) {
      testing::LagPlant plant;
      plant.platform = pf;
      plant.p = Eigen::Vector3d(0.0, 0.0, 2.0);
      plant.thrust_n = pf.hover_thrust_n();
      plant.external_acc_world = Eigen::Vector3d(0.6, -0.4, 0.0);  // steady wind
      const LoopStats s = fly(plant, *ctl, hold, constant_yaw(0.3), 5.0);
      ASSERT_TRUE(s.finite);
      if (estimate) {
        EXPECT_LT(s.final_err_m, 0.01) << ctl->name();
        EXPECT_NEAR(ctl->estimator().thrust_scale_error(), 1.0 / 1.1 - 1.0, 0.05);
      } else {
        EXPECT_GT(s.final_err_m, 0.02) << ctl->name() << ": without the estimator an offset stays";
      }
    }
  }
}

template <typename Plant>
void figure_eight_check(Plant make_plant(const PlatformParams&, const Trajectory&)) {
  const PlatformParams pf;
  Config cfg;
  FigureEight f8;
  f8.laps = 0.5;
  const Trajectory traj = f8.trajectory();
  double rmse[2];
  int i = 0;
  for (auto& ctl : both(cfg, pf)) {
    Plant plant = make_plant(pf, traj);
    const LoopStats s = fly(plant, *ctl, traj, constant_yaw(0.0), 3.0);
    ASSERT_TRUE(s.finite);
    EXPECT_LT(s.rmse_m, ctl->name() == std::string("nmpc") ? 0.05 : 0.1) << ctl->name();
    rmse[i++] = s.rmse_m;
  }
  EXPECT_LT(rmse[0], rmse[1]) << "NMPC should beat the geometric baseline";
}

testing::LagPlant lag_plant_on(const PlatformParams& pf, const Trajectory& traj) {
  testing::LagPlant plant;
  plant.platform = pf;
  const ReferencePoint r0 = sample_reference(traj, constant_yaw(0.0), 0.0);
  plant.p = r0.p_world;
  plant.v = r0.v_world;
  plant.R = flat_state(r0, ModelParams{}).q_world_body.toRotationMatrix();
  plant.thrust_n = 1.1 * pf.hover_thrust_n();
  return plant;
}

TEST(ClosedLoop, FigureEightAgainstTheTestPlant) {
  figure_eight_check<testing::LagPlant>(&lag_plant_on);
}

#ifdef EAROL_HAVE_SIM
/// The simulator's quadrotor behind the plant interface of `fly`.
struct SimPlant {
  std::shared_ptr<sim::Quadrotor> quad;
  OdometryState odometry() const {
    const sim::QuadrotorState& s = quad->state();
    OdometryState o;
    o.stamp_s = s.t_s;
    o.T_world_body.linear() = s.R_world_body;
    o.T_world_body.translation() = s.p_world;
    o.v_world = s.v_world;
    o.omega_body = s.omega_body;
    o.health = OdometryHealth::kOk;
    return o;
  }
  void step(const ControlCommand& c, double dt_s) { quad->step(c, dt_s); }
};

SimPlant sim_plant_on(const PlatformParams& pf, const Trajectory& traj) {
  sim::QuadrotorConfig qc;
  qc.mass_scale = 1.1;  // the mismatch: +10 % mass, drag and motor lag on
  auto quad = std::make_shared<sim::Quadrotor>(pf, qc);
  const ReferencePoint r0 = sample_reference(traj, constant_yaw(0.0), 0.0);
  sim::QuadrotorState s0;
  s0.p_world = r0.p_world;
  s0.v_world = r0.v_world;
  s0.R_world_body = flat_state(r0, ModelParams{}).q_world_body.toRotationMatrix();
  s0.rotor_thrust_n.setConstant(1.1 * pf.hover_thrust_n() / 4.0);
  quad->reset(s0);
  return SimPlant{quad};
}

TEST(ClosedLoop, FigureEightAgainstTheSimulatorQuadrotor) {
  figure_eight_check<SimPlant>(&sim_plant_on);
}
#endif

TEST(ClosedLoop, ClimbBeyondTheThrustLimitStaysWithinBoundsWithoutNan) {
  const PlatformParams pf;
  Config cfg;
  Trajectory::Coefficients c = Trajectory::Coefficients::Zero(3, 3);
  c.col(0) = Eigen::Vector3d(0, 0, 1.5);
  c.col(2) = Eigen::Vector3d(0, 0, 0.5 * 3.0 * kGravity);  // 3 g up: ~4 × weight needed
  Trajectory up;
  up.add_piece(2.0, c);
  for (auto& ctl : both(cfg, pf)) {
    testing::LagPlant plant;
    plant.platform = pf;
    plant.p = Eigen::Vector3d(0, 0, 1.5);
    plant.thrust_n = pf.hover_thrust_n();
    const LoopStats s = fly(plant, *ctl, up, constant_yaw(0.0), 1.0);
    EXPECT_TRUE(s.finite) << ctl->name();
    EXPECT_GT(s.saturated_calls, 40) << ctl->name();  // of 50 calls
    // Best effort within bounds: full thrust, upright, so the climb is as fast as possible
    // (a = 50.485/(1.1·1.89) − g ≈ 14.5 m/s² after the rotor lag).
    EXPECT_GT(plant.p.z(), 1.5 + 0.5 * 12.0 * 1.0) << ctl->name();
    EXPECT_LT(std::hypot(plant.p.x(), plant.p.y()), 0.02) << ctl->name();
  }
}

}  // namespace
}  // namespace earol::nmpc
