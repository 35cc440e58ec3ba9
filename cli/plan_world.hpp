#pragma once
/// The world a plan runs in: `aakd execute --sim` and `aakd simulate` simulate the terrain the plan was solved on
/// (its motion spec, in the plan's metadata), not the simulator's default flat floor: the back flip starts on a
/// 0.4 m platform.
#include <string>

#include "executor/sim/sim_config.hpp"
#include "trajectories/trajectory.hpp"

namespace aakd {

/// `config_path`'s simulator configuration (the defaults when empty), with the plan's terrain unless that file sets
/// a `terrain:` of its own. Throws InputError naming the plan when its motion spec does not parse.
SimConfig sim_config_for_plan(const Trajectory& plan, const std::string& plan_path, const std::string& config_path);

}  // namespace aakd
