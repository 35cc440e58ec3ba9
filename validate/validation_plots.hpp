#pragma once
/// SVG plots of a torque validation, one file per joint, like the paper's "Actuation-Aware Planning" and "Simulated
/// Actuator Model" figures: (top) the judged torque against the envelope limits over time, with the phase changes
/// and the violating samples; (bottom) the torque-speed plane with the envelope at the open-circuit voltage and at
/// the lowest bus voltage seen, and the trajectory's (q̇, τ) points.
#include <filesystem>
#include <string>
#include <vector>

#include "trajectories/trajectory.hpp"
#include "validate/torque_validation.hpp"

namespace aakd {

class JointActuatorModel;

/// The SVG document for joint j (model order).
std::string joint_validation_svg(const JointActuatorModel& actuators, const Trajectory& traj,
                                 const TorqueValidation& result, int j);

/// Writes DIR/<joint>.svg for every joint (creating DIR), each atomically; returns the paths in joint order.
std::vector<std::filesystem::path> write_validation_plots(const JointActuatorModel& actuators, const Trajectory& traj,
                                                          const TorqueValidation& result,
                                                          const std::filesystem::path& dir);

}  // namespace aakd
