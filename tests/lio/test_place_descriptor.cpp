// Place descriptors of relocalization (issue 21): the real spherical harmonics against their
// closed forms (l ≤ 3) and against libstdc++'s std::sph_legendre (l ≤ 8), the rotation
// invariance of the per-degree energies on random rotations of a synthetic cloud and of a real
// scan ($EAROL_DATA_DIR/lidar_pair), Scan Context's column shift against known yaws, and the
// keyframe database's search against a brute-force sort.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "common/data_dir.hpp"
#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/core/so3.hpp"
#include "earol/lio/keyframe_db.hpp"
#include "earol/lio/place_descriptor.hpp"
#include "earol/lio/scan_context.hpp"
#ifdef EAROL_TEST_HAVE_IO
#include "earol/io/pcd.hpp"
#endif

namespace earol::lio {
namespace {

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 v(n(rng), n(rng), n(rng));
  return v.normalized();
}

Mat3 random_rotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> a(0.0, kPi);
  return so3::exp(random_unit(rng) * a(rng));
}

// Points on a few random boxes' faces and a ground plane around the origin: an asymmetric
// scene, as a sensor at the origin would see it (no occlusion needed for these tests).
std::vector<Vec3> synthetic_scene(std::uint64_t seed, int boxes = 8) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-12.0, 12.0), size(0.5, 3.0), u(0.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < 3000; ++i) pts.emplace_back(pos(rng), pos(rng), -1.2);
  for (int b = 0; b < boxes; ++b) {
    const Vec3 c(pos(rng), pos(rng), 0.0), s(size(rng), size(rng), 1.0 + 2.0 * u(rng));
    for (int i = 0; i < 800; ++i) {
      // Points on the four vertical faces.
      const int face = i % 4;
      const double t = u(rng) - 0.5, h = u(rng);
      Vec3 p = c;
      if (face < 2) {
        p.x() += (face == 0 ? -0.5 : 0.5) * s.x();
        p.y() += t * s.y();
      } else {
        p.y() += (face == 2 ? -0.5 : 0.5) * s.y();
        p.x() += t * s.x();
      }
      p.z() = -1.2 + h * s.z();
      pts.push_back(p);
    }
  }
  return pts;
}

TEST(SphericalHarmonics, ClosedFormsUpToDegreeThree) {
  std::mt19937_64 rng(1);
  const double pi = kPi;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 u = random_unit(rng);
    const double x = u.x(), y = u.y(), z = u.z();
    double v[16];
    real_spherical_harmonics(3, u, v);
    const double ref[16] = {
        0.5 * std::sqrt(1.0 / pi),
        std::sqrt(3.0 / (4.0 * pi)) * y,
        std::sqrt(3.0 / (4.0 * pi)) * z,
        std::sqrt(3.0 / (4.0 * pi)) * x,
        0.5 * std::sqrt(15.0 / pi) * x * y,
        0.5 * std::sqrt(15.0 / pi) * y * z,
        0.25 * std::sqrt(5.0 / pi) * (3.0 * z * z - 1.0),
        0.5 * std::sqrt(15.0 / pi) * x * z,
        0.25 * std::sqrt(15.0 / pi) * (x * x - y * y),
        0.25 * std::sqrt(35.0 / (2.0 * pi)) * y * (3.0 * x * x - y * y),
        0.5 * std::sqrt(105.0 / pi) * x * y * z,
        0.25 * std::sqrt(21.0 / (2.0 * pi)) * y * (5.0 * z * z - 1.0),
        0.25 * std::sqrt(7.0 / pi) * (5.0 * z * z * z - 3.0 * z),
        0.25 * std::sqrt(21.0 / (2.0 * pi)) * x * (5.0 * z * z - 1.0),
        0.25 * std::sqrt(105.0 / pi) * z * (x * x - y * y),
        0.25 * std::sqrt(35.0 / (2.0 * pi)) * x * (x * x - 3.0 * y * y),
    };
    for (int i = 0; i < 16; ++i)
      EXPECT_NEAR(v[i], ref[i], 1e-12) << "index " << i << " at " << u.transpose();
  }
}

