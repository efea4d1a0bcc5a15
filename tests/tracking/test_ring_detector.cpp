// RingDetector on synthetic ring scans (closed-form geometry) and bad input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "earol/core/distance_field.hpp"
#include "earol/core/error.hpp"
#include "earol/tracking/ring_detector.hpp"

namespace et = earol::tracking;
using Eigen::Vector3d;

namespace {

/// A synthetic scan: ground plane, a wall, a chassis box and (optionally) the ring — a band of
/// outer radius 0.5 m, radial thickness 3 cm and width 8 cm along its axis — sampled where a
/// sensor at `origin` sees it (front face towards the sensor, outer surface facing it).
std::vector<Vector3d> synthetic_scan(std::mt19937& rng, const Vector3d& origin, const Vector3d& center,
                                     const Vector3d& axis_in, bool with_ring, int ring_points = 250) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<Vector3d> pts;
  // Ground z = 0 around the sensor.
  for (int i = 0; i < 3000; ++i) pts.emplace_back(origin.x() + 16 * (u01(rng) - 0.5), origin.y() + 16 * (u01(rng) - 0.5), noise(rng));
  // A wall at x = origin.x − 4.
  for (int i = 0; i < 1500; ++i) pts.emplace_back(origin.x() - 4.0 + noise(rng), origin.y() + 10 * (u01(rng) - 0.5), 2.5 * u01(rng));
  // The chassis under the ring.
  const Vector3d chassis = Vector3d(center.x(), center.y(), 0.15);
  for (int i = 0; i < 150; ++i)
    pts.push_back(chassis + Vector3d(0.6 * (u01(rng) - 0.5), 0.45 * (u01(rng) - 0.5), 0.3 * (u01(rng) - 0.5)));
  if (!with_ring) return pts;
  Vector3d axis = axis_in.normalized();
  if (axis.dot(origin - center) < 0.0) axis = -axis;  // towards the sensor
  const Vector3d a = std::abs(axis.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX();
  const Vector3d e1 = axis.cross(a).normalized(), e2 = axis.cross(e1);
  int made = 0;
  while (made < ring_points) {
    const double th = 2.0 * M_PI * u01(rng);
    const Vector3d radial = std::cos(th) * e1 + std::sin(th) * e2;
    Vector3d p;
    const Vector3d view = (origin - center).normalized();
    // Choose the surface by its projected area: front face (radial width 3 cm, |cos| of the
    // view to the axis) or outer surface (band 8 cm, where it faces the sensor).
    const double face_w = 0.03 * std::abs(view.dot(axis));
    const double outer_w = 0.08 * std::max(0.0, view.dot(radial));
    if (u01(rng) * (face_w + outer_w) < face_w) {
      p = center + 0.04 * axis + (0.47 + 0.03 * u01(rng)) * radial;
    } else {
      if (outer_w <= 0.0) continue;
      p = center + 0.5 * radial + 0.08 * (u01(rng) - 0.5) * axis;
    }
    pts.push_back(p + Vector3d(noise(rng), noise(rng), noise(rng)));
    ++made;
  }
  return pts;
}

}  // namespace

