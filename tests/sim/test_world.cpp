// Ray casting and distances against closed forms and brute force.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/sim/builtin_targets.hpp"
#include "earol/sim/world.hpp"

namespace earol::sim {
namespace {

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

TEST(World, RaycastFlatGroundMatchesPlaneDistance) {
  World w;
  GroundConfig g;
  g.height_m = 0.37;
  w.set_ground(g);
  std::mt19937_64 rng(1);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d o(std::uniform_real_distribution<double>(-5, 5)(rng),
                            std::uniform_real_distribution<double>(-5, 5)(rng),
                            std::uniform_real_distribution<double>(0.5, 4)(rng));
    const Eigen::Vector3d d = random_unit(rng);
    RayHit hit;
    const bool got = w.raycast(o, d, 100.0, 0.0, &hit);
    const double expected = d.z() < 0.0 ? (g.height_m - o.z()) / d.z() : -1.0;
    if (expected > 0.0 && expected <= 100.0) {
      ASSERT_TRUE(got);
      EXPECT_NEAR(hit.range_m, expected, 1e-9);
      EXPECT_NEAR(hit.p_world.z(), g.height_m, 1e-9);
      EXPECT_EQ(hit.object_id, World::kGroundId);
      ++hits;
    } else {
      EXPECT_FALSE(got);
    }
  }
  EXPECT_GT(hits, 500);
}

TEST(World, RaycastSphereMatchesClosedForm) {
  World w;
  w.ground().enabled = false;
  const Eigen::Vector3d c(1.0, -2.0, 3.0);
  const double r = 1.3;
  w.add(Shape::sphere(c, r, 0.6));
  std::mt19937_64 rng(2);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d o = c + 6.0 * random_unit(rng);
    // Aim near the sphere so most rays hit.
    const Eigen::Vector3d target = c + 1.6 * r * random_unit(rng);
    const Eigen::Vector3d d = (target - o).normalized();
    // Closed form: |o + s d − c|² = r².
    const Eigen::Vector3d oc = o - c;
    const double b = oc.dot(d);
    const double disc = b * b - (oc.squaredNorm() - r * r);
    RayHit hit;
    const bool got = w.raycast(o, d, 50.0, 0.0, &hit);
    if (disc > 1e-12) {
      ASSERT_TRUE(got);
      EXPECT_NEAR(hit.range_m, -b - std::sqrt(disc), 1e-9);
      EXPECT_NEAR((hit.p_world - c).norm(), r, 1e-9);
      EXPECT_NEAR(hit.normal_world.dot((hit.p_world - c) / r), 1.0, 1e-9);
      EXPECT_DOUBLE_EQ(hit.reflectivity, 0.6);
    } else if (disc < -1e-9) {
      EXPECT_FALSE(got);
    }
  }
}

TEST(World, RaycastCylinderMatchesClosedForm) {
  World w;
  w.ground().enabled = false;
  const Eigen::Vector3d base(2.0, 1.0, 0.0);
  const double r = 0.4, h = 2.5;
  w.add(Shape::cylinder(base, r, h));
  std::mt19937_64 rng(3);
  int side_hits = 0;
  for (int i = 0; i < 2000; ++i) {
    // Horizontal rays at heights inside the cylinder: hits are on the side, closed form in 2-D.
    const double z = std::uniform_real_distribution<double>(0.05, h - 0.05)(rng);
    const double a = std::uniform_real_distribution<double>(0, 2 * kPi)(rng);
    const Eigen::Vector3d o = base + Eigen::Vector3d(5 * std::cos(a), 5 * std::sin(a), z);
    const double aim = std::uniform_real_distribution<double>(-0.6, 0.6)(rng);
    const Eigen::Vector3d target = base + Eigen::Vector3d(-aim * std::sin(a), aim * std::cos(a), z);
    const Eigen::Vector3d d = (target - o).normalized();
    const Eigen::Vector2d o2 = (o - base).head<2>(), d2 = d.head<2>();
    const double A = d2.squaredNorm(), B = o2.dot(d2), C = o2.squaredNorm() - r * r;
    const double disc = B * B - A * C;
    RayHit hit;
    const bool got = w.raycast(o, d, 50.0, 0.0, &hit);
    if (disc > 1e-12) {
      ASSERT_TRUE(got);
      EXPECT_NEAR(hit.range_m, (-B - std::sqrt(disc)) / A, 1e-9);
      EXPECT_NEAR((hit.p_world - base).head<2>().norm(), r, 1e-9);
      ++side_hits;
    } else if (disc < -1e-9) {
      EXPECT_FALSE(got);
    }
  }
  EXPECT_GT(side_hits, 1000);
  // Straight down onto the top cap.
  RayHit hit;
  ASSERT_TRUE(w.raycast(base + Eigen::Vector3d(0.1, -0.2, 10.0), -Eigen::Vector3d::UnitZ(), 50, 0, &hit));
  EXPECT_NEAR(hit.range_m, 10.0 - h, 1e-9);
  EXPECT_NEAR(hit.normal_world.z(), 1.0, 1e-12);
}

