// earol::tracking kernels on the simulator's MID360 frames of the moving ring: RingDetector on
// whole frames (what `earol bench map` reports as ring_detect_ms_median), on the tracker's
// region of interest (what the flight stack runs once a track exists), and one tracker step.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <vector>

#include "earol/core/platform.hpp"
#include "earol/sim/mid360.hpp"
#include "earol/sim/target.hpp"
#include "earol/sim/world.hpp"
#include "earol/tracking/ring_detector.hpp"
#include "earol/tracking/ring_tracker.hpp"

namespace {

namespace es = earol::sim;
namespace et = earol::tracking;

struct Frame {
  std::vector<Eigen::Vector3d> points_world;
  Eigen::Vector3d origin_world;
  Eigen::Vector3d ring_center_world;
};

/// Frames every 0.1 s from a hovering tilted MID360 that faces the ring.
std::vector<Frame> frames_of(const es::World& world, const Eigen::Vector3d& hover_world, double t0,
                             int count) {
  earol::LidarParams lidar;
  lidar.mount = earol::LidarMount::kTilted;
  const es::Mid360 sensor(lidar);
  std::vector<Frame> frames;
  for (int i = 0; i < count; ++i) {
    const double t = t0 + 0.1 * i;
    Eigen::Vector3d ring = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < world.dynamic_count(); ++k) {
      const es::Shape s = world.dynamic_shape_at(k, t + 0.05);
      if (s.type == es::ShapeType::kRing) ring = s.T_world_shape.translation();
    }
    Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
    T_world_body.translation() = hover_world;
    T_world_body.linear() =
        Eigen::AngleAxisd(std::atan2(ring.y() - hover_world.y(), ring.x() - hover_world.x()),
                          Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    const Eigen::Isometry3d T_world_lidar = T_world_body * lidar.T_body_lidar();
    const earol::LidarScan scan = sensor.scan(
        world, [&](double) { return T_world_lidar; }, t, world.info().crop_above_m);
    Frame f;
    f.origin_world = T_world_lidar.translation();
    f.ring_center_world = ring;
    for (const earol::LidarPoint& p : scan.points)
      f.points_world.push_back(T_world_lidar * p.position());
    frames.push_back(std::move(f));
  }
  return frames;
}

// The test scenarios of tests/tracking/test_ring_sim.cpp (ring within 1.2–5 m).
std::vector<Frame> outdoor_frames() {
  return frames_of(es::World::builtin("outdoor"), Eigen::Vector3d(0.0, -8.3, 1.5), 3.0, 40);
}

std::vector<Frame> maze_frames() {
  es::World world = es::World::builtin("maze");
  es::TargetConfig tc;
  tc.speed_mps = 0.8;
  es::GroundTarget({Eigen::Vector2d(6.2, 2.6), Eigen::Vector2d(7.8, 2.6), Eigen::Vector2d(7.8, 7.0),
                    Eigen::Vector2d(6.2, 7.0)},
                   tc)
      .add_to(world);
  return frames_of(world, Eigen::Vector3d(7.0, 4.8, 1.0), 1.0, 40);
}

void run_detect(benchmark::State& state, const std::vector<Frame>& frames, bool with_roi) {
  const et::RingDetector detector;
  std::size_t i = 0, detected = 0, n = 0;
  for (auto _ : state) {
    const Frame& f = frames[i++ % frames.size()];
    std::optional<et::RegionOfInterest> roi;
    if (with_roi)
      roi = et::RegionOfInterest{f.ring_center_world + Eigen::Vector3d(0.1, -0.1, 0.0), 2.0};
    const et::RingDetectionResult r = detector.detect(f.points_world, f.origin_world, roi);
    detected += r.detected();
    ++n;
    benchmark::DoNotOptimize(r.rings.data());
  }
  state.counters["points"] = static_cast<double>(frames.front().points_world.size());
  state.counters["detected_share"] = static_cast<double>(detected) / static_cast<double>(n);
}

void BM_RingDetectOutdoor(benchmark::State& state) { run_detect(state, outdoor_frames(), false); }
void BM_RingDetectMaze(benchmark::State& state) { run_detect(state, maze_frames(), false); }
void BM_RingDetectOutdoorRoi(benchmark::State& state) { run_detect(state, outdoor_frames(), true); }
void BM_RingDetectMazeRoi(benchmark::State& state) { run_detect(state, maze_frames(), true); }
BENCHMARK(BM_RingDetectOutdoor)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RingDetectMaze)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RingDetectOutdoorRoi)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RingDetectMazeRoi)->Unit(benchmark::kMillisecond);

// One Kalman step with a detection (predict, gate, update).
void BM_TrackerUpdate(benchmark::State& state) {
  et::RingTracker tracker;
  double t = 0.0;
  for (auto _ : state) {
    t += 0.1;
    const et::TrackerUpdate u = tracker.update(t, Eigen::Vector3d(t, 0.5 * t, 1.3));
    benchmark::DoNotOptimize(u.mahalanobis2);
  }
}
BENCHMARK(BM_TrackerUpdate)->Unit(benchmark::kMicrosecond);

}  // namespace
