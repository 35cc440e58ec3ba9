#pragma once
/// The motor file (YAML, format "aakd-motor/1"): one module's motor, gearbox and friction parameters, the file
/// `aakd fit` writes and `plan`, `validate` and the simulator read (through the actuator file's `motor_file:`).
/// Schema and an example: docs/actuators.md.
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "models/actuator_model.hpp"

namespace aakd {

/// How one parameter was obtained by a fit.
struct FittedParameter {
  double value = 0;
  double std_dev = 0;          ///< one standard deviation (ceres::Covariance, scaled by the residual variance)
  bool identifiable = true;    ///< false: the log could not determine it; `value` is the prior, kept, not invented
  std::string note;            ///< why it is not identifiable, or other remarks
};

/// Provenance of a fitted motor file (the optional `fit:` section).
struct FitRecord {
  std::string log;             ///< the dyno log it came from
  long samples = 0;
  double residual_rms_Nm = 0;  ///< torque residual RMS over inliers
  std::map<std::string, FittedParameter> parameters;  ///< keyed by parameter name (see docs/actuators.md)
};

struct MotorFile {
  MotorModule module;
  std::optional<FitRecord> fit;
};

/// Reads and validates a motor file; throws InputError naming the file, line and field.
MotorFile load_motor_file(const std::filesystem::path& path);
/// Parses motor-file text; `name` stands for the file in messages.
MotorFile parse_motor_file(const std::string& text, const std::string& name);
/// The YAML text of a motor file (round-trips through parse_motor_file to the same numbers).
std::string format_motor_file(const MotorFile& file);

}  // namespace aakd