TEST(World, RaycastRotatedBoxAndRing) {
  World w;
  w.ground().enabled = false;
  // A box turned 30° about z: a ray along the box's own x axis hits its face at half length.
  const double yaw = deg_to_rad(30.0);
  w.add(Shape::box(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(2.0, 1.0, 0.5), 0.5, yaw));
  const Eigen::Vector3d ux(std::cos(yaw), std::sin(yaw), 0.0);
  RayHit hit;
  ASSERT_TRUE(w.raycast(Eigen::Vector3d(0, 0, 1) + 7.0 * ux, -ux, 50, 0, &hit));
  EXPECT_NEAR(hit.range_m, 6.0, 1e-9);
  EXPECT_NEAR(hit.normal_world.dot(ux), 1.0, 1e-12);

  // Ring: a ray along its axis through the centre passes; one through the band hits the cap.
  World r;
  r.ground().enabled = false;
  r.add(Shape::ring(Eigen::Vector3d(5, 0, 1), Eigen::Vector3d::UnitX(), 1.0, 0.08, 0.03));
  EXPECT_FALSE(r.raycast(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::UnitX(), 50, 0, &hit));
  ASSERT_TRUE(r.raycast(Eigen::Vector3d(0, 0.485, 1), Eigen::Vector3d::UnitX(), 50, 0, &hit));
  EXPECT_NEAR(hit.range_m, 5.0 - 0.04, 1e-9);
  // Radially from the centre, the inner surface at 0.47 m.
  ASSERT_TRUE(r.raycast(Eigen::Vector3d(5, 0, 1), Eigen::Vector3d::UnitZ(), 50, 0, &hit));
  EXPECT_NEAR(hit.range_m, 0.47, 1e-9);
}

TEST(World, DistancesMatchClosedForms) {
  World w;
  GroundConfig g;
  g.height_m = 0.0;
  w.set_ground(g);
  const Eigen::Vector3d c(0, 5, 2);
  w.add(Shape::sphere(c, 1.0));
  w.add(Shape::cylinder(Eigen::Vector3d(6, 0, 0), 0.5, 3.0));
  // Plane.
  EXPECT_NEAR(w.distance(Eigen::Vector3d(-4, -4, 0.8)), 0.8, 1e-12);
  // Sphere (nearer than the ground).
  const Eigen::Vector3d p = c + Eigen::Vector3d(0.3, 1.1, 0.2);
  EXPECT_NEAR(w.distance(p), (p - c).norm() - 1.0, 1e-12);
  // Cylinder side.
  const Eigen::Vector3d q(6.0 + 0.9 * std::cos(1.0), 0.9 * std::sin(1.0), 1.5);
  EXPECT_NEAR(w.distance(q), 0.4, 1e-12);
  // Inside the sphere: negative.
  EXPECT_NEAR(w.distance(c + Eigen::Vector3d(0, 0, 0.25)), -0.75, 1e-12);
  // Gradient points away from the sphere.
  const Eigen::Vector3d grad = w.distance_gradient(p);
  EXPECT_NEAR(grad.dot((p - c).normalized()), 1.0, 1e-6);
  // Through the DistanceField interface.
  const WorldDistanceField field(w);
  Eigen::Vector3d gf;
  EXPECT_NEAR(field.distance(p, &gf), (p - c).norm() - 1.0, 1e-12);
  EXPECT_NEAR((gf - grad).norm(), 0.0, 1e-9);
}

TEST(World, BvhFirstHitEqualsBruteForce) {
  World w;
  w.ground().enabled = false;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-10, 10);
  std::vector<Shape> shapes;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d c(u(rng), u(rng), 0.5 * u(rng));
    switch (i % 4) {
      case 0: shapes.push_back(Shape::box(c, Eigen::Vector3d(1, 0.5, 0.8), 0.5, u(rng))); break;
      case 1: shapes.push_back(Shape::sphere(c, 0.4)); break;
      case 2: shapes.push_back(Shape::cylinder(c, 0.3, 1.2)); break;
      default: shapes.push_back(Shape::ring(c, random_unit(rng))); break;
    }
  }
  w.add(shapes);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d o(u(rng), u(rng), u(rng));
    const Eigen::Vector3d d = random_unit(rng);
    double best = 30.0;
    int best_id = -1;
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      double s = 0.0;
      if (intersect_shape(shapes[k], o, d, best, &s, nullptr)) {
        best = s;
        best_id = static_cast<int>(k);
      }
    }
    RayHit hit;
    const bool got = w.raycast(o, d, 30.0, 0.0, &hit);
    ASSERT_EQ(got, best_id >= 0) << "ray " << i;
    if (got) {
      EXPECT_NEAR(hit.range_m, best, 1e-12);
      EXPECT_EQ(hit.object_id, best_id);
      ++hits;
    }
  }
  EXPECT_GT(hits, 300);
  // Distances: branch and bound equals the minimum over all shapes.
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    double best = std::numeric_limits<double>::infinity();
    for (const Shape& s : shapes) best = std::min(best, shape_distance(s, p));
    EXPECT_NEAR(w.distance(p), best, 1e-12);
  }
}

