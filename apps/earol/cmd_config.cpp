// `earol config check FILE`: load a platform configuration and report what it says.
#include <cstdio>

#include "app_common.hpp"
#include "earol/io/vehicle_config.hpp"

namespace earol::app {

void add_config_command(CLI::App& app, CommandRunner& runner) {
  CLI::App* config = app.add_subcommand("config", "Inspect configuration files");
  config->require_subcommand(1);
  CLI::App* check = config->add_subcommand("check", "Validate a platform YAML file (config/platform.yaml)");
  auto file = std::make_shared<std::string>();
  check->add_option("file", *file, "YAML file to check")->required();
  check->callback([&runner, file] {
    runner.run = [file] {
      const VehicleConfig cfg = io::load_vehicle_config(*file);
      std::printf("%s: ok (mass %.3f kg, thrust-to-weight %.2f, mount %s)\n", file->c_str(),
                  cfg.platform.mass_kg, cfg.platform.thrust_to_weight(),
                  to_string(cfg.lidar.mount));
      return kExitOk;
    };
  });
}

}  // namespace earol::app
