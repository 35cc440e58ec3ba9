#pragma once
/// Builds a Model from a URDF (kinematics, inertia, limits, contact points) and an actuator YAML (drives, rotors).
///
/// URDF conventions (docs/robot-model.md): the root link is the floating base; actuated joints are `revolute` with a
/// full <limit>; `fixed` joints merge their child link into the parent body (the link stays as a Frame). Zero-mass
/// fixed links named `*_toe` / `*_heel` are foot contact points; links named `*_contact` are collision points.
#include <filesystem>

#include "models/actuators.hpp"
#include "models/model.hpp"

namespace aakd {

/// Loads `urdf` and `actuators`; throws InputError naming the file and the element on bad input.
Model load_model(const std::filesystem::path& urdf, const std::filesystem::path& actuators);

/// The actuator file that goes with a URDF by convention: "robot.urdf" → "robot.actuators.yaml" beside it.
std::filesystem::path default_actuator_file(const std::filesystem::path& urdf);

/// Loads a URDF with its conventional actuator file.
Model load_model(const std::filesystem::path& urdf);

/// Builds a model from URDF text (tests); `name` stands for the file in messages.
Model build_model_from_urdf_text(const std::string& urdf_text, const std::string& name, const ActuatorSet& actuators);

}  // namespace aakd