TEST(RingDetector, RefineCircleRecoversAKnownCircle) {
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.003);
  const Vector3d c(1.0, -2.0, 1.3), n = Vector3d(0.3, 1.0, 0.1).normalized();
  const Vector3d e1 = n.cross(Vector3d::UnitZ()).normalized(), e2 = n.cross(e1);
  std::vector<Vector3d> pts;
  for (int i = 0; i < 200; ++i) {
    const double th = 0.2 + 4.0 * i / 200.0;  // a 230° arc
    pts.push_back(c + 0.5 * (std::cos(th) * e1 + std::sin(th) * e2) + Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  Vector3d c0 = c + Vector3d(0.05, -0.04, 0.03), n0 = (n + Vector3d(0.1, 0.0, -0.1)).normalized();
  double r0 = 0.45;
  const double rms = et::refine_circle(pts, c0, n0, r0, 20);
  EXPECT_LT((c0 - c).norm(), 0.003);
  EXPECT_GT(std::abs(n0.dot(n)), std::cos(0.01));
  EXPECT_NEAR(r0, 0.5, 0.002);
  EXPECT_NEAR(rms, 0.003 * std::sqrt(2.0), 0.002);  // two noise components orthogonal to the circle
  EXPECT_NEAR(et::point_to_circle_distance(c + 0.5 * e1, c, n, 0.5), 0.0, 1e-12);
  EXPECT_NEAR(et::point_to_circle_distance(c + 0.1 * n, c, n, 0.5), std::hypot(0.1, 0.5), 1e-12);
}

TEST(RingDetector, FindsSyntheticRingsAtRandomPoses) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const et::RingDetector detector;
  int detected = 0;
  std::vector<double> errors;
  const int trials = 30;
  for (int t = 0; t < trials; ++t) {
    const Vector3d origin(0.0, 0.0, 1.0);
    const double range = 1.5 + 3.5 * u01(rng), bearing = 2.0 * M_PI * u01(rng);
    const Vector3d center(range * std::cos(bearing), range * std::sin(bearing), 1.3);
    const double yaw = M_PI * u01(rng);
    const Vector3d axis(std::cos(yaw), std::sin(yaw), 0.0);  // horizontal axis: a vertical ring
    const int ring_points = 40 + static_cast<int>(200 * u01(rng));
    const auto scan = synthetic_scan(rng, origin, center, axis, true, ring_points);
    const et::RingDetectionResult r = detector.detect(scan, origin);
    if (!r.detected()) continue;
    const et::RingDetection& d = r.rings.front();
    if ((d.center_world - center).norm() > 0.2) continue;
    ++detected;
    errors.push_back((d.center_world - center).norm());
    EXPECT_GT(std::abs(d.normal_world.dot(axis)), std::cos(0.1)) << "trial " << t;
    EXPECT_NEAR(d.radius_m, 0.49, 0.03);
    EXPECT_GT(d.normal_world.dot(origin - d.center_world), 0.0);  // faces the sensor
  }
  EXPECT_GE(detected, 0.9 * trials);
  std::sort(errors.begin(), errors.end());
  ASSERT_FALSE(errors.empty());
  EXPECT_LT(errors[errors.size() / 2], 0.03) << "median centre error";
}

TEST(RingDetector, RingInFrontOfAWallAndAboveACrate) {
  // The maze case: the ring drives 0.3 m in front of a wall parallel to its plane and above a
  // dense crate, so the Euclidean cluster holds the wall, the crate and the ring. The wall
  // patch must be removed and the ring found in what is left, the crate's faces not taken for it.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.005);
  const et::RingDetector detector;
  int detected = 0;
  for (int t = 0; t < 10; ++t) {
    const Vector3d origin(0.0, 0.0, 1.0), center(2.5 + u01(rng), 0.4 * (u01(rng) - 0.5), 1.3);
    std::vector<Vector3d> scan = synthetic_scan(rng, origin, center, Vector3d::UnitX(), true, 60);
    for (int i = 0; i < 3000; ++i)  // the wall 0.3 m behind the ring, 6 m long, 1.5 m high
      scan.emplace_back(center.x() + 0.3 + noise(rng), center.y() + 6.0 * (u01(rng) - 0.5), 0.2 + 1.3 * u01(rng));
    for (int i = 0; i < 800; ++i)  // a crate's front face below the ring, 0.6 × 0.6 m, 0.1 m in front
      scan.emplace_back(center.x() - 0.1 + noise(rng), center.y() + 0.6 * (u01(rng) - 0.5), 0.2 + 0.4 * u01(rng));
    const et::RingDetectionResult r = detector.detect(scan, origin);
    ASSERT_TRUE(r.detected()) << "trial " << t << ": " << r.message;
    EXPECT_GE(r.planes_removed, 1) << "trial " << t;
    const et::RingDetection& d = r.rings.front();
    detected += (d.center_world - center).norm() < 0.05;
    EXPECT_GT(std::abs(d.normal_world.x()), std::cos(0.1)) << "trial " << t;
  }
  EXPECT_GE(detected, 9);
}

