#include "models/yaml.hpp"

#include "models/io.hpp"

namespace aakd {

YamlFile load_yaml_file(const std::filesystem::path& path) {
  return parse_yaml_text(read_text_file(path), path.string());
}

YamlFile parse_yaml_text(const std::string& text, const std::string& name) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsDefined() || root.IsNull()) throw InputError(where(name) + "empty YAML document");
    if (!root.IsMap()) throw InputError(where(name, yaml_line(root)) + "expected a YAML map at the top level");
    return {name, root};
  } catch (const YAML::ParserException& e) {
    throw InputError(where(name, e.mark.line + 1) + "YAML syntax error: " + e.msg);
  }
}

int yaml_line(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

YamlMap::YamlMap(const YAML::Node& node, std::filesystem::path file, std::string context)
    : node_(node), file_(std::move(file)), context_(std::move(context)) {
  if (!node_.IsMap()) {
    throw InputError(aakd::where(file_.string(), yaml_line(node_)) + (context_.empty() ? "document" : context_) +
                     ": expected a map of fields");
  }
}

bool YamlMap::has(const std::string& key) const { return node_[key].IsDefined() && !node_[key].IsNull(); }

YamlMap YamlMap::map(const std::string& key) {
  if (!has(key)) throw InputError(where() + "missing required section '" + child_context(key) + "'");
  used_.insert(key);
  const YAML::Node child = node_[key];
  if (!child.IsMap()) throw InputError(where(key) + "expected a map of fields");
  return YamlMap(child, file_, child_context(key));
}

YAML::Node YamlMap::node(const std::string& key) {
  if (!has(key)) throw InputError(where() + "missing required field '" + child_context(key) + "'");
  used_.insert(key);
  return node_[key];
}

std::vector<std::string> YamlMap::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : node_) out.push_back(kv.first.as<std::string>());
  return out;
}

void YamlMap::finish() const {
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (!used_.count(key)) {
      throw InputError(aakd::where(file_.string(), yaml_line(kv.first)) + "unknown field '" + child_context(key) +
                       "'");
    }
  }
}

std::string YamlMap::child_context(const std::string& key) const {
  return context_.empty() ? key : context_ + "." + key;
}

std::string YamlMap::where(const std::string& key) const {
  const YAML::Node at = key.empty() || !node_[key].IsDefined() ? node_ : node_[key];
  const std::string field = key.empty() ? context_ : child_context(key);
  return aakd::where(file_.string(), yaml_line(at)) + (field.empty() ? "" : field + ": ");
}

}  // namespace aakd
