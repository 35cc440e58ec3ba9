#include "cli/plan_world.hpp"

#include <filesystem>

#include "models/error.hpp"
#include "models/yaml.hpp"
#include "problems/motion_spec.hpp"

namespace aakd {

Terrain plan_terrain(const Trajectory& plan, const std::string& plan_path, const Terrain& otherwise) {
  const std::string& spec_yaml = plan.metadata.motion_spec_yaml;
  if (spec_yaml.empty()) return otherwise;
  const std::filesystem::path dir = std::filesystem::path(plan_path).parent_path();
  try {
    return parse_motion_spec(spec_yaml, plan_path + " (its motion spec)", dir).terrain;
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + " (the terrain comes from the plan's motion spec; for the simulator, "
                     "a --config with a terrain: section gives another)");
  }
}

SimConfig sim_config_for_plan(const Trajectory& plan, const std::string& plan_path, const std::string& config_path) {
  SimConfig config;
  bool terrain_given = false;
  if (!config_path.empty()) {
    const YamlFile file = load_yaml_file(config_path);
    YamlMap root(file.root, file.path, "");
    terrain_given = root.has("terrain");
    config = parse_sim_config(root);
  }
  if (!terrain_given) config.terrain = plan_terrain(plan, plan_path, config.terrain);
  return config;
}

}  // namespace aakd
