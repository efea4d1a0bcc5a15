#pragma once
/// \file
/// `YamlReader`: maps a YAML mapping onto earol Config structs with errors a user can act on.
/// Every key that is read is remembered; `finish()` rejects the keys nobody asked for, so a
/// typo never silently falls back to a default. Messages read
///   "config/platform.yaml:4: platform.mass_kg: expected a number, got 'heavy'".
/// This header is the only place yaml-cpp appears; algorithm libraries never include it.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "earol/core/error.hpp"

namespace earol::io {

/// A configuration file problem: the message names the file, the key and, where known, the line.
class ConfigError : public Error {
 public:
  using Error::Error;
};

class YamlReader {
 public:
  /// Parse a file. Throws ConfigError when it is missing, unreadable or not YAML.
  static YamlReader from_file(const std::string& path);
  /// Parse text (for tests and embedded defaults); `origin` names it in messages.
  static YamlReader from_string(const std::string& text, const std::string& origin);

  /// Whether the mapping has `key`.
  bool has(const std::string& key) const;

  /// Read `key` into `out` when present (the default stays otherwise). Throws ConfigError on a
  /// wrong type. Supported: bool, int, unsigned, double, std::string, Eigen fixed vectors,
  /// std::vector<double>, std::vector<std::string>.
  template <typename T>
  void read(const std::string& key, T& out);

  /// Read `key`, which must be present.
  template <typename T>
  void require(const std::string& key, T& out) {
    if (!has(key)) fail_at(node_, "missing required key '" + qualified(key) + "'");
    read(key, out);
  }

  /// A nested mapping (marks the key used). Throws if present but not a mapping.
  YamlReader child(const std::string& key);
  /// Elements of a sequence of mappings under `key` (empty when absent).
  std::vector<YamlReader> children(const std::string& key);

  /// Keys of this mapping, in file order.
  std::vector<std::string> keys() const;

  /// Reject unread keys of this mapping (children finish themselves when asked).
  void finish() const;
  /// Reject unread keys here and in every child obtained so far.
  void finish_all() const;

  /// Throw a ConfigError about `key` with file and line.
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  const std::string& file() const { return file_; }
  const std::string& prefix() const { return prefix_; }
  /// Run `validate` (a Config's validate()), re-throwing its message prefixed with the file.
  template <typename F>
  void validate(F&& validate_fn) const {
    try {
      validate_fn();
    } catch (const ConfigError&) {
      throw;
    } catch (const Error& e) {
      throw ConfigError(file_ + ": " + e.what());
    }
  }

 private:
  YamlReader(YAML::Node node, std::string file, std::string prefix);
  std::string qualified(const std::string& key) const;
  [[noreturn]] void fail_at(const YAML::Node& node, const std::string& message) const;
  /// The text of a mapping key; throws ConfigError for a key that is a list or a mapping.
  std::string key_name(const YAML::Node& key) const;
  YAML::Node lookup(const std::string& key);

  YAML::Node node_;
  std::string file_;
  std::string prefix_;
  std::shared_ptr<std::set<std::string>> used_ = std::make_shared<std::set<std::string>>();
  std::shared_ptr<std::vector<YamlReader>> kids_ = std::make_shared<std::vector<YamlReader>>();
};

namespace detail {
std::string describe(const YAML::Node& node);
}

template <typename T>
void YamlReader::read(const std::string& key, T& out) {
  const YAML::Node value = lookup(key);
  if (!value) return;
  try {
    if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
      if (!value.IsSequence() || value.size() != static_cast<std::size_t>(T::SizeAtCompileTime)) {
        fail_at(value, qualified(key) + ": expected a list of " +
                           std::to_string(T::SizeAtCompileTime) + " numbers, got " +
                           detail::describe(value));
      }
      for (int i = 0; i < T::SizeAtCompileTime; ++i) {
        out(i) = value[static_cast<std::size_t>(i)].template as<double>();
      }
    } else {
      if (!value.IsScalar() && !std::is_same_v<T, std::vector<double>> &&
          !std::is_same_v<T, std::vector<std::string>>) {
        fail_at(value, qualified(key) + ": expected a single value, got " + detail::describe(value));
      }
      out = value.template as<T>();
    }
  } catch (const YAML::Exception&) {
    std::string expected = "a value of the right type";
    if constexpr (std::is_same_v<T, bool>) expected = "true or false";
    if constexpr (std::is_floating_point_v<T>) expected = "a number";
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) expected = "an integer";
    if constexpr (std::is_same_v<T, std::string>) expected = "a string";
    fail_at(value, qualified(key) + ": expected " + expected + ", got " + detail::describe(value));
  }
}

}  // namespace earol::io
