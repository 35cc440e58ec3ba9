#pragma once
/// Dynamometer logs: the CSV format `aakd fit` reads, its strict reader, and a synthetic log generator that runs the
/// paper's dyno experiments on a known motor module (for tests, benchmarks and `aakd dyno synth`).
///
/// CSV format (docs/actuators.md, "Dyno log format"): a header row naming the columns, then one sample per row.
///   required: time_s, iq_A, speed_rad_s, torque_Nm, bus_V    (speed and torque at the module's output shaft)
///   optional: id_A, temperature_C, bus_A
/// Columns may come in any order; other columns are ignored and listed in DynoLog::ignored_columns. A column whose
/// name is a known quantity in other units (speed_rpm, torque_Nmm, bus_mV, ...) is an error.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "models/actuator_model.hpp"

namespace aakd {

/// A dyno log as columns (dim samples each); optional columns are empty when absent.
struct DynoLog {
  std::vector<double> time_s;
  std::vector<double> iq_A;         ///< q-axis current, amplitude-invariant (peak phase current)
  std::vector<double> speed_rad_s;  ///< output shaft
  std::vector<double> torque_Nm;    ///< output shaft, positive in the direction of positive speed
  std::vector<double> bus_V;
  std::vector<double> id_A;         ///< optional
  std::vector<double> temperature_C;///< optional
  std::vector<double> bus_A;        ///< optional: battery/bus current, positive when drawing
  std::vector<std::string> ignored_columns;  ///< extra header names, in file order

  size_t size() const { return time_s.size(); }
  bool has_id() const { return !id_A.empty(); }
  bool has_bus_current() const { return !bus_A.empty(); }
  bool has_temperature() const { return !temperature_C.empty(); }
};

/// Reads a dyno CSV; throws InputError "FILE:LINE: column NAME (N): expected X, got Y" on any bad cell, a missing
/// column, a wrong unit, NaN/inf, time going backwards, or an empty file.
DynoLog read_dyno_csv(const std::filesystem::path& path);
/// The same on text; `name` stands for the file in messages.
DynoLog parse_dyno_csv(const std::string& text, const std::string& name);
/// CSV text of a log (all present columns; round-trips through parse_dyno_csv).
std::string format_dyno_csv(const DynoLog& log);

/// What the synthetic noise's σ is a fraction of.
enum class NoiseScale {
  kFullScale,  ///< each channel's full scale (largest magnitude in the log): a transducer spec'd in % FS
  kReading,    ///< each sample's true value: noise proportional to the signal
};

/// The synthetic experiments and their imperfections.
struct DynoSynthOptions {
  long samples = 100000;
  double sample_rate_Hz = 1000;
  double noise_fraction = 0.01;    ///< Gaussian noise, σ = this × the channel's full scale or reading
  NoiseScale noise_scale = NoiseScale::kFullScale;
  double outlier_fraction = 0.01;  ///< probability that a torque (and, separately, a bus-current) sample is a spike
  uint64_t seed = 1;
  std::vector<double> sweep_voltages_V = {40, 50, 60};  ///< open-circuit voltages of the torque-speed sweeps
  double current_sweep_voltage_V = 60;
  double current_sweep_speed_fraction = 0.05;  ///< ± this × no-load speed during the current sweep
  double current_sweep_share = 0.3;            ///< fraction of the samples spent on the current sweep
  double battery_resistance_ohm = 0.1;         ///< R_b of the supply battery (bus_V = V_oc − R_b·bus_A)
  double temperature_C = 40;
};

/// A synthetic log from `truth`: a current sweep at low speed in both directions (peak torque, k_t, gearbox
/// efficiency) and, at each sweep voltage, a torque-speed sweep over the whole admissible envelope (four quadrants).
/// Experiments are separated by a 1 s pause in time_s. Deterministic for a given seed.
DynoLog synthesize_dyno_log(const MotorModule& truth, const DynoSynthOptions& options);

}  // namespace aakd
