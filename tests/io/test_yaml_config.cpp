// YAML loading of the platform config: good files load, bad ones name file, key and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/data_dir.hpp"
#include "earol/io/vehicle_config.hpp"

namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string load_error(const std::string& path) {
  try {
    earol::io::load_vehicle_config(path);
  } catch (const earol::io::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(VehicleConfig, ShippedPlatformFileLoadsThePaperPlatform) {
  const auto cfg =
      earol::io::load_vehicle_config(earol::testing::source_dir() + "/config/platform.yaml");
  EXPECT_DOUBLE_EQ(cfg.platform.mass_kg, 1.89);
  EXPECT_DOUBLE_EQ(cfg.platform.max_thrust_n, 50.485);
  EXPECT_DOUBLE_EQ(cfg.platform.inertia_kgm2.y(), 3.02e-3);
  EXPECT_EQ(cfg.lidar.mount, earol::LidarMount::kTilted);
  EXPECT_TRUE(cfg.imu.acc_in_g);
}

TEST(VehicleConfig, OverridesOnlyWhatTheFileSays) {
  const auto path = write_temp("earol_partial.yaml", "platform:\n  mass_kg: 2.5\nlidar:\n  mount: upright\n");
  const auto cfg = earol::io::load_vehicle_config(path);
  EXPECT_DOUBLE_EQ(cfg.platform.mass_kg, 2.5);
  EXPECT_DOUBLE_EQ(cfg.platform.max_thrust_n, 50.485);
  EXPECT_EQ(cfg.lidar.mount, earol::LidarMount::kUpright);
}

TEST(VehicleConfig, UnknownKeyNamesKeyFileAndLine) {
  const auto path = write_temp("earol_unknown.yaml", "platform:\n  mass_kg: 1.9\n  masss_kg: 2\n");
  const std::string err = load_error(path);
  EXPECT_NE(err.find("platform.masss_kg"), std::string::npos) << err;
  EXPECT_NE(err.find(path + ":3"), std::string::npos) << err;
}

TEST(VehicleConfig, NegativeMassIsRejectedNamingTheKey) {
  const auto path = write_temp("earol_negative.yaml", "platform:\n  mass_kg: -1.0\n");
  const std::string err = load_error(path);
  EXPECT_NE(err.find("platform.mass_kg"), std::string::npos) << err;
  EXPECT_NE(err.find(path), std::string::npos) << err;
}

TEST(VehicleConfig, WrongTypesAndShapesAreRejected) {
  std::string err = load_error(write_temp("earol_type.yaml", "platform:\n  mass_kg: heavy\n"));
  EXPECT_NE(err.find("expected a number"), std::string::npos) << err;
  EXPECT_NE(err.find(":2"), std::string::npos) << err;
  err = load_error(write_temp("earol_shape.yaml", "platform:\n  inertia_kgm2: [1, 2]\n"));
  EXPECT_NE(err.find("list of 3"), std::string::npos) << err;
  err = load_error(write_temp("earol_mount.yaml", "lidar:\n  mount: sideways\n"));
  EXPECT_NE(err.find("lidar.mount"), std::string::npos) << err;
  err = load_error(write_temp("earol_syntax.yaml", "platform: [1, 2\n"));
  EXPECT_NE(err.find("not valid YAML"), std::string::npos) << err;
  err = load_error("/nonexistent/earol.yaml");
  EXPECT_NE(err.find("cannot open"), std::string::npos) << err;
}

}  // namespace
