// MID360 model: field of view, coverage growth, mount geometry, motion distortion, airframe.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/sim/mid360.hpp"
#include "earol/sim/target.hpp"

namespace earol::sim {
namespace {

Eigen::Isometry3d at(const Eigen::Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

// A closed room so every direction returns.
World room() {
  World w;
  w.ground().height_m = -5.0;
  w.add(Shape::box(Eigen::Vector3d(0, 0, 25.0), Eigen::Vector3d(60, 60, 1), 0.5));
  w.add(Shape::box(Eigen::Vector3d(20, 0, 0), Eigen::Vector3d(1, 60, 60), 0.5));
  w.add(Shape::box(Eigen::Vector3d(-20, 0, 0), Eigen::Vector3d(1, 60, 60), 0.5));
  w.add(Shape::box(Eigen::Vector3d(0, 20, 0), Eigen::Vector3d(60, 1, 60), 0.5));
  w.add(Shape::box(Eigen::Vector3d(0, -20, 0), Eigen::Vector3d(60, 1, 60), 0.5));
  return w;
}

LidarParams upright_noiseless() {
  LidarParams p;
  p.mount = LidarMount::kUpright;
  p.range_noise_std_m = 0.0;
  return p;
}

Mid360Config no_airframe() {
  Mid360Config c;
  c.airframe_returns = false;
  return c;
}

// Fraction of 1° × 1° cells of the FOV holding at least one point.
double coverage(const std::vector<LidarScan>& scans, const LidarParams& p) {
  const int n_el = static_cast<int>(p.max_elevation_deg - p.min_elevation_deg);
  std::set<int> cells;
  for (const LidarScan& s : scans) {
    for (const LidarPoint& q : s.points) {
      const double az = rad_to_deg(std::atan2(q.y, q.x)) + 180.0;
      const double el = rad_to_deg(std::atan2(q.z, std::hypot(q.x, q.y))) - p.min_elevation_deg;
      const int ia = std::min(359, static_cast<int>(az));
      const int ie = std::clamp(static_cast<int>(el), 0, n_el - 1);
      cells.insert(ia * n_el + ie);
    }
  }
  return static_cast<double>(cells.size()) / (360.0 * n_el);
}

TEST(Mid360, FrameFillsTheFieldOfView) {
  const World w = room();
  const LidarParams p = upright_noiseless();
  const Mid360 lidar(p, no_airframe());
  const LidarScan scan = lidar.scan(w, [](double) { return at(Eigen::Vector3d::Zero()); }, 0.0);
  EXPECT_EQ(lidar.shots_per_frame(), 20000);
  EXPECT_EQ(scan.points.size(), 20000u);  // a closed room: every shot returns
  EXPECT_NEAR(scan.duration_s, 0.1, 1e-12);
  // Azimuth: 36 bins of 10°, each within ±10 % of the mean; elevation: 59 bins of 1°, all hit,
  // none below −7° or above 52°.
  std::vector<int> az(36, 0), el(59, 0);
  float last_offset = -1.0f;
  for (const LidarPoint& q : scan.points) {
    const double a = rad_to_deg(std::atan2(q.y, q.x)) + 180.0;
    const double e = rad_to_deg(std::atan2(q.z, std::hypot(q.x, q.y)));
    ASSERT_GE(e, -7.0 - 1e-4);
    ASSERT_LE(e, 52.0 + 1e-4);
    az[std::min(35, static_cast<int>(a / 10.0))]++;
    el[std::clamp(static_cast<int>(e + 7.0), 0, 58)]++;
    ASSERT_GE(q.time_offset_s, last_offset);
    ASSERT_LT(q.time_offset_s, 0.1f);
    last_offset = q.time_offset_s;
  }
  for (int c : az) EXPECT_NEAR(c, 20000 / 36.0, 0.1 * 20000 / 36.0);
  for (int c : el) EXPECT_GT(c, 20000 / 59 / 3);
  std::set<int> lines;
  for (const LidarPoint& q : scan.points) lines.insert(q.line);
  EXPECT_EQ(lines.size(), 4u);
}

TEST(Mid360, CoverageGrowsWithIntegrationTime) {
  const World w = room();
  const LidarParams p = upright_noiseless();
  const Mid360 lidar(p, no_airframe());
  std::vector<LidarScan> scans;
  for (int k = 0; k < 10; ++k) {
    scans.push_back(lidar.scan(w, [](double) { return at(Eigen::Vector3d::Zero()); }, 0.1 * k));
  }
  const double one = coverage({scans.front()}, p);
  const double ten = coverage(scans, p);
  // Non-repetitive: ten frames fill the gaps of one (figures printed for the record).
  std::printf("FOV coverage (1°×1° cells): 1 frame %.1f %%, 10 frames %.1f %%\n", 100 * one, 100 * ten);
  EXPECT_LT(one, 0.6);
  EXPECT_GT(ten, 0.9);
  EXPECT_GT(ten, one + 0.3);
  // Consecutive frames are not identical (the pattern does not repeat).
  EXPECT_NE(scans[0].points[100].z, scans[1].points[100].z);
}

TEST(Mid360, TiltedPresetSeesAheadNotBehind) {
  // A small sphere 5 m ahead (or behind) at sensor height, nothing else.
  for (double side : {1.0, -1.0}) {
    LidarParams p;
    p.mount = LidarMount::kTilted;
    p.range_noise_std_m = 0.0;
    const Eigen::Isometry3d T_world_body = at(Eigen::Vector3d(0, 0, 1.0));
    const Eigen::Isometry3d T_world_lidar = T_world_body * p.T_body_lidar();
    const Eigen::Vector3d target = T_world_lidar.translation() + Eigen::Vector3d(5.0 * side, 0, 0);
    World w;
    w.ground().enabled = false;
    w.add(Shape::sphere(target, 0.25));
    const Mid360 lidar(p, no_airframe());
    int hits = 0;
    for (int k = 0; k < 5; ++k) {
      hits += static_cast<int>(lidar.scan(w, [&](double) { return T_world_lidar; }, 0.1 * k).points.size());
    }
    if (side > 0) {
      EXPECT_GT(hits, 10) << "point 5 m ahead must be visible";
    } else {
      EXPECT_EQ(hits, 0) << "point 5 m behind must not be visible";
    }
  }
  // Elevation bands in the body frame: ahead about −32°…+27°, behind −72°…−13°.
  LidarParams p;
  const Eigen::Matrix3d R = p.R_body_lidar();
  const Mid360 lidar(p, no_airframe());
  double ahead_max = -90, ahead_min = 90, behind_max = -90, behind_min = 90;
  for (std::int64_t k = 0; k < 200000; ++k) {
    const Eigen::Vector3d d = R * lidar.direction(k);
    const double el = rad_to_deg(std::asin(d.z()));
    const double az = rad_to_deg(std::atan2(d.y(), d.x()));
    if (std::abs(az) < 2.0) { ahead_max = std::max(ahead_max, el); ahead_min = std::min(ahead_min, el); }
    if (std::abs(std::abs(az) - 180.0) < 2.0) { behind_max = std::max(behind_max, el); behind_min = std::min(behind_min, el); }
  }
  EXPECT_NEAR(ahead_max, 27.0, 1.5);
  EXPECT_NEAR(ahead_min, -32.0, 1.5);
  EXPECT_NEAR(behind_max, -13.0, 1.5);
  EXPECT_NEAR(behind_min, -72.0, 1.5);
}

TEST(Mid360, EachPointIsCastFromThePoseAtItsOwnTime) {
  // Sensor moving at 5 m/s along +x towards a wall at x = 10 while turning about z: every
  // point, mapped with the true pose at its own time, lies on the wall.
  World w;
  w.ground().enabled = false;
  w.add(Shape::box(Eigen::Vector3d(10.5, 0, 0), Eigen::Vector3d(1, 200, 200), 0.5));
  const LidarParams p = upright_noiseless();
  Mid360Config cfg = no_airframe();
  cfg.pose_interval_s = 0.0;  // exact pose per shot
  const Mid360 lidar(p, cfg);
  auto pose = [](double t) {
    return at(Eigen::Vector3d(5.0 * t, 0, 0), Eigen::AngleAxisd(2.0 * t, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  };
  const LidarScan scan = lidar.scan(w, pose, 0.3);
  ASSERT_GT(scan.points.size(), 3000u);
  double worst = 0.0, worst_static = 0.0;
  for (const LidarPoint& q : scan.points) {
    const Eigen::Vector3d pw = pose(scan.stamp_s + q.time_offset_s) * q.position();
    worst = std::max(worst, std::abs(pw.x() - 10.0));
    const Eigen::Vector3d ps = pose(scan.stamp_s) * q.position();  // ignoring the motion
    worst_static = std::max(worst_static, std::abs(ps.x() - 10.0));
  }
  EXPECT_LT(worst, 2e-5);       // float storage of the points
  EXPECT_GT(worst_static, 0.3); // the frame is distorted by the motion, as a real one is
  // The default interpolated poses (every 0.1 ms) agree to far below the range noise.
  const Mid360 interp(p, no_airframe());
  const LidarScan s2 = interp.scan(w, pose, 0.3);
  ASSERT_EQ(s2.points.size(), scan.points.size());
  double worst_interp = 0.0;
  for (const LidarPoint& q : s2.points) {
    const Eigen::Vector3d pw = pose(s2.stamp_s + q.time_offset_s) * q.position();
    worst_interp = std::max(worst_interp, std::abs(pw.x() - 10.0));
  }
  EXPECT_LT(worst_interp, 1e-3);
}

TEST(Mid360, NoiseIntensityAirframeAndDeterminism) {
  World w = room();
  LidarParams p;  // tilted, 2 cm noise
  Mid360Config cfg;
  cfg.seed = 7;
  const Mid360 lidar(p, cfg);
  ASSERT_FALSE(lidar.airframe_lidar().empty());
  const Eigen::Isometry3d T_world_lidar = at(Eigen::Vector3d(0, 0, 1)) * p.T_body_lidar();
  auto pose = [&](double) { return T_world_lidar; };
  const LidarScan a = lidar.scan(w, pose, 1.0);
  const LidarScan b = lidar.scan(w, pose, 1.0);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    ASSERT_EQ(a.points[i].x, b.points[i].x);
    ASSERT_EQ(a.points[i].intensity, b.points[i].intensity);
  }
  // Own-airframe returns exist and all lie inside the blind radius.
  int airframe = 0;
  for (const LidarPoint& q : a.points) {
    if (q.position().norm() < p.blind_radius_m) ++airframe;
    EXPECT_GE(q.intensity, 0.0f);
    EXPECT_LE(q.intensity, 255.0f);
  }
  EXPECT_GT(airframe, 0);
  EXPECT_LT(airframe, static_cast<int>(a.points.size()) / 4);
  // Range noise: residuals against the noiseless frame have the configured std.
  LidarParams quiet = p;
  quiet.range_noise_std_m = 0.0;
  const Mid360 clean(quiet, cfg);
  const LidarScan c = clean.scan(w, pose, 1.0);
  // Match shots by their (unique) time offsets: noise may drop a return at a range limit.
  std::map<float, Eigen::Vector3d> clean_by_time;
  for (const LidarPoint& q : c.points) clean_by_time[q.time_offset_s] = q.position();
  double sum2 = 0.0;
  int n = 0;
  for (const LidarPoint& q : a.points) {
    const auto it = clean_by_time.find(q.time_offset_s);
    if (it == clean_by_time.end() || it->second.norm() < p.blind_radius_m) continue;
    sum2 += std::pow(q.position().norm() - it->second.norm(), 2);
    ++n;
  }
  ASSERT_GT(n, 10000);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.02, 0.002);
  // Another seed, another pattern phase and noise.
  Mid360Config other = cfg;
  other.seed = 8;
  const LidarScan d = Mid360(p, other).scan(w, pose, 1.0);
  EXPECT_NE(d.points[50].x, a.points[50].x);
}


// Labels: each return names the object its ray hit, checked against an independent ray cast
// of the same shot, and the stored z is the return's world height.
TEST(Mid360, TruthLabelsEveryReturn) {
  World w = room();
  const int box_id = w.add(Shape::box(Eigen::Vector3d(4.0, 0.0, 0.5), Eigen::Vector3d(1, 1, 1), 0.7));
  TargetConfig tc;
  const GroundTarget target({{-6, -6}, {-3, -6}, {-3, -3}}, tc);
  World with_target = w;
  with_target.ground().height_m = 0.0;
  const TargetObjectIds ids = target.add_to(with_target);
  ASSERT_EQ(ids.ring_ids.size(), 1u);
  ASSERT_EQ(ids.body_ids.size(), 2u);  // chassis and mast
  EXPECT_EQ(ids.body_ids[0], World::kDynamicIdBase);
  EXPECT_EQ(with_target.dynamic_shape_at(
                static_cast<std::size_t>(ids.ring_ids[0] - World::kDynamicIdBase), 0.0).type,
            ShapeType::kRing);

  const LidarParams p = upright_noiseless();
  Mid360Config cfg;  // airframe on
  const Mid360 lidar(p, cfg);
  const Eigen::Isometry3d T_world_lidar = at(Eigen::Vector3d(0, 0, 0.5));
  ScanTruth truth;
  const LidarScan scan = lidar.scan(w, [&](double) { return T_world_lidar; }, 0.0, 0.0, &truth);
  ASSERT_EQ(truth.object_id.size(), scan.points.size());
  ASSERT_EQ(truth.hit_z_world.size(), scan.points.size());
  std::map<int, int> per_id;
  int checked = 0;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const LidarPoint& q = scan.points[i];
    const Eigen::Vector3d pw = T_world_lidar * q.position();
    EXPECT_NEAR(truth.hit_z_world[i], pw.z(), 1e-4);
    ++per_id[truth.object_id[i]];
    if (truth.object_id[i] == kAirframeId) {
      EXPECT_LT(q.position().norm(), p.blind_radius_m);
      continue;
    }
    if (i % 7 != 0) continue;  // an independent cast for a seventh of the returns
    RayHit hit;
    const Eigen::Vector3d d = (pw - T_world_lidar.translation()).normalized();
    ASSERT_TRUE(w.raycast(T_world_lidar.translation(), d, 100.0, 0.0, &hit));
    EXPECT_EQ(hit.object_id, truth.object_id[i]) << "point " << i;
    ++checked;
  }
  EXPECT_GT(checked, 2000);
  EXPECT_GT(per_id[box_id], 50);  // the box 4 m ahead
  EXPECT_GT(per_id[1] + per_id[2] + per_id[3] + per_id[4], 5000);  // the room's walls

  // A ray straight at the box's face is labelled with the box.
  int at_box = 0;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Eigen::Vector3d pw = T_world_lidar * scan.points[i].position();
    if (std::abs(pw.x() - 3.5) < 1e-3 && std::abs(pw.y()) < 0.4 && pw.z() > 0.1 && pw.z() < 0.9) {
      EXPECT_EQ(truth.object_id[i], box_id);
      ++at_box;
    }
  }
  EXPECT_GT(at_box, 10);

