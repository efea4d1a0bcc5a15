// earol::sim kernels: one MID360 frame against `outdoor`, a recording's speed, one RK4 step.
#include <benchmark/benchmark.h>

#include "earol/sim/mid360.hpp"
#include "earol/sim/quadrotor.hpp"
#include "earol/sim/recording.hpp"

namespace {

using earol::sim::World;

// One 20,000-shot frame (tilted mount, range noise, airframe) at 2 m in the outdoor world,
// between the containers and the vegetation; the goal is ≤ 5 ms on one core.
void BM_Mid360FrameOutdoor(benchmark::State& state) {
  const World world = World::builtin("outdoor");
  const earol::LidarParams lidar;
  const earol::sim::Mid360 sensor(lidar);
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  T_world_body.translation() = Eigen::Vector3d(-24.0, -10.0, 2.0);
  const Eigen::Isometry3d T_world_lidar = T_world_body * lidar.T_body_lidar();
  double t = 10.0;
  std::size_t points = 0;
  for (auto _ : state) {
    const earol::LidarScan scan = sensor.scan(world, [&](double) { return T_world_lidar; }, t);
    points += scan.points.size();
    t += 0.1;
    benchmark::DoNotOptimize(scan.points.data());
  }
  state.counters["shots"] = static_cast<double>(sensor.shots_per_frame());
  state.counters["returns"] = static_cast<double>(points) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Mid360FrameOutdoor)->Unit(benchmark::kMillisecond);

// A single ray against `outdoor` (BVH + ground + moving target).
void BM_RaycastOutdoor(benchmark::State& state) {
  const World world = World::builtin("outdoor");
  const earol::sim::Mid360 sensor{earol::LidarParams{}};
  std::int64_t k = 0;
  earol::sim::RayHit hit;
  const Eigen::Vector3d o(-24.0, -10.0, 1.9);
  for (auto _ : state) {
    const Eigen::Vector3d d = sensor.direction(k++);
    benchmark::DoNotOptimize(world.raycast(o, Eigen::Vector3d(d.x(), d.y(), -d.z()), 40.0, 1.0, &hit));
  }
}
BENCHMARK(BM_RaycastOutdoor);

// Recording speed: seconds of the maze flight (IMU 200 Hz, LiDAR 200 kpts/s, ground truth)
// per second of compute; `earol record` of a 60 s maze flight needs ≥ 5×.
void BM_RecordMaze(benchmark::State& state) {
  const World world = World::builtin("maze");
  const earol::sim::FlightPath path = earol::sim::FlightPath::builtin("maze", 1);
  const earol::VehicleConfig vehicle;
  earol::sim::RecordConfig cfg;
  cfg.seed = 1;
  cfg.max_duration_s = static_cast<double>(state.range(0));
  for (auto _ : state) {
    const earol::sim::Recording rec = earol::sim::record_flight(world, path, vehicle, cfg);
    benchmark::DoNotOptimize(rec.scans.data());
  }
  state.counters["sim_s_per_s"] = benchmark::Counter(
      cfg.max_duration_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RecordMaze)->Arg(10)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// One 1 ms RK4 step of the quadrotor with its rate loop and motor lag.
void BM_QuadrotorStep(benchmark::State& state) {
  earol::sim::Quadrotor q{earol::PlatformParams{}};
  earol::sim::QuadrotorState s;
  s.p_world = Eigen::Vector3d(0, 0, 100);
  s.rotor_thrust_n.setConstant(q.mass_kg() * earol::kGravity / 4.0);
  q.reset(s);
  earol::ControlCommand cmd;
  cmd.thrust_n = q.mass_kg() * earol::kGravity;
  cmd.body_rate_rads = Eigen::Vector3d(0.01, -0.01, 0.02);
  for (auto _ : state) {
    q.step(cmd, 1e-3);
    benchmark::DoNotOptimize(q.state());
  }
}
BENCHMARK(BM_QuadrotorStep);

}  // namespace
