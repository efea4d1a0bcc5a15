#pragma once
/// \file
/// Shared plumbing of the `earol` subcommands: registration, JSON output, progress lines.
/// Algorithms never live here; each subcommand only wires libraries together.

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace earol::app {

/// Exit codes of every subcommand.
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,   ///< the work ran but did not succeed (e.g. a mission failed)
  kExitBadInput = 2,  ///< bad arguments, unreadable or malformed input
};

/// What the selected subcommand does once the command line has been parsed.
struct CommandRunner {
  std::function<int()> run;
};

/// The shared parent of grouped subcommands (`earol bench <x>`): created on first use, so
/// each cmd_bench_<x>.cpp adds its own child without knowing the others.
CLI::App* subcommand_group(CLI::App& app, const std::string& name, const std::string& description);

/// The q-quantile (q in [0, 1]) of `samples`, interpolating linearly between order statistics
/// (numpy's default); 0 for no samples. median(v) = percentile(v, 0.5).
double percentile(std::vector<double> samples, double q);
inline double median(std::vector<double> samples) { return percentile(std::move(samples), 0.5); }

/// Write one JSON object to `path` (pretty-printed); throws earol::Error when it cannot.
void write_json(const std::string& path, const nlohmann::json& value);

/// A one-line progress indicator on stderr, redrawn in place, shown only when stderr is a
/// terminal: logs and pipes (and the one-line error contract of the CLI checks) see no
/// progress lines, only the final `done()` summary.
class Progress {
 public:
  explicit Progress(std::string label);
  ~Progress();
  /// Redraw "label:  42% detail" (fraction in [0, 1]); nothing when the percentage is unchanged.
  void update(double fraction, const std::string& detail = "");
  /// Redraw "label: detail" without a percentage, for work of unknown length.
  void show(const std::string& detail);
  /// Whether update(fraction) would redraw: lets callers skip formatting a detail for nothing.
  bool would_redraw(double fraction) const { return tty_ && percent_of(fraction) != last_percent_; }
  /// The final line "label: done detail", on a terminal and in a log.
  void done(const std::string& detail = "");

 private:
  static int percent_of(double fraction);
  std::string label_;
  bool tty_ = false;
  bool drawn_ = false;
  int last_percent_ = -1;
  bool finished_ = false;
};

}  // namespace earol::app
