// Kernels of earol::core: the Lie-group maps in every filter step, trajectory evaluation.
#include <benchmark/benchmark.h>

#include "earol/core/se3.hpp"
#include "earol/core/trajectory.hpp"

namespace {

void BM_So3ExpWithJacobian(benchmark::State& state) {
  Eigen::Vector3d w(0.3, -0.2, 0.9);
  Eigen::Matrix3d J;
  for (auto _ : state) {
    benchmark::DoNotOptimize(earol::so3::exp(w, &J));
    w.x() += 1e-12;
  }
}
BENCHMARK(BM_So3ExpWithJacobian);

void BM_So3Log(benchmark::State& state) {
  const Eigen::Matrix3d R = earol::so3::exp(Eigen::Vector3d(0.3, -0.2, 0.9));
  for (auto _ : state) benchmark::DoNotOptimize(earol::so3::log(R));
}
BENCHMARK(BM_So3Log);

void BM_Se3ExpWithJacobian(benchmark::State& state) {
  earol::se3::Vec6 xi;
  xi << 0.1, 0.2, -0.3, 0.3, -0.2, 0.9;
  earol::se3::Mat6 J;
  for (auto _ : state) benchmark::DoNotOptimize(earol::se3::exp(xi, &J));
}
BENCHMARK(BM_Se3ExpWithJacobian);

void BM_TrajectoryJerk(benchmark::State& state) {
  earol::Trajectory traj;
  for (int i = 0; i < 30; ++i)
    traj.add_piece(0.5, earol::Trajectory::Coefficients::Random(3, 8));
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(traj.jerk(t));
    t += 0.001;
    if (t > traj.duration()) t = 0.0;
  }
}
BENCHMARK(BM_TrajectoryJerk);

}  // namespace