TEST(SphericalHarmonics, MatchStdSphLegendreUpToDegreeEight) {
  // std::sph_legendre(l, m, θ) = Y_l^m(θ, 0) with the Condon–Shortley phase (−1)^m.
  constexpr int L = 8;
  std::mt19937_64 rng(2);
  std::vector<double> v((L + 1) * (L + 1));
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 u = random_unit(rng);
    const double theta = std::acos(std::clamp(u.z(), -1.0, 1.0));
    const double phi = std::atan2(u.y(), u.x());
    real_spherical_harmonics(L, u, v.data());
    for (int l = 0; l <= L; ++l) {
      for (int m = 0; m <= l; ++m) {
        const double p = std::sph_legendre(l, m, theta) * (m % 2 ? -1.0 : 1.0);
        if (m == 0) {
          EXPECT_NEAR(v[sh_index(l, 0)], p, 1e-10) << l;
        } else {
          EXPECT_NEAR(v[sh_index(l, m)], std::sqrt(2.0) * p * std::cos(m * phi), 1e-10) << l << m;
          EXPECT_NEAR(v[sh_index(l, -m)], std::sqrt(2.0) * p * std::sin(m * phi), 1e-10) << l << m;
        }
      }
    }
  }
}

TEST(SphericalHarmonics, PolesAreFinite) {
  std::vector<double> v(81);
  for (const Vec3& u : {Vec3(0, 0, 1), Vec3(0, 0, -1)}) {
    real_spherical_harmonics(8, u, v.data());
    for (int l = 0; l <= 8; ++l) {
      for (int m = -l; m <= l; ++m) {
        // On the axis only the zonal harmonics are non-zero: Y_l^0 = √((2l+1)/4π)·(±1)^l.
        const double ref =
            m != 0 ? 0.0 : std::sqrt((2.0 * l + 1.0) / (4.0 * kPi)) * std::pow(u.z(), l);
        EXPECT_NEAR(v[sh_index(l, m)], ref, 1e-12);
      }
    }
  }
}

void expect_rotation_invariant(const std::vector<Vec3>& cloud, std::uint64_t seed, double rel_tol) {
  const SphericalHarmonicConfig cfg;
  const SphericalHarmonicDescriptor d0 = spherical_harmonic_descriptor(cloud, cfg);
  ASSERT_GT(d0.num_points, 1000);
  std::mt19937_64 rng(seed);
  double scale = d0.energies.maxCoeff();
  for (int trial = 0; trial < 5; ++trial) {
    const Mat3 R = random_rotation(rng);
    std::vector<Vec3> rotated(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) rotated[i] = R * cloud[i];
    const SphericalHarmonicDescriptor d1 = spherical_harmonic_descriptor(rotated, cfg);
    EXPECT_EQ(d1.num_points, d0.num_points);
    EXPECT_LT((d1.energies - d0.energies).cwiseAbs().maxCoeff(), rel_tol * scale)
        << "trial " << trial;
  }
}

TEST(SphericalHarmonicDescriptor, InvariantToRandomRotationsSynthetic) {
  expect_rotation_invariant(synthetic_scene(3), 4, 1e-10);
}

#ifdef EAROL_TEST_HAVE_IO
TEST(SphericalHarmonicDescriptor, InvariantToRandomRotationsRealScan) {
  EAROL_REQUIRE_DATA("lidar_pair", dir);
  const std::vector<Eigen::Vector3f> raw = io::read_pcd_points(dir + "/251370668.pcd");
  std::vector<Vec3> cloud;
  for (const Eigen::Vector3f& p : raw) cloud.push_back(p.cast<double>());
  expect_rotation_invariant(cloud, 5, 1e-9);

  // The two real scans, taken about 1 m apart, are nearer to each other than either is to
  // a scan of a different scene (the synthetic one), and a random rotation of the second does
  // not move it.
  const std::vector<Eigen::Vector3f> raw2 = io::read_pcd_points(dir + "/251371071.pcd");
  std::vector<Vec3> cloud2;
  std::mt19937_64 rng(6);
  const Mat3 R = random_rotation(rng);
  for (const Eigen::Vector3f& p : raw2) cloud2.push_back(R * p.cast<double>());
  const SphericalHarmonicConfig cfg;
  const auto d1 = spherical_harmonic_descriptor(cloud, cfg);
  const auto d2 = spherical_harmonic_descriptor(cloud2, cfg);
  const auto d3 = spherical_harmonic_descriptor(synthetic_scene(7), cfg);
  EXPECT_LT(descriptor_distance(d1, d2), 0.5 * descriptor_distance(d1, d3));
}
#else
TEST(SphericalHarmonicDescriptor, InvariantToRandomRotationsRealScan) {
  GTEST_SKIP() << "earol::io (PCD reader) not built";
}
#endif

