#include "app_common.hpp"

#include <unistd.h>

#include <algorithm>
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

double percentile(std::vector<double> samples, double q) {
  if (samples.empty()) return 0.0;
  std::sort(samples.begin(), samples.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(samples.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const std::size_t j = std::min(i + 1, samples.size() - 1);
  return samples[i] + (pos - static_cast<double>(i)) * (samples[j] - samples[i]);
}

void write_json(const std::string& path, const nlohmann::json& value) {
  std::ofstream out(path);
  if (!out) throw Error("cannot write JSON to '" + path + "'");
  out << value.dump(2) << '\n';
  if (!out) throw Error("writing JSON to '" + path + "' failed");
}

Progress::Progress(std::string label) : label_(std::move(label)), tty_(isatty(STDERR_FILENO)) {}

Progress::~Progress() {
  if (drawn_ && !finished_) std::fputc('\n', stderr);  // an error message starts on its own line
}

int Progress::percent_of(double fraction) {
  if (!(fraction > 0.0)) return 0;  // also NaN
  return fraction >= 1.0 ? 100 : static_cast<int>(fraction * 100.0);
}

void Progress::update(double fraction, const std::string& detail) {
  if (!would_redraw(fraction)) return;
  last_percent_ = percent_of(fraction);
  std::fprintf(stderr, "\r%s: %3d%% %s\033[K", label_.c_str(), last_percent_, detail.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void Progress::show(const std::string& detail) {
  if (!tty_) return;
  std::fprintf(stderr, "\r%s: %s\033[K", label_.c_str(), detail.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void Progress::done(const std::string& detail) {
  std::fprintf(stderr, tty_ ? "\r%s: done %s\033[K\n" : "%s: done %s\n", label_.c_str(),
               detail.c_str());
  finished_ = true;
}

}  // namespace earol::app