  // The target's labels: returns on the ring carry its id and lie on the ring.
  const Shape ring_shape = with_target.dynamic_shape_at(
      static_cast<std::size_t>(ids.ring_ids[0] - World::kDynamicIdBase), 0.0);
  const Eigen::Vector3d axis = ring_shape.T_world_shape.linear().col(2);
  // The tilted mount 3 m off the ring's face, 0.2 m above its centre, facing it: it sees the
  // ring, the mast and the chassis.
  LidarParams tilted;
  tilted.range_noise_std_m = 0.0;
  const Eigen::Vector3d body_p = target.ring_center_world(0.0) + 3.0 * axis + Eigen::Vector3d(0, 0, 0.2);
  const Eigen::Isometry3d T_near_target =
      at(body_p, Eigen::AngleAxisd(std::atan2(-axis.y(), -axis.x()), Eigen::Vector3d::UnitZ())
                     .toRotationMatrix()) *
      tilted.T_body_lidar();
  const Mid360 quiet(tilted, no_airframe());
  ScanTruth tt;
  const LidarScan ts = quiet.scan(with_target, [&](double) { return T_near_target; }, 0.0, 0.0, &tt);
  int ring = 0, body = 0;
  for (std::size_t i = 0; i < ts.points.size(); ++i) {
    const Eigen::Vector3d pw = T_near_target * ts.points[i].position();
    if (tt.object_id[i] == ids.ring_ids[0]) {
      ++ring;
      const Eigen::Vector3d d = pw - target.ring_center_world(0.0);
      EXPECT_LT(d.norm(), 0.5 + 0.05);
      EXPECT_GT(d.norm(), 0.47 - 0.05);
    }
    if (tt.object_id[i] == ids.body_ids[0] || tt.object_id[i] == ids.body_ids[1]) ++body;
  }
  EXPECT_GT(ring, 20);
  EXPECT_GT(body, 5);
}

// crop_scan(scan(…, 0, &truth), truth, c) is scan(…, c) bit for bit, for a tilted, noisy,
// moving sensor with airframe returns, at several crops (the noise never depends on the crop).
TEST(Mid360, CropScanEqualsCroppedScan) {
  World w = room();
  w.ground().height_m = 0.0;
  w.add(Shape::box(Eigen::Vector3d(3.0, 1.0, 1.0), Eigen::Vector3d(0.5, 0.5, 2.0), 0.6));
  LidarParams p;  // tilted, 2 cm noise
  Mid360Config cfg;
  cfg.seed = 3;
  const Mid360 lidar(p, cfg);
  auto pose = [&](double t) {
    return at(Eigen::Vector3d(0.3 * t, 0.1 * t, 1.2 + 0.05 * t),
              Eigen::AngleAxisd(0.4 * t, Eigen::Vector3d::UnitZ()).toRotationMatrix()) *
           p.T_body_lidar();
  };
  ScanTruth truth;
  const LidarScan full = lidar.scan(w, pose, 0.7, 0.0, &truth);
  ASSERT_EQ(truth.object_id.size(), full.points.size());
  for (double crop : {0.0, 0.5, 1.0, 1.5, 2.5}) {
    const LidarScan direct = lidar.scan(w, pose, 0.7, crop);
    ScanTruth kept;
    const LidarScan cropped = crop_scan(full, truth, crop, &kept);
    ASSERT_EQ(cropped.points.size(), direct.points.size()) << "crop " << crop;
    ASSERT_EQ(kept.object_id.size(), cropped.points.size());
    EXPECT_EQ(cropped.stamp_s, direct.stamp_s);
    EXPECT_EQ(cropped.duration_s, direct.duration_s);
    int airframe = 0;
    for (std::size_t i = 0; i < direct.points.size(); ++i) {
      const LidarPoint& a = cropped.points[i];
      const LidarPoint& b = direct.points[i];
      ASSERT_EQ(a.x, b.x) << "crop " << crop << " point " << i;
      ASSERT_EQ(a.y, b.y);
      ASSERT_EQ(a.z, b.z);
      ASSERT_EQ(a.intensity, b.intensity);
      ASSERT_EQ(a.time_offset_s, b.time_offset_s);
      ASSERT_EQ(a.line, b.line);
      if (kept.object_id[i] == kAirframeId) ++airframe;
      else if (crop > 0.0) EXPECT_LE(kept.hit_z_world[i], crop);
    }
    EXPECT_GT(airframe, 0) << "airframe returns are never cropped";
    if (crop > 0.0 && crop < 2.0) EXPECT_LT(direct.points.size(), full.points.size());
  }
  ScanTruth wrong = truth;
  wrong.object_id.pop_back();
  EXPECT_THROW(crop_scan(full, wrong, 1.0), Error);
}

}  // namespace
}  // namespace earol::sim