TEST(RingDetector, NoRingNoDetection) {
  std::mt19937 rng(9);
  const et::RingDetector detector;
  int false_positives = 0;
  for (int t = 0; t < 10; ++t) {
    const auto scan = synthetic_scan(rng, Vector3d(0, 0, 1), Vector3d(2.0, 1.0, 1.3), Vector3d::UnitX(), false);
    const et::RingDetectionResult r = detector.detect(scan, Vector3d(0, 0, 1));
    false_positives += r.detected();
    EXPECT_FALSE(r.message.empty() && !r.detected());
  }
  EXPECT_EQ(false_positives, 0);
}

/// A field with one surface, the plane x = x0 (closed form), known only for x < x_known.
class PlaneField final : public earol::DistanceField {
 public:
  PlaneField(double x0, double x_known) : x0_(x0), x_known_(x_known) {}
  double distance(const Vector3d& p, Vector3d* gradient) const override {
    if (gradient != nullptr) *gradient = Vector3d(p.x() >= x0_ ? 1.0 : -1.0, 0.0, 0.0);
    return std::abs(p.x() - x0_);
  }
  bool contains(const Vector3d& p) const override { return p.x() < x_known_; }

 private:
  double x0_, x_known_;
};

// The target's own priors: the centre's height band and a hollow centre on the map.
TEST(RingDetector, CentreHeightBandAndHoleClearance) {
  std::mt19937 rng(3);
  const Vector3d origin(0, 0, 1), center(3.0, 0.5, 1.3);
  const auto scan = synthetic_scan(rng, origin, center, Vector3d::UnitY(), true);
  const auto found = [&](const et::RingDetectorConfig& cfg, const earol::DistanceField* map) {
    const et::RingDetectionResult r = et::RingDetector(cfg).detect(scan, origin, std::nullopt, map);
    return r.detected() && (r.rings.front().center_world - center).norm() < 0.05;
  };
  et::RingDetectorConfig cfg;
  ASSERT_TRUE(found(cfg, nullptr));
  cfg.center_z_min_m = 1.0;
  cfg.center_z_max_m = 1.6;
  EXPECT_TRUE(found(cfg, nullptr));
  cfg.center_z_min_m = 1.5;
  cfg.center_z_max_m = 2.5;
  EXPECT_FALSE(found(cfg, nullptr));
  const et::RingDetectionResult off = et::RingDetector(cfg).detect(scan, origin);
  EXPECT_FALSE(off.detected());
  // Hypotheses centred off the band are no longer scored at all, so the reason given is the
  // one of whatever circle of the cluster came closest.
  EXPECT_FALSE(off.message.empty());

  et::RingDetectorConfig hole;
  hole.min_hole_clearance_m = 0.3;
  const PlaneField through_centre(3.0, 100.0), far(4.0, 100.0), unknown_there(3.0, 2.0);
  EXPECT_FALSE(found(hole, &through_centre));  // a surface through the centre: not hollow
  EXPECT_TRUE(found(hole, &far));              // the nearest surface 1 m away
  EXPECT_TRUE(found(hole, &unknown_there));    // the map knows nothing there: kept
  EXPECT_TRUE(found(et::RingDetectorConfig{}, &through_centre));  // the test is off by default

  et::RingDetectorConfig bad;
  bad.center_z_min_m = 2.0;
  bad.center_z_max_m = 1.0;
  EXPECT_THROW(bad.validate(), earol::Error);
  bad = et::RingDetectorConfig{};
  bad.min_hole_clearance_m = -0.1;
  EXPECT_THROW(bad.validate(), earol::Error);
}

/// The trail a moving ring's band leaves in a map: a horizontal line through the centre along
/// the ring's plane (closed-form distance), as the band's front sweeps through where the centre
/// is later.
class TrailField final : public earol::DistanceField {
 public:
  explicit TrailField(const Vector3d& on_line) : p0_(on_line) {}
  double distance(const Vector3d& p, Vector3d*) const override {
    return std::hypot(p.x() - p0_.x(), p.z() - p0_.z());
  }
  bool contains(const Vector3d&) const override { return true; }

 private:
  Vector3d p0_;
};

const et::RingCandidateReport* candidate_holding(const et::RingDetectionResult& r, const Vector3d& p) {
  for (const et::RingCandidateReport& c : r.candidates)
    if ((p.array() >= c.min_world.array() - 0.3).all() && (p.array() <= c.max_world.array() + 0.3).all()) return &c;
  return nullptr;
}

