// A mapped site on disk (issue 21): save -> load gives back the same keyframes, descriptors,
// map points (hence the same voxel map) and pose graph; a file of another format version, a
// foreign file, a truncated one and a missing one are refused by name.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "earol/core/error.hpp"
#include "earol/core/so3.hpp"
#include "earol/lio/map_file.hpp"
#include "earol/mapping/voxel_map.hpp"

namespace earol::lio {
namespace {

std::string scratch_dir(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("earol_test_map_file_" + name + "_" +
                  std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove_all(p);
  return p.string();
}

SiteMap example_site() {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  std::normal_distribution<double> n(0.0, 1.0);
  SiteMap m;
  const RelocalizerConfig cfg;
  m.sh = cfg.sh;
  m.scan_context = cfg.scan_context;
  for (int k = 0; k < 6; ++k) {
    std::vector<Vec3> cloud;
    for (int i = 0; i < 2000; ++i) cloud.emplace_back(u(rng), u(rng), 0.3 * u(rng));
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = so3::exp(Vec3(0.02 * n(rng), 0.02 * n(rng), n(rng)));
    T.translation() = Vec3(k, 0.5 * k, 1.0);
    m.keyframes.add(make_keyframe(cloud, T, cfg));
    for (std::size_t i = 0; i < cloud.size(); i += 10) {
      m.points_world.push_back(T * cloud[i]);
      m.views_world.push_back((T.translation() - m.points_world.back()).normalized());
    }
  }
  for (int k = 0; k + 1 < 6; ++k) {
    PoseGraphEdge e;
    e.from = k;
    e.to = k + 1;
    e.T_from_to = m.keyframes[k].T_world_body.inverse() * m.keyframes[k + 1].T_world_body;
    e.information = Mat6::Identity() * (k + 1);
    m.edges.push_back(e);
  }
  PoseGraphEdge loop;
  loop.from = 5;
  loop.to = 0;
  loop.loop_closure = true;
  m.edges.push_back(loop);
  return m;
}

TEST(SiteMapFile, SaveLoadGivesTheSameMapAndGraph) {
  const SiteMap a = example_site();
  const std::string dir = scratch_dir("roundtrip");
  save_site_map(dir, a);
  const SiteMap b = load_site_map(dir);
  EXPECT_EQ(b.sh.max_degree, a.sh.max_degree);
  EXPECT_EQ(b.sh.shell_edges_m, a.sh.shell_edges_m);
  EXPECT_EQ(b.scan_context.rings, a.scan_context.rings);
  EXPECT_EQ(b.scan_context.max_radius_m, a.scan_context.max_radius_m);
  ASSERT_EQ(b.keyframes.size(), a.keyframes.size());
  for (std::size_t k = 0; k < a.keyframes.size(); ++k) {
    EXPECT_EQ(b.keyframes[k].T_world_body.matrix(), a.keyframes[k].T_world_body.matrix());
    EXPECT_EQ(b.keyframes[k].R_level_body, a.keyframes[k].R_level_body);
    EXPECT_EQ(b.keyframes[k].sh.energies, a.keyframes[k].sh.energies);
    EXPECT_EQ(b.keyframes[k].sh.num_points, a.keyframes[k].sh.num_points);
    EXPECT_EQ(b.keyframes[k].scan_context.matrix, a.keyframes[k].scan_context.matrix);
    EXPECT_EQ(b.keyframes[k].scan_context.ring_key, a.keyframes[k].scan_context.ring_key);
  }
  EXPECT_EQ(b.points_world, a.points_world);
  EXPECT_EQ(b.views_world, a.views_world);
  ASSERT_EQ(a.edges.size(), 6u);  // five odometry edges and the loop closure
  ASSERT_EQ(b.edges.size(), a.edges.size());
  for (std::size_t k = 0; k < a.edges.size(); ++k) {
    EXPECT_EQ(b.edges[k].from, a.edges[k].from);
    EXPECT_EQ(b.edges[k].to, a.edges[k].to);
    EXPECT_EQ(b.edges[k].T_from_to.matrix(), a.edges[k].T_from_to.matrix());
    EXPECT_EQ(b.edges[k].information, a.edges[k].information);
    EXPECT_EQ(b.edges[k].loop_closure, a.edges[k].loop_closure);
  }
  // The voxel map rebuilt from the loaded points is the saved one, point for point.
  mapping::VoxelMapConfig vc;
  vc.view_directions = true;
  mapping::VoxelHashMap ma(vc), mb(vc);
  ma.insert(a.points_world, a.views_world);
  mb.insert(b.points_world, b.views_world);
  EXPECT_EQ(ma.points(), mb.points());
  // Searches over the loaded keyframes answer as over the saved ones.
  const auto qa = a.keyframes.nearest_spherical_harmonic(a.keyframes[2].sh, 3);
  const auto qb = b.keyframes.nearest_spherical_harmonic(a.keyframes[2].sh, 3);
  ASSERT_EQ(qa.size(), 3u);  // six keyframes: the three nearest
  ASSERT_EQ(qb.size(), qa.size());
  for (std::size_t i = 0; i < qa.size(); ++i) EXPECT_EQ(qa[i].index, qb[i].index);
  std::filesystem::remove_all(dir);
}

std::vector<char> read_all(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_all(const std::string& file, const std::vector<char>& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void expect_refused(const std::string& dir, const std::string& text) {
  try {
    load_site_map(dir);
    ADD_FAILURE() << "loaded a bad map file; expected an error with '" << text << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("earol_map.bin"), std::string::npos) << e.what();
  }
}

TEST(SiteMapFile, OtherVersionForeignTruncatedAndMissingFilesAreRefused) {
  const std::string dir = scratch_dir("bad");
  save_site_map(dir, example_site());
  const std::string file = dir + "/earol_map.bin";
  const std::vector<char> good = read_all(file);

  std::vector<char> bytes = good;
  const std::uint32_t other = kMapFormatVersion + 1;
  std::memcpy(bytes.data() + 8, &other, sizeof(other));
  write_all(file, bytes);
  expect_refused(dir, "format version " + std::to_string(other) + ", this build reads version " +
                          std::to_string(kMapFormatVersion));

  bytes = good;
  bytes[0] = 'X';
  write_all(file, bytes);
  expect_refused(dir, "not an earol map");

  for (const std::size_t keep : {std::size_t{4}, good.size() / 2, good.size() - 1}) {
    bytes.assign(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(keep));
    write_all(file, bytes);
    expect_refused(dir, "truncated");
  }
  bytes = good;
  bytes.push_back(0);
  write_all(file, bytes);
  expect_refused(dir, "trailing bytes");

  std::filesystem::remove_all(dir);
  expect_refused(dir, "cannot open");
  SiteMap bad = example_site();
  bad.views_world.pop_back();
  EXPECT_THROW(save_site_map(dir, bad), Error);
}

}  // namespace
}  // namespace earol::lio
