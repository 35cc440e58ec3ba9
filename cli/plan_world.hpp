#pragma once
/// The world a plan runs in: `aakd execute` (simulator or robot), `aakd simulate` and `aakd emulate --plan` take the
/// terrain the plan was solved on (its motion spec, in the plan's metadata), not the simulator's default flat floor:
/// the back flip starts on a 0.4 m platform.
#include <string>

#include "executor/sim/sim_config.hpp"
#include "models/terrain.hpp"
#include "trajectories/trajectory.hpp"

namespace aakd {

/// The terrain of the plan's motion spec, or `otherwise` when the plan carries none (a log, a hand-made plan).
/// Throws InputError naming the plan when its motion spec does not parse.
Terrain plan_terrain(const Trajectory& plan, const std::string& plan_path, const Terrain& otherwise);

/// `config_path`'s simulator configuration (the defaults when empty), with the plan's terrain unless that file sets
/// a `terrain:` of its own.
SimConfig sim_config_for_plan(const Trajectory& plan, const std::string& plan_path, const std::string& config_path);

}  // namespace aakd