TEST(World, UndulatingGroundHitIsOnTheSurface) {
  World w;
  GroundConfig g;
  g.amplitude_m = 0.3;
  g.wavelength_m = 14.0;
  w.set_ground(g);
  std::mt19937_64 rng(6);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d o(std::uniform_real_distribution<double>(-20, 20)(rng),
                            std::uniform_real_distribution<double>(-20, 20)(rng), 1.5);
    Eigen::Vector3d d = random_unit(rng);
    if (d.z() > -0.05) d.z() = -0.05 - std::abs(d.z());
    d.normalize();
    RayHit hit;
    ASSERT_TRUE(w.raycast(o, d, 200.0, 0.0, &hit));
    EXPECT_NEAR(hit.p_world.z(), g.height_at(hit.p_world.x(), hit.p_world.y()), 1e-9);
    // First intersection: every point before the hit is above the ground.
    for (int k = 1; k < 200; ++k) {
      const Eigen::Vector3d q = o + (hit.range_m * k / 200.0) * d;
      ASSERT_GT(q.z(), g.height_at(q.x(), q.y()) - 1e-9);
    }
  }
}

TEST(World, PointCloudVoxelsAndDynamicObjects) {
  World w;
  w.ground().enabled = false;
  // A wall of points at x = 3 (voxel 0.1 m): rays along +x stop at the voxel face.
  std::vector<Eigen::Vector3f> pts;
  for (int iy = 0; iy < 40; ++iy)
    for (int iz = 0; iz < 20; ++iz) pts.emplace_back(3.05f, -2.0f + 0.1f * iy + 0.05f, 0.1f * iz + 0.05f);
  w.add_point_cloud(pts, 0.1);
  EXPECT_EQ(w.voxel_count(), 800u);
  RayHit hit;
  ASSERT_TRUE(w.raycast(Eigen::Vector3d(0, 0.03, 1.0), Eigen::Vector3d::UnitX(), 10, 0, &hit));
  EXPECT_NEAR(hit.range_m, 3.0, 1e-9);
  EXPECT_EQ(hit.object_id, World::kPointCloudId);
  EXPECT_NEAR(w.distance(Eigen::Vector3d(1.0, 0.0, 1.0)), 2.0, 1e-9);
  EXPECT_THROW(w.add_point_cloud({}, 0.1), Error);
  World empty;
  EXPECT_THROW(empty.add_point_cloud({}, 0.1), Error);

  // A sphere moving along +y at 1 m/s: seen at t = 0 in front, gone at t = 5.
  const int id = w.add_dynamic(Shape::sphere(Eigen::Vector3d::Zero(), 0.5), [](double t) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(1.5, t, 1.0);
    return T;
  });
  ASSERT_TRUE(w.raycast(Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d::UnitX(), 10, 0.0, &hit));
  EXPECT_EQ(hit.object_id, id);
  EXPECT_NEAR(hit.range_m, 1.0, 1e-9);
  ASSERT_TRUE(w.raycast(Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d::UnitX(), 10, 5.0, &hit));
  EXPECT_EQ(hit.object_id, World::kPointCloudId);
  EXPECT_NEAR(w.distance(Eigen::Vector3d(1.5, 0.0, 2.0), 0.0), 0.5, 1e-9);
}

TEST(World, BuiltinWorldsAndErrors) {
  for (const std::string& name : World::builtin_names()) {
    const World w = World::builtin(name);
    EXPECT_EQ(w.info().name, name);
    EXPECT_GT(w.shapes().size(), 3u);
    // The take-off point is free: clear of every obstacle by more than the airframe.
    const Eigen::Vector3d start = w.info().start_p_world + Eigen::Vector3d(0, 0, 1.0);
    EXPECT_GT(w.distance(start), 0.3) << name;
  }
  EXPECT_DOUBLE_EQ(World::builtin("maze").info().crop_above_m, 1.5);
  EXPECT_GT(World::builtin("outdoor").dynamic_count(), 0u);
  try {
    World::builtin("moon");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("moon"), std::string::npos);
    EXPECT_NE(msg.find("maze"), std::string::npos);
    EXPECT_NE(msg.find("open_field"), std::string::npos);
  }
  EXPECT_THROW(Shape::sphere(Eigen::Vector3d::Zero(), -1.0), Error);
  EXPECT_THROW(Shape::box(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 1)), Error);
  EXPECT_THROW(Shape::ring(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), Error);
}

