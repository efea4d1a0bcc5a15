// earol: the command-line tool. Parses the command line, runs the chosen subcommand and maps
// errors to exit codes: 2 with a one-line reason for bad input, 1 for a failed run.
#include <cstdio>
#include <exception>

#include "app_common.hpp"
#include "earol_commands.inc"
#include "earol/core/error.hpp"
#include "earol/core/version.hpp"

int main(int argc, char** argv) {
  using namespace earol::app;
  CLI::App app{"earol: LiDAR-inertial odometry, planning and control for a drone with a tilted MID360"};
  app.set_version_flag("--version", std::string("earol ") + earol::kVersion);
  app.require_subcommand(1);
  CommandRunner runner;
  add_all_commands(app, runner);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "earol: %s (see earol --help)\n", e.what());
    return kExitBadInput;
  }
  if (!runner.run) return kExitOk;
  try {
    return runner.run();
  } catch (const earol::Error& e) {
    std::fprintf(stderr, "earol: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "earol: internal error: %s\n", e.what());
    return kExitFailure;
  }
}
