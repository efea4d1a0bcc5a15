// RingDetector + RingTracker on the simulator's MID360 scans of the moving ring (1 m diameter,
// 8 cm band, on a mast on a ground vehicle). Issue 6 asks for a detection rate ≥ 90 % of the
// frames with the ring in view within 5 m, a median centre error ≤ 5 cm and a tracker
// velocity within 0.2 m/s after 1 s of tracking; this test asserts exactly those goals.
//
// "In view" (decided from the ground truth, never from the detector): the ring centre lies
// inside the sensor's field of view (elevation band of the MID360 in the sensor frame), at
// most 5 m from the sensor, and the frame holds at least kMinRingReturns returns on the ring
// (within 6 cm of its mid-circle). A 3-D circle of known radius has 5 degrees of freedom and
// each return constrains 2 (axial and radial offset), so 3 returns fix it; a consensus needs
// returns beyond the minimal sample, hence 3 + 2 = 5. Frames with 5 returns stay in the
// denominator even though the detector asks for 6 inliers: hard frames are not excluded.
//
// PCL's SACMODEL_CIRCLE3D (RANSAC) is the trusted reference for the circle fit: on the same
// points around the ring it must find the same ring, and our centre must be at least as close
// to the truth.
#include <gtest/gtest.h>

#ifdef EAROL_HAVE_SIM

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "earol/core/platform.hpp"
#include "earol/sim/mid360.hpp"
#include "earol/sim/target.hpp"
#include "earol/sim/world.hpp"
#include "earol/tracking/ring_detector.hpp"
#include "earol/tracking/ring_tracker.hpp"

#ifdef EAROL_HAVE_PCL
#include <pcl/ModelCoefficients.h>
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>
#endif

namespace et = earol::tracking;
namespace es = earol::sim;
using Eigen::Vector3d;

