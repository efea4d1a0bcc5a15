#include "earol/io/yaml_reader.hpp"

#include <fstream>
#include <sstream>

namespace earol::io {

namespace detail {
std::string describe(const YAML::Node& node) {
  if (!node) return "nothing";
  if (node.IsNull()) return "null";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list of " + std::to_string(node.size());
  if (node.IsMap()) return "a mapping";
  return "an unknown node";
}
}  // namespace detail

YamlReader::YamlReader(YAML::Node node, std::string file, std::string prefix)
    : node_(std::move(node)), file_(std::move(file)), prefix_(std::move(prefix)) {}

YamlReader YamlReader::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return from_string(buffer.str(), path);
}

YamlReader YamlReader::from_string(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(origin + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw ConfigError(origin + ": the top level must be a mapping of keys");
  return YamlReader(root, origin, "");
}

bool YamlReader::has(const std::string& key) const { return bool(node_[key]); }

YAML::Node YamlReader::lookup(const std::string& key) {
  used_->insert(key);
  return node_[key];
}

std::string YamlReader::qualified(const std::string& key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

void YamlReader::fail_at(const YAML::Node& node, const std::string& message) const {
  std::string where = file_;
  if (node && node.Mark().line >= 0) where += ":" + std::to_string(node.Mark().line + 1);
  throw ConfigError(where + ": " + message);
}

void YamlReader::fail(const std::string& key, const std::string& message) const {
  fail_at(node_[key] ? node_[key] : node_, qualified(key) + ": " + message);
}

YamlReader YamlReader::child(const std::string& key) {
  YAML::Node value = lookup(key);
  if (!value || value.IsNull()) value = YAML::Node(YAML::NodeType::Map);
  if (!value.IsMap()) fail_at(value, qualified(key) + ": expected a mapping, got " + detail::describe(value));
  YamlReader kid(value, file_, qualified(key));
  kids_->push_back(kid);
  return kid;
}

std::vector<YamlReader> YamlReader::children(const std::string& key) {
  std::vector<YamlReader> out;
  YAML::Node value = lookup(key);
  if (!value || value.IsNull()) return out;
  if (!value.IsSequence()) fail_at(value, qualified(key) + ": expected a list, got " + detail::describe(value));
  for (std::size_t i = 0; i < value.size(); ++i) {
    YAML::Node item = value[i];
    const std::string name = qualified(key) + "[" + std::to_string(i) + "]";
    if (!item.IsMap()) fail_at(item, name + ": expected a mapping, got " + detail::describe(item));
    YamlReader kid(item, file_, name);
    kids_->push_back(kid);
    out.push_back(kid);
  }
  return out;
}

std::string YamlReader::key_name(const YAML::Node& key) const {
  // A YAML key may itself be a list or a mapping ("? [a, b]: 1"); config keys are names.
  if (!key.IsScalar()) {
    fail_at(key, (prefix_.empty() ? std::string("a key") : "a key of " + prefix_) +
                     " is " + detail::describe(key) + ", not a name");
  }
  return key.Scalar();
}

std::vector<std::string> YamlReader::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : node_) out.push_back(key_name(kv.first));
  return out;
}

void YamlReader::finish() const {
  for (const auto& kv : node_) {
    const std::string key = key_name(kv.first);
    if (!used_->count(key)) {
      YAML::Node key_node = kv.first;
      fail_at(key_node, "unknown key '" + qualified(key) + "'");
    }
  }
}

void YamlReader::finish_all() const {
  finish();
  for (const auto& kid : *kids_) kid.finish_all();
}

}  // namespace earol::io
