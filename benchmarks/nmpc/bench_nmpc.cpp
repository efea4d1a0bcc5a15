// Kernels of earol::nmpc: one NMPC solve at N = 20 (warm-started, as at 50 Hz in flight, and
// cold), one geometric controller step, one RK4 step with Jacobians.
#include <benchmark/benchmark.h>

#include "earol/nmpc/geometric_controller.hpp"
#include "earol/nmpc/nmpc_controller.hpp"
#include "earol/nmpc/reference_trajectories.hpp"

namespace {

using namespace earol;
using namespace earol::nmpc;

OdometryState state_near(const Trajectory& traj, double t) {
  const ReferencePoint r = sample_reference(traj, constant_yaw(0.0), t);
  const FlatState fs = flat_state(r, ModelParams{});
  OdometryState s;
  s.stamp_s = t;
  s.T_world_body.linear() = fs.q_world_body.toRotationMatrix();
  s.T_world_body.translation() = r.p_world + Eigen::Vector3d(0.05, -0.03, 0.02);
  s.v_world = r.v_world;
  s.health = OdometryHealth::kOk;
  return s;
}

// The flight case: consecutive calls 20 ms apart along the figure-8, each warm-started from
// the previous plan (real-time iterations).
void BM_NmpcSolveN20Warm(benchmark::State& st) {
  Config cfg;
  PlatformParams pf;
  NmpcController ctl(cfg, pf);
  FigureEight f8;
  f8.laps = 50.0;
  const Trajectory traj = f8.trajectory();
  ReferenceHorizon ref;
  double t = 0.0;
  for (auto _ : st) {
    st.PauseTiming();
    const OdometryState s = state_near(traj, t);
    sample_horizon(traj, constant_yaw(0.0), t, ctl.horizon_dt_s(), ref);
    t += 0.02;
    if (t > traj.duration() - 2.0) t = 0.0;
    st.ResumeTiming();
    benchmark::DoNotOptimize(ctl.compute(s, ref));
  }
}
BENCHMARK(BM_NmpcSolveN20Warm)->Unit(benchmark::kMicrosecond);

// Without a warm start (first call, or after a reset).
void BM_NmpcSolveN20Cold(benchmark::State& st) {
  Config cfg;
  PlatformParams pf;
  NmpcController ctl(cfg, pf);
  FigureEight f8;
  const Trajectory traj = f8.trajectory();
  const OdometryState s = state_near(traj, 1.0);
  ReferenceHorizon ref;
  sample_horizon(traj, constant_yaw(0.0), 1.0, ctl.horizon_dt_s(), ref);
  for (auto _ : st) {
    ctl.reset();
    benchmark::DoNotOptimize(ctl.compute(s, ref));
  }
}
BENCHMARK(BM_NmpcSolveN20Cold)->Unit(benchmark::kMicrosecond);

void BM_GeometricStep(benchmark::State& st) {
  Config cfg;
  PlatformParams pf;
  GeometricController ctl(cfg, pf);
  FigureEight f8;
  const Trajectory traj = f8.trajectory();
  ReferenceHorizon ref;
  sample_horizon(traj, constant_yaw(0.0), 1.0, 0.05, ref);
  OdometryState s = state_near(traj, 1.0);
  for (auto _ : st) {
    s.stamp_s += 0.02;
    benchmark::DoNotOptimize(ctl.compute(s, ref));
  }
}
BENCHMARK(BM_GeometricStep)->Unit(benchmark::kMicrosecond);

void BM_Rk4StepWithJacobians(benchmark::State& st) {
  State x = make_state(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0.5, -1, 0.2),
                       Eigen::Quaterniond(0.9, 0.1, -0.2, 0.3).normalized());
  Input u;
  u << 20.0, 0.3, -0.4, 0.5;
  ModelParams p;
  StateMatrix A;
  InputMatrix B;
  for (auto _ : st) {
    benchmark::DoNotOptimize(rk4_step(x, u, 0.05, p, &A, &B));
    benchmark::DoNotOptimize(A);
  }
}
BENCHMARK(BM_Rk4StepWithJacobians);

}  // namespace
