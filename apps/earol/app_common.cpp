#include "app_common.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "earol/core/error.hpp"

namespace earol::app {

CLI::App* subcommand_group(CLI::App& app, const std::string& name, const std::string& description) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    if (sub->get_name() == name) return sub;
  }
  CLI::App* group = app.add_subcommand(name, description);
  group->require_subcommand(1);
  return group;
}

void write_json(const std::string& path, const nlohmann::json& value) {
  std::ofstream out(path);
  if (!out) throw Error("cannot write JSON to '" + path + "'");
  out << value.dump(2) << '\n';
  if (!out) throw Error("writing JSON to '" + path + "' failed");
}

Progress::Progress(std::string label) : label_(std::move(label)), tty_(isatty(STDERR_FILENO)) {}

Progress::~Progress() {
  if (tty_ && last_percent_ >= 0 && !finished_) std::fputc('\n', stderr);
}

void Progress::update(double fraction, const std::string& detail) {
  const int percent = static_cast<int>(fraction * 100.0);
  if (percent == last_percent_) return;
  // On a terminal redraw in place; in a log print every 10 %.
  if (!tty_ && last_percent_ >= 0 && percent / 10 == last_percent_ / 10) return;
  last_percent_ = percent;
  std::fprintf(stderr, tty_ ? "\r%s: %3d%% %s\033[K" : "%s: %3d%% %s\n", label_.c_str(), percent,
               detail.c_str());
  std::fflush(stderr);
}

void Progress::done(const std::string& detail) {
  std::fprintf(stderr, tty_ ? "\r%s: done %s\033[K\n" : "%s: done %s\n", label_.c_str(),
               detail.c_str());
  finished_ = true;
}

}  // namespace earol::app