TEST(World, MazeDimensionsFollowThePaper) {
  const World w = World::builtin("maze");
  // 17 × 12 m, walls 2.5 m: a ray up the inside of the south wall ends at its top.
  RayHit hit;
  ASSERT_TRUE(w.raycast(Eigen::Vector3d(8.5, -3.0, 2.4), Eigen::Vector3d::UnitY(), 20, 0, &hit));
  EXPECT_NEAR(hit.p_world.y(), -0.1, 1e-9);
  EXPECT_FALSE(w.raycast(Eigen::Vector3d(8.5, -3.0, 2.6), Eigen::Vector3d::UnitY(), 20, 0, &hit));
  // The corridor: 12 m long and narrow; from its west end along it the first hit is ≥ 11 m
  // away at the flying height between the fixtures.
  ASSERT_TRUE(w.raycast(Eigen::Vector3d(2.0, 0.8, 1.0), Eigen::Vector3d::UnitX(), 40, 0, &hit));
  EXPECT_GT(hit.range_m, 14.0);
  ASSERT_TRUE(w.raycast(Eigen::Vector3d(8.0, 0.8, 1.0), Eigen::Vector3d::UnitY(), 40, 0, &hit));
  EXPECT_NEAR(hit.range_m, 0.7, 1e-9);  // inner corridor wall face at y = 1.5
}

TEST(World, LineOfSightStopsShortOfTheTarget) {
  World w;
  // A wall 1 m thick at x ∈ [4, 5], from the ground to 3 m.
  w.add(Shape::box(Eigen::Vector3d(4.5, 0, 1.5), Eigen::Vector3d(1, 10, 3), 0.5));
  const Eigen::Vector3d eye(0, 0, 1);
  EXPECT_FALSE(w.line_of_sight(eye, Eigen::Vector3d(8, 0, 1)));           // through the wall
  EXPECT_TRUE(w.line_of_sight(eye, Eigen::Vector3d(3.9, 0, 1)));          // in front of it
  EXPECT_TRUE(w.line_of_sight(eye, Eigen::Vector3d(4.4, 0, 1), 0.5));     // stops 0.1 m short of its face
  EXPECT_FALSE(w.line_of_sight(eye, Eigen::Vector3d(4.6, 0, 1), 0.5));    // reaches 0.1 m into it
  EXPECT_TRUE(w.line_of_sight(eye, Eigen::Vector3d(8, 0, 3.5 + 8 * 2.5 / 4.0)));  // over its top
  EXPECT_TRUE(w.line_of_sight(eye, eye + Eigen::Vector3d(0.1, 0, 0), 0.5));      // nearer than the stop
  // The ground blocks a segment through it.
  EXPECT_FALSE(w.line_of_sight(eye, Eigen::Vector3d(2, 0, -1)));
  EXPECT_THROW(w.line_of_sight(eye, Eigen::Vector3d(NAN, 0, 0)), Error);
}

TEST(World, OutdoorWithoutItsMovingTarget) {
  const World with = World::builtin("outdoor");
  const World without = World::builtin("outdoor", false);
  EXPECT_EQ(with.shapes().size(), without.shapes().size());
  EXPECT_EQ(without.dynamic_count(), 0u);
  const std::optional<GroundTarget> own = builtin_moving_target("outdoor");
  ASSERT_TRUE(own.has_value());
  EXPECT_FALSE(builtin_moving_target("maze").has_value());
  // The world's moving ring is that vehicle's: a ray at its ring centre from the side hits the
  // world with it and passes through the world without it.
  const double t = 7.0;
  const Eigen::Vector3d ring = own->ring_center_world(t);
  const Eigen::Vector3d side = own->T_world_vehicle(t).linear().col(1);
  const Eigen::Vector3d eye = ring + 2.0 * side + Eigen::Vector3d(0, 0, 0.49);  // level with the band's top
  const Eigen::Vector3d dir = (ring + Eigen::Vector3d(0, 0, 0.49) - eye).normalized();
  EXPECT_TRUE(with.raycast(eye, dir, 2.2, t, nullptr));
  EXPECT_FALSE(without.raycast(eye, dir, 2.2, t, nullptr));
}

}  // namespace
}  // namespace earol::sim
