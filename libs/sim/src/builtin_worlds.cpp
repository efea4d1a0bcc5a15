// The built-in worlds of docs/design.md. Coordinates are chosen together with the built-in flight
// paths in flight_path.cpp (which keep clear of every wall).
#include <sstream>

#include "earol/core/error.hpp"
#include "earol/core/math.hpp"
#include "earol/sim/builtin_targets.hpp"
#include "earol/sim/world.hpp"

namespace earol::sim {

namespace {

constexpr double kWallThickness = 0.2;

// A wall segment from a to b (xy), of the given height, standing on z = 0.
Shape wall(double x0, double y0, double x1, double y1, double height_m, double reflectivity = 0.55) {
  const Eigen::Vector2d a(x0, y0), b(x1, y1);
  const Eigen::Vector2d d = b - a;
  const double length = d.norm() + kWallThickness;  // overlap at the corners
  const Eigen::Vector2d c = 0.5 * (a + b);
  return Shape::box(Eigen::Vector3d(c.x(), c.y(), 0.5 * height_m),
                    Eigen::Vector3d(length, kWallThickness, height_m), reflectivity,
                    std::atan2(d.y(), d.x()));
}

// The paper's indoor experiment: a roofless 17 × 12 m maze whose first leg is a 12 m narrow
// corridor (1.6 m wide), walls 2.5 m high, flown at about 1 m. Sparse fixtures (pillars, door
// frames, crates) give the odometry something besides the planes, as a real building has.
World make_maze() {
  World w;
  WorldInfo& info = w.info();
  info.name = "maze";
  info.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, -0.5), Eigen::Vector3d(18, 13, 3.5));
  info.start_p_world = Eigen::Vector3d(1.0, 0.8, 0.0);
  info.start_yaw_rad = 0.0;
  info.flight_altitude_m = 1.0;
  info.crop_above_m = 1.5;  // EAROL VII-B: returns above 1.5 m removed in the maze
  GroundConfig g;
  g.reflectivity = 0.2;
  w.set_ground(g);
  const double H = 2.5;
  std::vector<Shape> s;
  // Outer walls.
  s.push_back(wall(0, 0, 17, 0, H));
  s.push_back(wall(17, 0, 17, 12, H));
  s.push_back(wall(17, 12, 0, 12, H));
  s.push_back(wall(0, 12, 0, 0, H));
  // The corridor: x 2…14 between the south wall and y = 1.6.
  s.push_back(wall(2, 1.6, 14, 1.6, H));
  // Start bay (x < 2, y < 4) closed to the north.
  s.push_back(wall(0, 4, 2, 4, H));
  s.push_back(wall(2, 4, 2, 12, H));
  // Inner maze walls.
  s.push_back(wall(5, 1.6, 5, 8, H));
  s.push_back(wall(9, 4, 9, 12, H));
  s.push_back(wall(12, 1.6, 12, 9, H));
  s.push_back(wall(12, 6, 15, 6, H));
  s.push_back(wall(5, 8, 7, 8, H));
  // Fixtures in the corridor at irregular spacing: pilasters and a door frame.
  for (double x : {3.3, 6.1, 7.9, 10.6, 13.1}) {
    s.push_back(Shape::box(Eigen::Vector3d(x, 0.2, 0.5 * H), Eigen::Vector3d(0.3, 0.2, H), 0.6));
  }
  s.push_back(Shape::box(Eigen::Vector3d(8.8, 1.42, 1.1), Eigen::Vector3d(0.12, 0.16, 2.2), 0.7));
  s.push_back(Shape::box(Eigen::Vector3d(9.8, 1.42, 1.1), Eigen::Vector3d(0.12, 0.16, 2.2), 0.7));
  s.push_back(Shape::cylinder(Eigen::Vector3d(4.4, 1.35, 0), 0.08, 2.5, 0.5));  // pipe
  // Crates and pillars in the rooms.
  s.push_back(Shape::box(Eigen::Vector3d(16.4, 3.0, 0.3), Eigen::Vector3d(0.8, 0.6, 0.6), 0.45));
  s.push_back(Shape::box(Eigen::Vector3d(14.6, 8.5, 0.4), Eigen::Vector3d(0.8, 0.8, 0.8), 0.4, 0.4));
  s.push_back(Shape::box(Eigen::Vector3d(13.0, 11.3, 0.5), Eigen::Vector3d(1.2, 0.6, 1.0), 0.5));
  s.push_back(Shape::box(Eigen::Vector3d(11.6, 4.5, 0.35), Eigen::Vector3d(0.5, 0.5, 0.7), 0.5));
  s.push_back(Shape::cylinder(Eigen::Vector3d(7.5, 6.0, 0), 0.2, 2.5, 0.45));
  s.push_back(Shape::box(Eigen::Vector3d(6.0, 2.3, 0.3), Eigen::Vector3d(0.6, 0.9, 0.6), 0.5));
  s.push_back(Shape::box(Eigen::Vector3d(3.5, 10.0, 0.6), Eigen::Vector3d(1.0, 1.0, 1.2), 0.5));
  s.push_back(Shape::box(Eigen::Vector3d(1.0, 3.5, 0.4), Eigen::Vector3d(0.8, 0.5, 0.8), 0.5));
  w.add(s);
  return w;
}