TEST(SphericalHarmonicDescriptor, DistinguishesScenesAndTranslation) {
  const SphericalHarmonicConfig cfg;
  const std::vector<Vec3> a = synthetic_scene(10), b = synthetic_scene(11);
  std::vector<Vec3> a_moved = a;
  for (Vec3& p : a_moved) p += Vec3(3.0, 0.0, 0.0);
  const auto da = spherical_harmonic_descriptor(a, cfg);
  const auto db = spherical_harmonic_descriptor(b, cfg);
  const auto dm = spherical_harmonic_descriptor(a_moved, cfg);
  EXPECT_DOUBLE_EQ(descriptor_distance(da, da), 0.0);
  EXPECT_GT(descriptor_distance(da, db), 0.01);
  EXPECT_GT(descriptor_distance(da, dm), 0.01);
}

TEST(SphericalHarmonicDescriptor, BadInputIsSkippedOrRefused) {
  SphericalHarmonicConfig cfg;
  std::vector<Vec3> pts = {Vec3(1, 2, 0), Vec3(NAN, 0, 0), Vec3(0.1, 0, 0), Vec3(100, 0, 0)};
  const auto d = spherical_harmonic_descriptor(pts, cfg);
  EXPECT_EQ(d.num_points, 1);
  EXPECT_TRUE(d.energies.allFinite());
  const auto empty = spherical_harmonic_descriptor({}, cfg);
  EXPECT_EQ(empty.num_points, 0);
  EXPECT_EQ(empty.energies.size(), cfg.size());
  cfg.shell_edges_m = {1.0, 0.5};
  EXPECT_THROW(cfg.validate(), Error);
  cfg = SphericalHarmonicConfig{};
  cfg.max_degree = 0;
  EXPECT_THROW(spherical_harmonic_descriptor(pts, cfg), Error);
  SphericalHarmonicConfig small;
  small.max_degree = 2;
  EXPECT_THROW(descriptor_distance(d, spherical_harmonic_descriptor(pts, small)), Error);
}

TEST(ScanContext, ColumnShiftRecoversKnownYaw) {
  const ScanContextConfig cfg;
  const double sector_deg = 360.0 / cfg.sectors;
  const std::vector<Vec3> scene = synthetic_scene(20);
  const ScanContext ref = make_scan_context(scene, cfg);
  EXPECT_NEAR(scan_context_distance(ref, ref).distance, 0.0, 1e-12);
  double worst_same = 0.0;
  for (double yaw_deg : {0.0, 6.0, 37.0, 90.0, 179.0, -120.0, -3.5}) {
    // The query is the scene seen from a frame turned by yaw: p_query = Rz(−yaw) p_ref, i.e.
    // a point at azimuth α in the query is at α + yaw in the reference.
    const Mat3 R_query_ref = so3::rot_z(-deg_to_rad(yaw_deg));
    std::vector<Vec3> query;
    for (const Vec3& p : scene) query.push_back(R_query_ref * p);
    const ScanContextMatch m = scan_context_distance(make_scan_context(query, cfg), ref);
    EXPECT_LE(std::abs(rad_to_deg(so3::wrap_angle(m.yaw_rad - deg_to_rad(yaw_deg)))), sector_deg)
        << "yaw " << yaw_deg << " recovered as " << rad_to_deg(m.yaw_rad);
    worst_same = std::max(worst_same, m.distance);
  }
  // A different scene is farther than any rotation of the same one.
  const ScanContextMatch other =
      scan_context_distance(make_scan_context(synthetic_scene(21), cfg), ref);
  EXPECT_GT(other.distance, 2.0 * worst_same) << "same scene rotated: up to " << worst_same;
}

