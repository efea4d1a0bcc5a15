// write_lio_result_bag: bad results are refused with an earol::Error naming what and where,
// before a file is created. (What a good result holds is checked by python3-rosbag in
// tests/io/ros1_result_bag.sh.)
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>

#include "earol/core/error.hpp"
#include "earol/io/ros1_results.hpp"

namespace earol::io {
namespace {

std::string refusal(const std::vector<TumPose>& poses, const std::vector<Eigen::Vector3f>& map,
                    const std::string& path) {
  try {
    write_lio_result_bag(path, poses, Eigen::Isometry3d::Identity(), map);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Ros1Results, RefusesBadResultsBeforeWriting) {
  const std::string path = ::testing::TempDir() + "/earol_refused_result.bag";
  std::filesystem::remove(path);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const std::vector<Eigen::Vector3f> map = {{1, 2, 3}};
  EXPECT_NE(refusal({}, map, path).find("no poses"), std::string::npos);
  EXPECT_NE(refusal({{2.0, I}, {1.0, I}}, map, path).find("pose 1 is earlier"), std::string::npos);
  EXPECT_NE(refusal({{-1.0, I}}, map, path).find("ROS 1 time"), std::string::npos);
  Eigen::Isometry3d bad = I;
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(refusal({{1.0, I}, {1.1, bad}}, map, path).find("pose 1 is not finite"),
            std::string::npos);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(refusal({{1.0, I}}, {{1, 2, 3}, {nan, 0, 0}}, path).find("map point 1"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(Ros1Results, UnwritablePathIsAnError) {
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const std::string msg = refusal({{1.0, I}}, {}, "/nonexistent_dir_earol/result.bag");
  EXPECT_FALSE(msg.empty());
  EXPECT_NE(msg.find("/nonexistent_dir_earol/result.bag"), std::string::npos) << msg;
}

}  // namespace
}  // namespace earol::io
