#pragma once
/// Strict YAML reading for config files: every field is named in errors with file and line, unknown keys are errors.
///
///   YamlFile file = load_yaml_file(path);
///   YamlMap root(file.root, file.path, "");         // "" = top level
///   double mu = root.get("friction", 0.8);          // optional with default
///   auto spec = root.require<std::string>("robot");  // required
///   YamlMap phase = root.map("phase");               // nested map, named "phase" in messages
///   root.finish();                                   // throws on keys nobody asked for
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "models/error.hpp"

namespace aakd {

struct YamlFile {
  std::filesystem::path path;
  YAML::Node root;
};

/// Parses a YAML file; syntax errors become InputError with the file and line.
YamlFile load_yaml_file(const std::filesystem::path& path);
/// Parses YAML text (for tests and embedded specs); `name` stands for the file in messages.
YamlFile parse_yaml_text(const std::string& text, const std::string& name);

/// 1-based line of a node, or 0 when unknown.
int yaml_line(const YAML::Node& node);

class YamlMap {
 public:
  /// `context` is the dotted path of this map in the file ("" for the root), used in messages.
  YamlMap(const YAML::Node& node, std::filesystem::path file, std::string context);

  bool has(const std::string& key) const;
  template <class T>
  T require(const std::string& key);
  template <class T>
  T get(const std::string& key, const T& fallback);
  template <class T>
  std::optional<T> optional(const std::string& key);
  /// A nested map (required).
  YamlMap map(const std::string& key);
  /// The raw node of a key (marks it as used); throws when missing.
  YAML::Node node(const std::string& key);
  /// Keys in file order (for maps keyed by name, such as joints).
  std::vector<std::string> keys() const;
  /// Throws InputError listing every key that was never read.
  void finish() const;

  /// "FILE:LINE: context.key: " prefix for a message about `key` (or about the map itself when key is empty).
  std::string where(const std::string& key = "") const;
  const std::filesystem::path& file() const { return file_; }
  const std::string& context() const { return context_; }
  std::string child_context(const std::string& key) const;

 private:
  template <class T>
  T convert(const YAML::Node& value, const std::string& key) const;

  YAML::Node node_;
  std::filesystem::path file_;
  std::string context_;
  std::set<std::string> used_;
};

/// Human name of a YAML scalar type for "expected X" messages.
template <class T>
const char* yaml_type_name();

// ---- implementation of the templates ----

template <class T>
T YamlMap::convert(const YAML::Node& value, const std::string& key) const {
  try {
    return value.as<T>();
  } catch (const YAML::Exception&) {
    std::string got = value.IsScalar() ? "'" + value.Scalar() + "'" : (value.IsSequence() ? "a list" : "a map");
    throw InputError(where(key) + "expected " + yaml_type_name<T>() + ", got " + got);
  }
}

template <class T>
T YamlMap::require(const std::string& key) {
  if (!has(key)) throw InputError(where() + "missing required field '" + child_context(key) + "'");
  used_.insert(key);
  return convert<T>(node_[key], key);
}

template <class T>
T YamlMap::get(const std::string& key, const T& fallback) {
  if (!has(key)) return fallback;
  used_.insert(key);
  return convert<T>(node_[key], key);
}

template <class T>
std::optional<T> YamlMap::optional(const std::string& key) {
  if (!has(key)) return std::nullopt;
  used_.insert(key);
  return convert<T>(node_[key], key);
}

template <class T>
const char* yaml_type_name() {
  if constexpr (std::is_same_v<T, bool>) return "true or false";
  else if constexpr (std::is_integral_v<T>) return "an integer";
  else if constexpr (std::is_floating_point_v<T>) return "a number";
  else if constexpr (std::is_same_v<T, std::string>) return "a string";
  else if constexpr (std::is_same_v<T, std::vector<double>>) return "a list of numbers";
  else if constexpr (std::is_same_v<T, std::vector<std::string>>) return "a list of strings";
  else return "a value of another type";
}

}  // namespace aakd