// 60 × 60 m outdoor site: vegetation clusters, shipping containers, an open-air maze of 3 m
// walls in the middle, static rings on poles and a moving ring carried by a ground vehicle.
World make_outdoor(bool with_moving_target) {
  World w;
  WorldInfo& info = w.info();
  info.name = "outdoor";
  info.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-30, -30, -0.5), Eigen::Vector3d(30, 30, 8));
  info.start_p_world = Eigen::Vector3d(-24.0, -24.0, 0.0);
  info.start_yaw_rad = 0.0;
  info.flight_altitude_m = 2.0;
  info.crop_above_m = 0.0;
  GroundConfig g;
  g.reflectivity = 0.3;
  w.set_ground(g);
  std::vector<Shape> s;
  // Shipping containers (ISO 40 ft: 12.2 × 2.44 × 2.59 m), some stacked.
  const Eigen::Vector3d c40(12.2, 2.44, 2.59);
  const Eigen::Vector3d c20(6.1, 2.44, 2.59);
  s.push_back(Shape::box(Eigen::Vector3d(0, -19, 1.295), c40, 0.5));
  s.push_back(Shape::box(Eigen::Vector3d(0, -19, 3.885), c20, 0.45));
  s.push_back(Shape::box(Eigen::Vector3d(-1, -16.2, 1.295), c40, 0.55, 0.05));
  s.push_back(Shape::box(Eigen::Vector3d(19.5, 0, 1.295), c40, 0.5, kPi / 2));
  s.push_back(Shape::box(Eigen::Vector3d(16.8, 2.5, 1.295), c20, 0.6, kPi / 2 + 0.1));
  s.push_back(Shape::box(Eigen::Vector3d(2, 19.5, 1.295), c40, 0.5));
  s.push_back(Shape::box(Eigen::Vector3d(-6, 19.5, 1.295), c20, 0.5));
  s.push_back(Shape::box(Eigen::Vector3d(-19.5, 3, 1.295), c20, 0.5, kPi / 2));
  s.push_back(Shape::box(Eigen::Vector3d(-19.5, -6, 1.295), c40, 0.55, kPi / 2));
  // Open-air maze, 3 m walls, x and y in [−8, 8].
  const double H = 3.0;
  s.push_back(wall(-8, -8, 8, -8, H, 0.6));
  s.push_back(wall(8, -8, 8, 4, H, 0.6));
  s.push_back(wall(8, 8, -8, 8, H, 0.6));
  s.push_back(wall(-8, 8, -8, -4, H, 0.6));
  s.push_back(wall(-4, -8, -4, 3, H, 0.6));
  s.push_back(wall(0, 8, 0, -3, H, 0.6));
  s.push_back(wall(4, -4, 4, 5, H, 0.6));
  s.push_back(wall(-4, 3, -1.5, 3, H, 0.6));
  // Static rings on poles beside the loop (1 m diameter, 8 cm band).
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(-21.0, 0.0, 1.8), Eigen::Vector3d(0.0, -26.5, 2.0),
                                   Eigen::Vector3d(26.5, 10.0, 1.6), Eigen::Vector3d(10.0, 26.5, 2.2)}) {
    const Eigen::Vector3d axis = std::abs(c.x()) > std::abs(c.y()) ? Eigen::Vector3d::UnitX()
                                                                   : Eigen::Vector3d::UnitY();
    s.push_back(Shape::ring(c, axis, 1.0, 0.08, 0.03, 0.85));
    s.push_back(Shape::cylinder(Eigen::Vector3d(c.x(), c.y(), 0.0), 0.04, c.z() - 0.5, 0.5));
  }
  // Scattered clutter: barrels and a shed.
  s.push_back(Shape::cylinder(Eigen::Vector3d(-12, -27, 0), 0.3, 0.9, 0.5));
  s.push_back(Shape::cylinder(Eigen::Vector3d(-11.2, -27.3, 0), 0.3, 0.9, 0.5));
  s.push_back(Shape::box(Eigen::Vector3d(27.5, -14, 1.2), Eigen::Vector3d(3, 4, 2.4), 0.45, 0.2));
  s.push_back(Shape::box(Eigen::Vector3d(-26, 14, 1.0), Eigen::Vector3d(2, 2, 2.0), 0.5));
  w.add(s);
  // Vegetation clusters in the four quadrants.
  w.add_vegetation(Eigen::Vector2d(-15, -15), 5.0, 14, 1);
  w.add_vegetation(Eigen::Vector2d(15, -15), 5.0, 12, 2);
  w.add_vegetation(Eigen::Vector2d(15, 15), 6.0, 16, 3);
  w.add_vegetation(Eigen::Vector2d(-15, 15), 5.0, 12, 4);
  if (with_moving_target) builtin_moving_target("outdoor")->add_to(w);
  return w;
}