// The frame's own rays through the hole overrule the map's memory of a surface at the centre
// (a moving ring's own trail), where they cross the ring's plane steeply enough.
TEST(RingDetector, RaysThroughTheHoleOverruleTheMapsMemory) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Vector3d origin(0, 0, 1), center(3.0, 0.5, 1.3);
  std::vector<Vector3d> ring_only = synthetic_scan(rng, origin, center, Vector3d::UnitX(), true);
  std::vector<Vector3d> seen_through = ring_only;
  // A far wall at x = 7 seen through the hole: rays from the sensor through the disc of 0.3 m
  // around the centre (in the ring's plane x = 3) end 4 m behind it.
  for (int i = 0; i < 40; ++i) {
    const double rho = 0.3 * std::sqrt(u01(rng)), a = 2.0 * M_PI * u01(rng);
    const Vector3d in_hole = center + Vector3d(0.0, rho * std::cos(a), rho * std::sin(a));
    const Vector3d dir = in_hole - origin;
    seen_through.push_back(origin + dir * ((7.0 - origin.x()) / dir.x()));
  }
  const TrailField trail(center);
  et::RingDetectorConfig cfg;
  cfg.min_hole_clearance_m = 0.3;
  const auto detect = [&](const et::RingDetectorConfig& c, const std::vector<Vector3d>& scan) {
    return et::RingDetector(c).detect(scan, origin, std::nullopt, &trail);
  };
  const et::RingDetectionResult through = detect(cfg, seen_through);
  ASSERT_TRUE(through.detected()) << through.message;
  EXPECT_LT((through.rings.front().center_world - center).norm(), 0.05);
  EXPECT_GE(through.rings.front().hole_free_returns, cfg.hole_free_rays_override);
  const et::RingCandidateReport* accepted = candidate_holding(through, center);
  ASSERT_NE(accepted, nullptr);
  EXPECT_STREQ(accepted->outcome, "accepted");
  // No ray through the hole in this frame: the map decides, and the report says why.
  const et::RingDetectionResult blind = detect(cfg, ring_only);
  EXPECT_FALSE(blind.detected());
  const et::RingCandidateReport* rejected = candidate_holding(blind, center);
  ASSERT_NE(rejected, nullptr);
  EXPECT_STREQ(rejected->outcome, "centre on a mapped surface");
  EXPECT_NE(blind.message.find("centre on a mapped surface"), std::string::npos) << blind.message;
  // The override switched off, or limited to rays steeper than this view (about 11 deg off
  // the axis): the map decides again.
  et::RingDetectorConfig off = cfg;
  off.hole_free_rays_override = 0;
  EXPECT_FALSE(detect(off, seen_through).detected());
  et::RingDetectorConfig steep = cfg;
  steep.hole_override_max_aspect_deg = 5.0;
  EXPECT_FALSE(detect(steep, seen_through).detected());
  // Too few rays through the hole do not overrule the map.
  et::RingDetectorConfig many = cfg;
  many.hole_free_rays_override = 1000;
  EXPECT_FALSE(detect(many, seen_through).detected());

  et::RingDetectorConfig bad;
  bad.hole_free_rays_override = -1;
  EXPECT_THROW(bad.validate(), earol::Error);
  bad = et::RingDetectorConfig{};
  bad.hole_override_max_aspect_deg = 95.0;
  EXPECT_THROW(bad.validate(), earol::Error);
}

