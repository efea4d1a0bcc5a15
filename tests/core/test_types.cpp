// Platform parameters, mount geometry, errors and time conversion.
#include <gtest/gtest.h>

#include "earol/core/core.hpp"

namespace {

double elevation_deg(const Eigen::Vector3d& d) {
  return earol::rad_to_deg(std::atan2(d.z(), std::hypot(d.x(), d.y())));
}

TEST(Platform, DefaultsAreThePapersTableI) {
  const earol::PlatformParams p;
  EXPECT_DOUBLE_EQ(p.mass_kg, 1.89);
  EXPECT_DOUBLE_EQ(p.max_thrust_n, 50.485);
  EXPECT_NEAR(p.thrust_to_weight(), 2.72, 0.06);  // paper: 2.67 with g = 10
  EXPECT_NO_THROW(p.validate());
  earol::PlatformParams bad = p;
  bad.mass_kg = -1.0;
  EXPECT_THROW(bad.validate(), earol::Error);
}

TEST(Platform, TiltedMountSeesAheadAtSensorHeightButNotBehind) {
  earol::LidarParams lidar;
  lidar.mount = earol::LidarMount::kTilted;
  const Eigen::Matrix3d R_lidar_body = lidar.R_body_lidar().transpose();
  auto visible = [&](const Eigen::Vector3d& dir_body) {
    const double el = elevation_deg(R_lidar_body * dir_body);
    return el >= lidar.min_elevation_deg && el <= lidar.max_elevation_deg;
  };
  EXPECT_TRUE(visible(Eigen::Vector3d(5, 0, 0)));
  EXPECT_FALSE(visible(Eigen::Vector3d(-5, 0, 0)));
  // The forward band spans about −32°…+27°, the backward one −72°…−13° (docs/paper-notes.md).
  const auto forward_el = [&](double el_deg) {
    return visible(Eigen::Vector3d(std::cos(earol::deg_to_rad(el_deg)), 0,
                                   std::sin(earol::deg_to_rad(el_deg))));
  };
  EXPECT_TRUE(forward_el(26.0));
  EXPECT_FALSE(forward_el(28.0));
  EXPECT_TRUE(forward_el(-31.0));
  EXPECT_FALSE(forward_el(-33.0));
  lidar.mount = earol::LidarMount::kUpright;
  EXPECT_TRUE((lidar.R_body_lidar() - Eigen::Matrix3d::Identity()).norm() < 1e-15);
}

TEST(Errors, CheckThrowsWithTheMessage) {
  try {
    const int n = -3;
    EAROL_CHECK(n > 0, "n must be positive, got " << n);
    FAIL() << "no throw";
  } catch (const earol::Error& e) {
    EXPECT_STREQ(e.what(), "n must be positive, got -3");
  }
}

TEST(Time, NanosecondConversionKeepsPrecision) {
  const std::int64_t ns = 1403636579758555392LL;  // a EuRoC stamp
  const double s = earol::seconds_from_ns(ns);
  EXPECT_NEAR(s - 1403636579.0, 0.758555392, 1e-6);
  EXPECT_LE(std::llabs(earol::ns_from_seconds(s) - ns), 256);
}

TEST(OdometryState, NamesDegenerateAxes) {
  EXPECT_EQ(earol::degenerate_axes_to_string(earol::kAxisX | earol::kAxisY | earol::kAxisYaw), "x,y,yaw");
  EXPECT_EQ(earol::degenerate_axes_to_string(0), "");
}

TEST(TargetEstimate, PredictsWithConstantVelocity) {
  earol::TargetEstimate t;
  t.stamp_s = 10.0;
  t.p_world = Eigen::Vector3d(1, 2, 0);
  t.v_world = Eigen::Vector3d(0.5, 0, 0);
  EXPECT_TRUE(t.predict_position(12.0).isApprox(Eigen::Vector3d(2, 2, 0)));
}

}  // namespace