// The degenerate case: gently undulating ground (±0.3 m) and a few far objects.
World make_open_field() {
  World w;
  WorldInfo& info = w.info();
  info.name = "open_field";
  info.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-40, -40, -1), Eigen::Vector3d(40, 40, 8));
  info.start_p_world = Eigen::Vector3d(0.0, 0.0, 0.0);
  info.flight_altitude_m = 1.5;
  info.crop_above_m = 0.0;
  GroundConfig g;
  g.amplitude_m = 0.3;
  g.wavelength_m = 14.0;
  g.reflectivity = 0.3;
  w.set_ground(g);
  std::vector<Shape> s;
  s.push_back(Shape::box(Eigen::Vector3d(30, 8, 1.2), Eigen::Vector3d(2.4, 6, 2.6), 0.5, 0.3));
  s.push_back(Shape::cylinder(Eigen::Vector3d(-27, 20, -0.3), 0.25, 6.0, 0.4));
  s.push_back(Shape::sphere(Eigen::Vector3d(-27, 20, 6.0), 1.8, 0.35));
  s.push_back(Shape::box(Eigen::Vector3d(-10, -33, 1.0), Eigen::Vector3d(6.1, 2.44, 2.59), 0.5, 1.2));
  w.add(s);
  return w;
}

}  // namespace

std::vector<std::string> World::builtin_names() { return {"maze", "outdoor", "open_field"}; }

std::optional<GroundTarget> builtin_moving_target(const std::string& world_name) {
  if (world_name != "outdoor") return std::nullopt;
  // The moving ring: a ground vehicle looping south of the open-air maze at 1 m/s.
  TargetConfig tc;
  tc.speed_mps = 1.0;
  return GroundTarget({Eigen::Vector2d(-6, -11), Eigen::Vector2d(6, -11), Eigen::Vector2d(8, -13.5),
                       Eigen::Vector2d(-8, -13.5)},
                      tc);
}

World World::builtin(const std::string& name, bool with_moving_target) {
  if (name == "maze") return make_maze();
  if (name == "outdoor") return make_outdoor(with_moving_target);
  if (name == "open_field") return make_open_field();
  std::ostringstream known;
  const auto names = builtin_names();
  for (std::size_t i = 0; i < names.size(); ++i) known << (i ? ", " : "") << names[i];
  throw Error("unknown world '" + name + "' (known: " + known.str() +
              ", or a .yaml/.pcd world file)");
}

}  // namespace earol::sim
