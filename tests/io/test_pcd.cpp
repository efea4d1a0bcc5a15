// PCD files: round trip, PCL (the trusted reader) loads what earol writes, bad files are errors.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "common/data_dir.hpp"
#include "earol/core/error.hpp"
#include "earol/io/pcd.hpp"

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("earol_test_pcd_" + name)).string();
}

std::vector<Eigen::Vector3f> random_points(int n) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-50.0f, 50.0f);
  std::vector<Eigen::Vector3f> pts(n);
  for (auto& p : pts) p = Eigen::Vector3f(u(rng), u(rng), u(rng));
  return pts;
}

std::string read_error(const std::string& path) {
  try {
    earol::io::read_pcd_points(path);
  } catch (const earol::Error& e) {
    return e.what();
  }
  return "";
}

TEST(Pcd, BinaryAndAsciiRoundTripExactly) {
  const auto pts = random_points(5000);
  for (bool binary : {true, false}) {
    const std::string path = temp_path(binary ? "bin.pcd" : "ascii.pcd");
    earol::io::write_pcd(path, pts, binary);
    const auto back = earol::io::read_pcd_points(path);
    ASSERT_EQ(back.size(), pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      // binary is bit-exact; ASCII with 9 significant digits round-trips floats too
      EXPECT_EQ(back[i], pts[i]) << (binary ? "binary" : "ascii") << " point " << i;
    }
  }
}

TEST(Pcd, PclReadsTheFileEarolWrites) {
  const auto pts = random_points(1000);
  const std::string path = temp_path("for_pcl.pcd");
  earol::io::write_pcd(path, pts);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile(path, cloud), 0);
  ASSERT_EQ(cloud.size(), pts.size());
  EXPECT_EQ(cloud.width, pts.size());
  EXPECT_EQ(cloud.height, 1u);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(cloud[i].getVector3fMap(), pts[i]);
  }
  // The header is the plain v0.7 one CloudCompare reads.
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first.rfind("# .PCD v0.7", 0), 0u) << first;
}

TEST(Pcd, EarolReadsPclFilesWithMoreFieldsAndDropsNonFinitePoints) {
  pcl::PointCloud<pcl::PointXYZI> cloud;
  cloud.push_back(pcl::PointXYZI(1.0f));
  cloud.back().x = 1;
  cloud.back().y = 2;
  cloud.back().z = 3;
  pcl::PointXYZI nan_point;
  nan_point.x = nan_point.y = nan_point.z = std::numeric_limits<float>::quiet_NaN();
  cloud.push_back(nan_point);
  cloud.is_dense = false;
  const std::string path = temp_path("xyzi_compressed.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(path, cloud), 0);
  const auto pts = earol::io::read_pcd_points(path);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_EQ(pts[0], Eigen::Vector3f(1, 2, 3));
}

TEST(Pcd, MissingEmptyTruncatedAndPointlessFilesAreErrors) {
  EXPECT_NE(read_error(temp_path("missing.pcd")).find("cannot open"), std::string::npos);

  const std::string empty = temp_path("empty.pcd");
  std::ofstream(empty, std::ios::binary).close();
  EXPECT_NE(read_error(empty).find("empty"), std::string::npos);

  const std::string full = temp_path("full.pcd");
  earol::io::write_pcd(full, random_points(2000));
  const auto size = std::filesystem::file_size(full);
  const std::string cut = temp_path("cut.pcd");
  std::filesystem::copy_file(full, cut, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(cut, size / 2);
  EXPECT_NE(read_error(cut).find("cannot read PCD"), std::string::npos) << read_error(cut);

  const std::string ascii = temp_path("full_ascii.pcd");
  earol::io::write_pcd(ascii, random_points(2000), false);
  const std::string ascii_cut = temp_path("cut_ascii.pcd");
  std::filesystem::copy_file(ascii, ascii_cut, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(ascii_cut, std::filesystem::file_size(ascii) / 2);
  EXPECT_NE(read_error(ascii_cut).find("cannot read PCD"), std::string::npos)
      << read_error(ascii_cut);

  const std::string garbage = temp_path("garbage.pcd");
  std::ofstream(garbage) << "this is not a point cloud\n";
  EXPECT_FALSE(read_error(garbage).empty());

  const std::string none = temp_path("none.pcd");
  earol::io::write_pcd(none, {});
  EXPECT_NE(read_error(none).find("no finite points"), std::string::npos) << read_error(none);

  std::vector<Eigen::Vector3f> bad = random_points(3);
  bad[1].y() = std::numeric_limits<float>::infinity();
  EXPECT_THROW(earol::io::write_pcd(temp_path("bad.pcd"), bad), earol::Error);
}

TEST(Pcd, RealScanReadsAsPclReadsIt) {
  EAROL_REQUIRE_DATA("lidar_pair", dir);
  const std::string path = dir + "/251370668.pcd";
  const auto pts = earol::io::read_pcd_points(path);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile(path, cloud), 0);
  std::vector<Eigen::Vector3f> finite;
  for (const auto& p : cloud) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      finite.push_back(p.getVector3fMap());
    }
  }
  ASSERT_EQ(pts.size(), finite.size());
  EXPECT_GT(pts.size(), 60000u);
  for (std::size_t i = 0; i < pts.size(); i += 97) EXPECT_EQ(pts[i], finite[i]);
}

}  // namespace
