#pragma once
// Shared by the fit tests: the shipped default modules and a log filter.
#include <string>

#include "models/dyno.hpp"
#include "models/motor_file.hpp"

namespace aakd::test {

inline MotorModule shipped(const std::string& name) {
  return load_motor_file(std::string(AAKD_SOURCE_DIR) + "/models/robots/actuators/" + name + ".yaml").module;
}

/// A prior that is wrong by a few per cent everywhere, so the fit has to move every parameter.
inline MotorModule perturbed(MotorModule m) {
  m.motor.flux_linkage_Wb *= 1.05;
  m.motor.phase_resistance_ohm *= 0.9;
  m.motor.saturation_torque_Nm *= 1.1;
  m.gearbox.efficiency = 0.9;
  m.friction.coulomb_Nm *= 1.3;
  m.friction.viscous_Nms *= 0.7;
  return m;
}

inline double rel_error(double fitted, double truth) { return std::abs(fitted - truth) / std::abs(truth); }

}  // namespace aakd::test
