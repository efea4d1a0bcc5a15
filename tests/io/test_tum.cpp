// TUM files: exact round trip, deterministic bytes, and errors naming file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "common/data_dir.hpp"
#include "earol/core/error.hpp"
#include "earol/io/trajectory_eval.hpp"
#include "earol/io/tum.hpp"

namespace {

using earol::io::TumPose;

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("earol_test_tum_" + name)).string();
}

std::string write_text(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string read_error(const std::string& path) {
  try {
    earol::io::read_tum(path);
  } catch (const earol::Error& e) {
    return e.what();
  }
  return "";
}

std::vector<TumPose> random_poses(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  std::vector<TumPose> poses;
  double t = 1.7e9;  // a Unix epoch: stamps must survive at µs resolution and better
  for (int i = 0; i < n; ++i) {
    t += 0.1 + 1e-7 * (i % 7);
    TumPose p;
    p.stamp_s = t;
    p.T.setIdentity();
    p.T.linear() = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized())
                       .toRotationMatrix();
    p.T.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
    poses.push_back(p);
  }
  return poses;
}

TEST(Tum, RoundTripIsExactAndDeterministic) {
  const auto poses = random_poses(200, 7);
  const std::string a = temp_path("a.tum"), b = temp_path("b.tum");
  earol::io::write_tum(a, poses);
  const auto back = earol::io::read_tum(a);
  ASSERT_EQ(back.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(back[i].stamp_s, poses[i].stamp_s);  // %.17g round-trips doubles exactly
    EXPECT_EQ(back[i].T.translation(), poses[i].T.translation());
    EXPECT_LT((back[i].T.linear() - poses[i].T.linear()).norm(), 1e-14);
  }
  // The same poses give the same bytes.
  earol::io::write_tum(b, poses);
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  const std::string sa((std::istreambuf_iterator<char>(fa)), {});
  const std::string sb((std::istreambuf_iterator<char>(fb)), {});
  EXPECT_TRUE(sa == sb);
  EXPECT_EQ(std::count(sa.begin(), sa.end(), '\n'), 200);
}

TEST(Tum, ReadsCommentsBlankLinesAndTheColumnOrder) {
  const auto path = write_text("ok.tum",
                               "# timestamp tx ty tz qx qy qz qw\n"
                               "\n"
                               "1.0 1 2 3 0 0 0 1\r\n"
                               "2.5 4 5 6 0 0 0.70710678118654752 0.70710678118654752\n");
  const auto poses = earol::io::read_tum(path);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_DOUBLE_EQ(poses[1].stamp_s, 2.5);
  EXPECT_EQ(poses[1].T.translation(), Eigen::Vector3d(4, 5, 6));
  // qz = qw = 1/√2: 90° about z maps x to y.
  EXPECT_LT((poses[1].T.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(),
            1e-12);
}

TEST(Tum, MalformedLinesNameFileAndLine) {
  const auto short_line = write_text("short.tum", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n");
  const std::string e1 = read_error(short_line);
  EXPECT_NE(e1.find(short_line + ":2:"), std::string::npos) << e1;
  EXPECT_NE(e1.find("8 numbers"), std::string::npos) << e1;

  const auto text = write_text("text.tum", "1 0 0 0 0 0 0 1\n2 0 zero 0 0 0 0 1\n");
  EXPECT_NE(read_error(text).find(":2:"), std::string::npos);

  const auto extra = write_text("extra.tum", "1 0 0 0 0 0 0 1 9\n");
  EXPECT_NE(read_error(extra).find(":1:"), std::string::npos);

  const auto nan = write_text("nan.tum", "1 0 0 0 0 0 0 1\n2 nan 0 0 0 0 0 1\n");
  const std::string e2 = read_error(nan);
  EXPECT_NE(e2.find(":2:"), std::string::npos) << e2;
  EXPECT_NE(e2.find("not finite"), std::string::npos) << e2;
}

TEST(Tum, NonUnitQuaternionIsAnError) {
  const auto path = write_text("quat.tum", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 0.9\n");
  const std::string e = read_error(path);
  EXPECT_NE(e.find(":2:"), std::string::npos) << e;
  EXPECT_NE(e.find("quaternion"), std::string::npos) << e;
  // Within 1e-3 it is accepted and renormalised.
  const auto near = write_text("near.tum", "1 0 0 0 0 0 0 1.0004\n");
  const auto poses = earol::io::read_tum(near);
  EXPECT_LT((poses[0].T.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
}

TEST(Tum, TimeGoingBackwardsOrRepeatingIsAnError) {
  const auto back = write_text("back.tum", "1 0 0 0 0 0 0 1\n3 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n");
  const std::string e1 = read_error(back);
  EXPECT_NE(e1.find(":3:"), std::string::npos) << e1;
  EXPECT_NE(e1.find("backwards"), std::string::npos) << e1;
  const auto dup = write_text("dup.tum", "1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  const std::string e2 = read_error(dup);
  EXPECT_NE(e2.find(":2:"), std::string::npos) << e2;
  EXPECT_NE(e2.find("repeats"), std::string::npos) << e2;
}

TEST(Tum, MissingFileAndUnwritablePathAreErrors) {
  EXPECT_NE(read_error(temp_path("does_not_exist.tum")).find("cannot open"), std::string::npos);
  EXPECT_THROW(earol::io::write_tum("/nonexistent_dir/x.tum", random_poses(2, 1)), earol::Error);
  auto bad = random_poses(2, 1);
  bad[1].T.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(earol::io::write_tum(temp_path("nan_out.tum"), bad), earol::Error);
}

TEST(Tum, RealEurocGroundTruthLoadsAndEvaluatesAgainstARigidCopy) {
  EAROL_REQUIRE_DATA("euroc_mh01", dir);
  const std::string path = dir + "/groundtruth.tum";
  const auto poses = earol::io::read_tum(path);
  // Independent count: non-comment, non-blank lines.
  std::ifstream in(path);
  std::size_t lines = 0;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') ++lines;
  }
  ASSERT_EQ(poses.size(), lines);
  EXPECT_NEAR(poses.front().stamp_s, 1403636580.83856, 1e-6);
  EXPECT_NEAR(poses.front().T.translation().x(), 4.688319, 1e-12);
  // The same flight through a rigid offset: ATE 0 after alignment; the real trajectory exercises
  // association at 200 Hz over ~180 s.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(3, -1, 0.2);
  auto est = poses;
  for (auto& p : est) p.T = T * p.T;
  const auto r = earol::io::evaluate_trajectory(est, poses);
  EXPECT_EQ(r.matched_poses, poses.size());
  EXPECT_LT(r.ate_rmse_m, 1e-9);
  EXPECT_LT(r.z_drift_max_m, 1e-9);  // pure yaw + translation: the first-pose alignment undoes it
  EXPECT_LT(r.rpe_trans_pct, 1e-7);
  EXPECT_GT(r.rpe_segments, 100u);
  EXPECT_GT(r.ref_length_m, 50.0);
}

}  // namespace
