#pragma once
/// Fits a motor module's parameters to a dyno log (Ceres behind this adapter; no Ceres types here).
///
///   MotorFile prior = load_motor_file("u10.yaml");
///   ActuatorFit fit = fit_motor_module(read_dyno_csv("log.csv"), {.prior = prior.module});
///   write_file_atomically("u10-fitted.yaml", format_motor_file(fit.motor));
///
/// What the log identifies, and what it cannot (kept at the prior and reported as such): docs/actuators.md, "Fit".
#include <functional>
#include <string>
#include <vector>

#include "models/dyno.hpp"
#include "models/motor_file.hpp"

namespace aakd {

/// How the parameter covariance is computed: from the p × p normal matrix (default; fast), or by ceres::Covariance
/// with a sparse QR of the Jacobian (the cross-check; ~0.3 s more on a 100k-sample log).
enum class CovarianceMethod { kNormalEquations, kCeresSparseQr };

struct FitOptions {
  MotorModule prior;        ///< starting point, and the values kept for whatever the log cannot determine
  int max_iterations = 50;  ///< per robust stage
  int threads = 1;
  CovarianceMethod covariance = CovarianceMethod::kNormalEquations;
  /// Called with one-line progress messages (the CLI prints them to stderr); may be empty.
  std::function<void(const std::string&)> progress;
};

struct ActuatorFit {
  MotorFile motor;  ///< the fitted module, with its `fit:` record (every parameter: value, std, identifiable)
  /// Battery: R_b (also in motor.fit->parameters as battery_resistance_ohm) and the open-circuit voltage of each
  /// experiment segment (segments are separated by pauses in time_s).
  FittedParameter battery_resistance_ohm;
  std::vector<double> segment_open_circuit_V;
  std::vector<double> fitted_torque_Nm;  ///< model torque at each sample (dim log.size())
  std::vector<bool> outlier;             ///< samples the robust loss set aside (|residual| > 5 robust σ)
  double residual_rms_Nm = 0;            ///< torque residual RMS over the inliers
  int iterations = 0;
};

/// Robust (Cauchy) least-squares fit of k_t, saturation, gearbox efficiency, friction, R_s (when bus_A is logged)
/// and the battery resistance (when bus_V and bus_A are). Throws InputError when the log is too small to fit.
ActuatorFit fit_motor_module(const DynoLog& log, const FitOptions& options);

/// Names of the fitted parameters, in report order.
const std::vector<std::string>& fitted_parameter_names();

}  // namespace aakd