TEST(ScanContext, BinsAndRingKey) {
  ScanContextConfig cfg;
  cfg.rings = 2;
  cfg.sectors = 4;
  cfg.max_radius_m = 10.0;
  cfg.height_offset_m = 1.0;
  // Azimuth 45° is sector 2 ([0°, 90°)), range 1 is ring 0, range 7 ring 1.
  const std::vector<Vec3> pts = {Vec3(1, 1, 0.5).normalized(), Vec3(0.7, 0.7, 2.0),
                                 Vec3(5, 5, -3.0), Vec3(20, 0, 0), Vec3(NAN, 0, 0)};
  const ScanContext sc = make_scan_context(pts, cfg);
  EXPECT_NEAR(sc.matrix(0, 2), 3.0, 1e-12);   // max over the two: 2.0 + 1.0
  EXPECT_NEAR(sc.matrix(1, 2), 1e-3, 1e-12);  // below −offset: seen, smallest value
  EXPECT_EQ((sc.matrix.array() > 0).count(), 2);
  EXPECT_NEAR(sc.ring_key[0], 0.25, 1e-12);
  EXPECT_NEAR(sc.ring_key[1], 0.25, 1e-12);
  cfg.sectors = 2;
  EXPECT_THROW(make_scan_context(pts, cfg), Error);
}

TEST(KeyframeDatabase, SearchEqualsBruteForce) {
  std::mt19937_64 rng(30);
  const SphericalHarmonicConfig shc;
  const ScanContextConfig scc;
  KeyframeDatabase db;
  std::vector<std::vector<Vec3>> scenes;
  for (int i = 0; i < 25; ++i) {
    scenes.push_back(synthetic_scene(100 + i, 4 + i % 5));
    Keyframe kf;
    kf.T_world_body.translation() = Vec3(i, 0, 0);
    kf.sh = spherical_harmonic_descriptor(scenes.back(), shc);
    kf.scan_context = make_scan_context(scenes.back(), scc);
    db.add(kf);
  }
  EXPECT_EQ(db.size(), 25u);
  for (int q = 0; q < 5; ++q) {
    const std::vector<Vec3> query = synthetic_scene(200 + q);
    const auto dq = spherical_harmonic_descriptor(query, shc);
    const ScanContext sq = make_scan_context(query, scc);
    std::vector<std::pair<double, int>> brute_sh, brute_sc;
    for (int i = 0; i < 25; ++i) {
      brute_sh.emplace_back(descriptor_distance(dq, db[i].sh), i);
      brute_sc.emplace_back(scan_context_distance(sq, db[i].scan_context).distance, i);
    }
    std::sort(brute_sh.begin(), brute_sh.end());
    std::sort(brute_sc.begin(), brute_sc.end());
    const auto sh = db.nearest_spherical_harmonic(dq, 5);
    const auto sc = db.nearest_scan_context(sq, 5, 0);
    ASSERT_EQ(sh.size(), 5u);
    ASSERT_EQ(sc.size(), 5u);
    for (int k = 0; k < 5; ++k) {
      EXPECT_EQ(sh[k].index, brute_sh[k].second);
      EXPECT_DOUBLE_EQ(sh[k].distance, brute_sh[k].first);
      EXPECT_EQ(sc[k].index, brute_sc[k].second);
      EXPECT_DOUBLE_EQ(sc[k].distance, brute_sc[k].first);
    }
    // With the ring-key preselection the result is a subset ranked the same way.
    const auto pre = db.nearest_scan_context(sq, 3, 10);
    ASSERT_EQ(pre.size(), 3u);
    EXPECT_LE(pre[0].distance, pre[1].distance);
    EXPECT_LE(pre[1].distance, pre[2].distance);
  }
  // More results than keyframes: all of them.
  EXPECT_EQ(
      db.nearest_spherical_harmonic(spherical_harmonic_descriptor(scenes[0], shc), 100).size(),
      25u);
  // A keyframe with a descriptor of another size is refused.
  Keyframe bad;
  SphericalHarmonicConfig small;
  small.max_degree = 3;
  bad.sh = spherical_harmonic_descriptor(scenes[0], small);
  bad.scan_context = make_scan_context(scenes[0], scc);
  EXPECT_THROW(db.add(bad), Error);
  EXPECT_EQ(db.size(), 25u);
}

}  // namespace
}  // namespace earol::lio