// Track-before-detect: one arc of an upright ring's band (90°, 8 returns: what a ring seen
// nearly edge-on or far away gives) is not a ring on its own evidence, and is one inside the
// gate of a track that predicts it there; a prior elsewhere changes nothing, and the tests that
// tell a ring from a surface still apply inside the gate (the map's memory of the centre counts
// against a static track's prediction, not against a moving one's).
TEST(RingDetector, TrackPriorLowersTheBarOnlyInsideItsGate) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.005);
  const Vector3d origin(0, 0, 1), center(4.0, 0.5, 1.3);
  std::vector<Vector3d> scan;
  for (int i = 0; i < 8; ++i) {  // the arc from 20° to 110° in the ring's plane x = 4
    const double th = (20.0 + 90.0 * i / 7.0) * M_PI / 180.0;
    scan.push_back(center + Vector3d(0.04, 0.5 * std::cos(th), 0.5 * std::sin(th)) +
                   Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  for (int i = 0; i < 2000; ++i) {  // ground
    const double x = std::uniform_real_distribution<double>(0.5, 8.0)(rng);
    const double y = std::uniform_real_distribution<double>(-3.0, 3.0)(rng);
    scan.emplace_back(x, y, noise(rng));
  }
  const et::RingDetector detector;
  const et::RingDetectionResult alone = detector.detect(scan, origin);
  EXPECT_FALSE(alone.detected()) << "an arc of 8 returns passed the full bar";
  et::DetectionPrior at_ring{center + Vector3d(0.0, 0.08, -0.05), 0.3, 1.0};
  const et::RingDetectionResult gated = detector.detect(scan, origin, std::nullopt, nullptr, {at_ring});
  ASSERT_TRUE(gated.detected()) << gated.message;
  EXPECT_TRUE(gated.rings.front().gated);
  EXPECT_LT((gated.rings.front().center_world - center).norm(), 0.1);
  EXPECT_GT(std::abs(gated.rings.front().normal_world.x()), 0.95);
  et::DetectionPrior elsewhere{center + Vector3d(0.0, 2.0, 0.0), 0.3, 1.0};
  EXPECT_FALSE(detector.detect(scan, origin, std::nullopt, nullptr, {elsewhere}).detected());
  // A full ring is accepted with or without the prior, and not flagged as gated.
  std::vector<Vector3d> full = synthetic_scan(rng, origin, center, Vector3d::UnitX(), true);
  const et::RingDetectionResult full_gated = detector.detect(full, origin, std::nullopt, nullptr, {at_ring});
  ASSERT_TRUE(full_gated.detected()) << full_gated.message;
  EXPECT_FALSE(full_gated.rings.front().gated);
  // The map remembers a surface at the centre (a trail): a static prediction keeps the test, a
  // moving one (a ring's own trail) does not.
  et::RingDetectorConfig cfg;
  cfg.min_hole_clearance_m = 0.3;
  const et::RingDetector with_map(cfg);
  const TrailField trail(center);
  et::DetectionPrior parked = at_ring;
  parked.speed_mps = 0.0;
  EXPECT_FALSE(with_map.detect(scan, origin, std::nullopt, &trail, {parked}).detected());
  EXPECT_TRUE(with_map.detect(scan, origin, std::nullopt, &trail, {at_ring}).detected());
  // A surface in the hole still rejects the circle inside the gate: the arc continued over a
  // wall patch filling the hole.
  std::vector<Vector3d> filled = scan;
  for (int i = 0; i < 60; ++i)
    filled.push_back(center + Vector3d(0.04 + noise(rng), std::uniform_real_distribution<double>(-0.25, 0.25)(rng),
                                       std::uniform_real_distribution<double>(-0.25, 0.25)(rng)));
  EXPECT_FALSE(detector.detect(filled, origin, std::nullopt, nullptr, {at_ring}).detected());
  // Bad priors are reported, not used.
  const et::RingDetectionResult bad_prior = detector.detect(
      scan, origin, std::nullopt, nullptr, {et::DetectionPrior{Vector3d(NAN, 0, 0), 0.3, 0.0}});
  EXPECT_FALSE(bad_prior.detected());
  EXPECT_FALSE(bad_prior.message.empty());
  et::RingDetectorConfig bad;
  bad.gated_min_inliers = 2;
  EXPECT_THROW(bad.validate(), earol::Error);
  bad = et::RingDetectorConfig{};
  bad.gated_max_arc_gap_deg = 400.0;
  EXPECT_THROW(bad.validate(), earol::Error);
}

// Planarity: the same circle of returns is a ring in free space and not one where the surface
// it lies on continues around it (the scan curves of a wall seen obliquely).
TEST(RingDetector, CircleOnALargerSurfaceIsRejected) {
  std::mt19937 rng(6);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Vector3d origin(0, 0, 1), center(4.0, 0.5, 1.3);
  const std::vector<Vector3d> ring = synthetic_scan(rng, origin, center, Vector3d::UnitX(), true, 60);
  std::vector<Vector3d> on_wall = ring;
  // The plane x = 4 continues around the circle: sparse returns 0.65–1.1 m from the centre.
  for (int i = 0; i < 80; ++i) {
    const double a = 2.0 * M_PI * u01(rng), rho = 0.65 + 0.45 * u01(rng);
    on_wall.push_back(center + Vector3d(noise(rng), rho * std::cos(a), rho * std::sin(a)));
  }
  et::RingDetectorConfig cfg;
  cfg.max_plane_point_ratio = 1.0;
  const et::RingDetector detector(cfg);
  const et::RingDetectionResult free = detector.detect(ring, origin);
  ASSERT_TRUE(free.detected()) << free.message;
  EXPECT_LE(free.rings.front().plane_points, 5);
  const et::RingDetectionResult wall = detector.detect(on_wall, origin);
  EXPECT_FALSE(wall.detected());
  EXPECT_NE(wall.message.find("circle on a larger surface"), std::string::npos) << wall.message;
  // Off: the circle passes (the other tests do not see the surface outside the band).
  et::RingDetectorConfig off_cfg;
  off_cfg.max_plane_point_ratio = std::numeric_limits<double>::infinity();
  const et::RingDetectionResult off = et::RingDetector(off_cfg).detect(on_wall, origin);
  ASSERT_TRUE(off.detected()) << off.message;
  EXPECT_GT(off.rings.front().plane_points, 40);
}

TEST(RingDetector, RegionOfInterestAndBadInput) {
  std::mt19937 rng(3);
  const et::RingDetector detector;
  const Vector3d origin(0, 0, 1), center(3.0, 0.5, 1.3);
  const auto scan = synthetic_scan(rng, origin, center, Vector3d::UnitY(), true);
  et::RegionOfInterest roi{center + Vector3d(0.2, 0.0, 0.0), 1.5};
  EXPECT_TRUE(detector.detect(scan, origin, roi).detected());
  roi.center_world = Vector3d(-3.0, -3.0, 1.0);
  EXPECT_FALSE(detector.detect(scan, origin, roi).detected());

  EXPECT_EQ(detector.detect({}, origin).status, et::RingDetectionResult::Status::kEmptyScan);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(detector.detect(scan, Vector3d(nan, 0, 0)).status, et::RingDetectionResult::Status::kInvalidOrigin);
  const et::RingDetectionResult all_nan = detector.detect({Vector3d(nan, 0, 0), Vector3d(0, nan, 0)}, origin);
  EXPECT_EQ(all_nan.status, et::RingDetectionResult::Status::kNoValidPoints);
  EXPECT_EQ(all_nan.points_non_finite, 2);
  std::vector<Vector3d> with_nans = scan;
  for (int i = 0; i < 100; ++i) with_nans.emplace_back(nan, 1.0, 1.0);
  const et::RingDetectionResult r = detector.detect(with_nans, origin);
  EXPECT_TRUE(r.detected());
  EXPECT_EQ(r.points_non_finite, 100);

  const et::RingDetectionResult bad_roi = detector.detect(scan, origin, et::RegionOfInterest{Vector3d(nan, 0, 0), 1.0});
  EXPECT_EQ(bad_roi.status, et::RingDetectionResult::Status::kNoRing);
  EXPECT_NE(bad_roi.message.find("region of interest"), std::string::npos) << bad_roi.message;
  const et::RingDetectionResult far = detector.detect({Vector3d(50.0, 0.0, 1.0)}, origin);
  EXPECT_EQ(far.status, et::RingDetectionResult::Status::kNoRing);
  EXPECT_FALSE(far.message.empty());

  et::RingDetectorConfig bad;
  bad.radius_tolerance_m = 0.6;
  EXPECT_THROW(et::RingDetector{bad}, earol::Error);
  bad = et::RingDetectorConfig();
  bad.plane_min_extent_m = 0.5;  // would remove the ring itself
  EXPECT_THROW(et::RingDetector{bad}, earol::Error);
  bad = et::RingDetectorConfig();
  bad.fine_cluster_tolerance_m = 2.0;
  EXPECT_THROW(et::RingDetector{bad}, earol::Error);
}
