// World files (earol::io::load_world*): the example world, built-ins, PCD worlds, errors.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "common/data_dir.hpp"
#include "earol/io/pcd.hpp"
#include "earol/io/world_yaml.hpp"
#include "earol/io/yaml_reader.hpp"

namespace earol::io {
namespace {

std::string expect_error(const std::string& yaml) {
  try {
    parse_world_yaml(yaml, "bad.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << yaml;
  return "";
}

TEST(WorldYaml, ExampleWarehouseLoadsAndRaycasts) {
  const std::string file = earol::testing::source_dir() + "/config/worlds/warehouse.yaml";
  const LoadedWorld lw = load_world(file);
  const sim::World& w = lw.world;
  EXPECT_EQ(w.info().name, "warehouse");
  EXPECT_FALSE(lw.builtin);
  EXPECT_EQ(lw.path_waypoints.size(), 4u);
  EXPECT_GE(w.shapes().size(), 12u);
  EXPECT_EQ(w.dynamic_count(), 3u);  // chassis, mast, ring
  // The east wall from 20 m, seen from the start along +x at 1 m (shelves are at y 3.5…4.5).
  sim::RayHit hit;
  ASSERT_TRUE(w.raycast(Eigen::Vector3d(2, 2, 1), Eigen::Vector3d::UnitX(), 40, 0, &hit));
  EXPECT_NEAR(hit.p_world.x(), 19.9, 1e-9);
  // The ring on its stand: through the centre along its axis nothing until the wall.
  ASSERT_TRUE(w.raycast(Eigen::Vector3d(10, 6, 1.5), Eigen::Vector3d::UnitX(), 40, 0, &hit));
  EXPECT_GT(hit.p_world.x(), 14.0);
  // Its band at 0.485 m off the centre is hit at the ring's face.
  ASSERT_TRUE(w.raycast(Eigen::Vector3d(10, 6, 1.5 + 0.485), Eigen::Vector3d::UnitX(), 40, 0, &hit));
  EXPECT_NEAR(hit.p_world.x(), 12.0 - 0.04, 1e-9);
}

TEST(WorldYaml, BuiltinNamesAndUnknownWorld) {
  EXPECT_TRUE(load_world("maze").builtin);
  try {
    load_world("atlantis");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("known: maze, outdoor, open_field"), std::string::npos) << e.what();
  }
}

TEST(WorldYaml, MalformedFilesNameFileAndKey) {
  std::string msg = expect_error("objects:\n  - {type: box, center: [0, 0, 1], size: [1, 1]}\n");
  EXPECT_NE(msg.find("bad.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("size"), std::string::npos) << msg;
  msg = expect_error("objects:\n  - {type: teapot, center: [0, 0, 1]}\n");
  EXPECT_NE(msg.find("teapot"), std::string::npos) << msg;
  msg = expect_error("objects:\n  - {type: sphere, center: [0, 0, 1], radius_m: -2}\n");
  EXPECT_NE(msg.find("radius"), std::string::npos) << msg;
  EXPECT_NE(msg.find("bad.yaml"), std::string::npos) << msg;
  msg = expect_error("grond: {height_m: 0}\n");
  EXPECT_NE(msg.find("grond"), std::string::npos) << msg;
  msg = expect_error("ground: {amplitude_m: 3.0, wavelength_m: 2.0}\n");
  EXPECT_NE(msg.find("steep"), std::string::npos) << msg;
  msg = expect_error("crop_above_m: -1\n");
  EXPECT_NE(msg.find("crop_above_m"), std::string::npos) << msg;
  msg = expect_error("targets:\n  - {waypoints_xy: [0, 0, 1], speed_mps: 1}\n");
  EXPECT_NE(msg.find("waypoints_xy"), std::string::npos) << msg;
  msg = expect_error("targets:\n  - {waypoints_xy: [0, 0, 1, 0, 0, 1], speed_mps: 3}\n");
  EXPECT_NE(msg.find("1.5"), std::string::npos) << msg;
  EXPECT_THROW(load_world_yaml("/nonexistent/world.yaml"), Error);
}

TEST(WorldYaml, PointCloudWorlds) {
  const std::string dir = (std::filesystem::temp_directory_path() / "earol_sim_world_yaml").string();
  std::filesystem::create_directories(dir);
  // A wall of points at x = 5.
  std::vector<Eigen::Vector3f> wall;
  for (int i = 0; i < 60; ++i)
    for (int k = 0; k < 30; ++k) wall.emplace_back(5.05f, -3.0f + 0.1f * i, 0.1f * k);
  write_pcd(dir + "/wall.pcd", wall);
  const LoadedWorld lw = load_world(dir + "/wall.pcd");
  sim::RayHit hit;
  ASSERT_TRUE(lw.world.raycast(Eigen::Vector3d(0, 0.02, 1.02), Eigen::Vector3d::UnitX(), 20, 0, &hit));
  EXPECT_NEAR(hit.range_m, 5.0, 1e-9);
  // A YAML world may include a cloud relative to itself.
  {
    std::ofstream f(dir + "/with_cloud.yaml");
    f << "ground: {enabled: false}\npoint_cloud: {file: wall.pcd, voxel_m: 0.2}\n";
  }
  const LoadedWorld lc = load_world(dir + "/with_cloud.yaml");
  EXPECT_GT(lc.world.voxel_count(), 0u);
  // A PCD world with no points is a one-line error.
  write_pcd(dir + "/one.pcd", {Eigen::Vector3f(1, 2, 3)});
  {
    std::ofstream f(dir + "/empty.pcd");
    f << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
         "WIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n";
  }
  try {
    load_world(dir + "/empty.pcd");
    FAIL() << "empty cloud accepted";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_NE(msg.find("empty.pcd"), std::string::npos) << msg;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace earol::io