namespace {

constexpr int kMinRingReturns = 5;
constexpr double kMaxRangeM = 5.0;

struct Frame {
  double t_s = 0.0;  ///< stamp of the ring's returns
  Vector3d origin_world;
  std::vector<Vector3d> points_world;
  Vector3d ring_center_world;  ///< ground truth at the ring's returns' time
  Vector3d ring_axis_world;
  Vector3d ring_velocity_world;
  double range_m = 0.0;
  bool center_in_fov = false;
  int ring_returns = 0;  ///< returns on the true ring (visibility)
  bool in_view() const {
    return center_in_fov && range_m <= kMaxRangeM && ring_returns >= kMinRingReturns;
  }
};

/// The ring shape among the world's dynamic objects, at time t.
bool ring_at(const es::World& world, double t, es::Shape* ring) {
  for (std::size_t k = 0; k < world.dynamic_count(); ++k) {
    const es::Shape s = world.dynamic_shape_at(k, t);
    if (s.type == es::ShapeType::kRing) {
      *ring = s;
      return true;
    }
  }
  return false;
}

/// A hovering, tilted-mount MID360 that yaws towards the ring (as the perception-aware yaw
/// planner would), frames every 0.1 s over [t0, t1).
std::vector<Frame> simulate(const es::World& world, const Vector3d& hover_world, double t0,
                            double t1, std::uint64_t seed) {
  earol::LidarParams lidar;
  lidar.mount = earol::LidarMount::kTilted;
  es::Mid360Config mc;
  mc.seed = seed;
  const es::Mid360 sensor(lidar, mc);
  std::vector<Frame> frames;
  for (double t = t0; t < t1 - 1e-9; t += 0.1) {
    es::Shape ring;
    if (!ring_at(world, t + 0.05, &ring)) break;
    const Vector3d c_mid = ring.T_world_shape.translation();
    Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
    T_world_body.translation() = hover_world;
    T_world_body.linear() =
        Eigen::AngleAxisd(std::atan2(c_mid.y() - hover_world.y(), c_mid.x() - hover_world.x()),
                          Vector3d::UnitZ())
            .toRotationMatrix();
    const Eigen::Isometry3d T_world_lidar = T_world_body * lidar.T_body_lidar();
    const earol::LidarScan scan = sensor.scan(
        world, [&](double) { return T_world_lidar; }, t, world.info().crop_above_m);
    Frame f;
    f.origin_world = T_world_lidar.translation();
    double time_sum = 0.0;
    int near = 0;
    for (const earol::LidarPoint& p : scan.points) {
      const Vector3d pw = T_world_lidar * p.position();
      f.points_world.push_back(pw);
      if ((pw - c_mid).norm() < 0.7) {
        time_sum += p.time_offset_s;
        ++near;
      }
    }
    f.t_s = t + (near > 0 ? time_sum / near : 0.05);
    ring_at(world, f.t_s, &ring);
    f.ring_center_world = ring.T_world_shape.translation();
    es::Shape later;
    ring_at(world, f.t_s + 0.01, &later);
    f.ring_velocity_world = (later.T_world_shape.translation() - f.ring_center_world) / 0.01;
    f.ring_axis_world = ring.T_world_shape.linear().col(2);
    const double mid_radius = 0.5 * (ring.dims.x() + ring.dims.y());  // outer and inner radius
    for (const Vector3d& pw : f.points_world)
      if (et::point_to_circle_distance(pw, f.ring_center_world, f.ring_axis_world, mid_radius) <
          0.06)
        ++f.ring_returns;
    f.range_m = (f.ring_center_world - f.origin_world).norm();
    const Vector3d c_lidar = T_world_lidar.inverse() * f.ring_center_world;
    const double elevation_deg = std::atan2(c_lidar.z(), c_lidar.head<2>().norm()) * 180.0 / M_PI;
    f.center_in_fov =
        elevation_deg >= lidar.min_elevation_deg && elevation_deg <= lidar.max_elevation_deg;
    frames.push_back(std::move(f));
  }
  return frames;
}

double median(std::vector<double> v) {
  if (v.empty()) return 1e9;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct Evaluation {
  int in_view = 0, detected = 0;
  int false_detections = 0;  ///< detections farther than 0.25 m from the ring, all frames
  int frames = 0;
  double median_error_m = 1e9;
  double velocity_error_median_mps = 1e9;
  double velocity_within_02 = 0.0;  ///< share of tracked frames (after 1 s) within 0.2 m/s
  int velocity_samples = 0;
  double track_error_median_m = 1e9;  ///< tracker position error when tracked
};

Evaluation evaluate(const std::vector<Frame>& frames, double crop_above_m) {
  et::RingDetectorConfig cfg;
  if (crop_above_m > 0.0) cfg.points_z_max_m = crop_above_m;  // the model's visible part
  const et::RingDetector detector(cfg);
  et::RingTracker tracker;
  Evaluation ev;
  std::vector<double> errors, v_errors, p_errors;
  double track_start = -1.0;
  for (const Frame& f : frames) {
    ++ev.frames;
    const et::RingDetectionResult r = detector.detect(f.points_world, f.origin_world);
    double best = 1e9;
    for (const et::RingDetection& d : r.rings) {
      const double e = (d.center_world - f.ring_center_world).norm();
      best = std::min(best, e);
      ev.false_detections += e > 0.25;
    }
    if (f.in_view()) {
      ++ev.in_view;
      // The detection of the ring: the detected ring closest to the truth within 0.25 m.
      if (best < 0.25) {
        ++ev.detected;
        errors.push_back(best);
      }
    }
    const et::TrackerUpdate u = tracker.update(f.t_s, r);
    if (u.status == et::TrackerUpdate::Status::kAcquired || !tracker.has_track())
      track_start = f.t_s;
    if (tracker.estimate().tracked)
      p_errors.push_back((tracker.estimate().p_world - f.ring_center_world).norm());
    if (tracker.estimate().tracked && f.t_s - track_start >= 1.0)
      v_errors.push_back((tracker.estimate().v_world - f.ring_velocity_world).norm());
  }
  ev.median_error_m = median(errors);
  ev.velocity_error_median_mps = median(v_errors);
  ev.track_error_median_m = median(p_errors);
  ev.velocity_samples = static_cast<int>(v_errors.size());
  if (!v_errors.empty())
    ev.velocity_within_02 = static_cast<double>(std::count_if(v_errors.begin(), v_errors.end(),
                                                              [](double e) { return e <= 0.2; })) /
                            static_cast<double>(v_errors.size());
  return ev;
}

void expect_goals(const Evaluation& ev, const std::string& name) {
  ::testing::Test::RecordProperty(name + "_in_view", ev.in_view);
  ::testing::Test::RecordProperty(name + "_detected", ev.detected);
  std::printf(
      "%s: ring in view within 5 m in %d frames, detected in %d (%.1f%%); median centre error %.3f "
      "m; "
      "%d false detections in %d frames; tracker: median position error %.3f m, velocity error "
      "after 1 s "
      "median %.3f m/s, %.0f%% within 0.2 m/s (%d frames)\n",
      name.c_str(), ev.in_view, ev.detected, 100.0 * ev.detected / std::max(1, ev.in_view),
      ev.median_error_m, ev.false_detections, ev.frames, ev.track_error_median_m,
      ev.velocity_error_median_mps, 100.0 * ev.velocity_within_02, ev.velocity_samples);
  EXPECT_GE(ev.in_view, 40) << name;
  EXPECT_GE(ev.detected, 0.9 * ev.in_view)
      << name << ": detection rate " << ev.detected << "/" << ev.in_view;
  EXPECT_LE(ev.median_error_m, 0.05) << name << ": median centre error";
  EXPECT_GE(ev.velocity_samples, 20) << name;
  EXPECT_LE(ev.velocity_error_median_mps, 0.2) << name << ": median velocity error after 1 s";
  EXPECT_GE(ev.velocity_within_02, 0.75) << name << ": share of tracked frames within 0.2 m/s";
  EXPECT_LE(ev.track_error_median_m, 0.1) << name << ": tracker locked on the ring";
}

std::vector<Frame> outdoor_frames() {
  // The built-in outdoor world's ring loops south of the open-air maze; hover north of its
  // straight leg (y = −11).
  const es::World world = es::World::builtin("outdoor");
  return simulate(world, Vector3d(0.0, -8.3, 1.5), 2.0, 12.0, 1);
}

std::vector<Frame> maze_frames() {
  // The maze with a ground vehicle looping in its first room, past a crate and the walls;
  // returns above 1.5 m are cropped as in the paper, so only the lower part of the ring is seen.
  es::World world = es::World::builtin("maze");
  es::TargetConfig tc;
  tc.speed_mps = 0.8;
  const es::GroundTarget target({Eigen::Vector2d(6.2, 2.6), Eigen::Vector2d(7.8, 2.6),
                                 Eigen::Vector2d(7.8, 7.0), Eigen::Vector2d(6.2, 7.0)},
                                tc);
  target.add_to(world);
  return simulate(world, Vector3d(7.0, 4.8, 1.0), 1.0, 7.0, 2);
}

#ifdef EAROL_HAVE_PCL
/// PCL's SACMODEL_CIRCLE3D on the points within 0.8 m of the true ring centre (above the
/// ground), against our detector on the same frame; both centres compared with the truth.
void compare_with_pcl(const std::vector<Frame>& frames, const std::string& name,
                      double crop_above_m) {
  pcl::console::setVerbosityLevel(
      pcl::console::L_ALWAYS);  // its sampler prints on degenerate samples
  et::RingDetectorConfig cfg;
  if (crop_above_m > 0.0) cfg.points_z_max_m = crop_above_m;
  const et::RingDetector detector(cfg);
  std::vector<double> ours, theirs;
  int pcl_found = 0, both = 0, normals_agree = 0;
  for (const Frame& f : frames) {
    if (!f.in_view()) continue;
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    for (const Vector3d& p : f.points_world)
      if ((p - f.ring_center_world).norm() < 0.8 && p.z() > 0.15)
        cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                       static_cast<float>(p.z())));
    if (cloud->size() < 3) continue;
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setModelType(pcl::SACMODEL_CIRCLE3D);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(0.05);
    seg.setRadiusLimits(0.40, 0.57);
    seg.setMaxIterations(2000);
    seg.setInputCloud(cloud);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coeffs;
    seg.segment(inliers, coeffs);
    if (coeffs.values.size() != 7 || inliers.indices.size() < 6) continue;
    const Vector3d c_pcl(coeffs.values[0], coeffs.values[1], coeffs.values[2]);
    const Vector3d n_pcl =
        Vector3d(coeffs.values[4], coeffs.values[5], coeffs.values[6]).normalized();
    const double e_pcl = (c_pcl - f.ring_center_world).norm();
    if (e_pcl > 0.25) continue;
    ++pcl_found;
    const et::RingDetectionResult r = detector.detect(f.points_world, f.origin_world);
    for (const et::RingDetection& d : r.rings) {
      const double e = (d.center_world - f.ring_center_world).norm();
      if (e > 0.25) continue;
      ++both;
      ours.push_back(e);
      theirs.push_back(e_pcl);
      normals_agree += std::abs(d.normal_world.dot(n_pcl)) > std::cos(15.0 * M_PI / 180.0);
      break;
    }
  }
  std::printf(
      "%s vs PCL SACMODEL_CIRCLE3D: PCL finds the ring in %d in-view frames (given the points near "
      "the truth), "
      "both in %d; median centre error ours %.3f m, PCL %.3f m; normals within 15° in %d\n",
      name.c_str(), pcl_found, both, median(ours), median(theirs), normals_agree);
  ASSERT_GE(both, 20) << name;
  EXPECT_GE(both, 0.9 * pcl_found) << name << ": we miss rings PCL finds on the same points";
  EXPECT_LE(median(ours), median(theirs) + 0.005)
      << name << ": centre less accurate than PCL's circle";
  EXPECT_GE(normals_agree, 0.9 * both) << name << ": ring normals disagree with PCL's";
}
#endif

}  // namespace

TEST(RingSim, OutdoorMovingRing) { expect_goals(evaluate(outdoor_frames(), 0.0), "outdoor"); }

TEST(RingSim, MazeMovingRing) {
  expect_goals(evaluate(maze_frames(), es::World::builtin("maze").info().crop_above_m), "maze");
}

#ifdef EAROL_HAVE_PCL
TEST(RingSim, AgreesWithPclCircle3d) {
  compare_with_pcl(outdoor_frames(), "outdoor", 0.0);
  compare_with_pcl(maze_frames(), "maze", es::World::builtin("maze").info().crop_above_m);
}
#endif

#else
TEST(RingSim, SkippedWithoutSimulator) { GTEST_SKIP() << "earol::sim is not built"; }
#endif
