// aakd dyno synth PARAMS.yaml -o log.csv: a synthetic dyno log from a known motor file.
#include <fmt/format.h>

#include <map>

#include <iostream>
#include <memory>

#include "cli/verbs.hpp"
#include "models/dyno.hpp"
#include "models/io.hpp"
#include "models/motor_file.hpp"

namespace aakd::cli {

namespace {

struct DynoSynthArgs {
  std::string params, output;
  DynoSynthOptions options;
};

}  // namespace

void add_dyno_verb(CLI::App& app, ExitCode& exit_code) {
  CLI::App* dyno = app.add_subcommand("dyno", "Dynamometer logs (see docs/actuators.md, \"Dyno log format\")");
  dyno->require_subcommand(1);
  auto args = std::make_shared<DynoSynthArgs>();
  CLI::App* synth = dyno->add_subcommand(
      "synth",
      "Write a synthetic dyno log from a motor file: a current sweep at low speed in both directions, then a "
      "torque-speed sweep over the whole envelope at each voltage, with Gaussian noise and outliers");
  synth->add_option("params", args->params, "motor file (format aakd-motor/1) holding the true parameters")
      ->required()
      ->check(CLI::ExistingFile);
  synth->add_option("-o,--output", args->output, "CSV file to write")->required();
  synth->add_option("--samples", args->options.samples, "number of samples")->capture_default_str()->check(CLI::Range(100L, 100000000L));
  synth->add_option("--rate", args->options.sample_rate_Hz, "sample rate (Hz)")->capture_default_str()->check(CLI::PositiveNumber);
  synth->add_option("--noise", args->options.noise_fraction, "noise σ as a fraction of each channel's full scale (or reading)")
      ->capture_default_str()->check(CLI::Range(0.0, 0.5));
  const std::map<std::string, NoiseScale> noise_scales = {{"full-scale", NoiseScale::kFullScale},
                                                          {"reading", NoiseScale::kReading}};
  synth->add_option("--noise-of", args->options.noise_scale, "what --noise is a fraction of: full-scale or reading")
      ->transform(CLI::CheckedTransformer(noise_scales))->default_str("full-scale");
  synth->add_option("--outliers", args->options.outlier_fraction, "fraction of torque and bus-current samples that are spikes")
      ->capture_default_str()->check(CLI::Range(0.0, 0.5));
  synth->add_option("--seed", args->options.seed, "random seed")->capture_default_str();
  synth->add_option("--voltages", args->options.sweep_voltages_V, "open-circuit voltages of the torque-speed sweeps (V)")
      ->delimiter(',')->capture_default_str()->check(CLI::PositiveNumber);
  synth->add_option("--current-sweep-voltage", args->options.current_sweep_voltage_V, "bus voltage of the current sweep (V)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  synth->add_option("--battery-resistance", args->options.battery_resistance_ohm, "supply internal resistance R_b (ohm)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  synth->callback([args, &exit_code] {
    const MotorFile truth = load_motor_file(args->params);
    const DynoLog log = synthesize_dyno_log(truth.module, args->options);
    write_file_atomically(args->output, format_dyno_csv(log));
    std::cerr << fmt::format("dyno synth: wrote {} samples of module {} to {}\n", log.size(), truth.module.name,
                             args->output);
    exit_code.value = 0;
  });
}

}  // namespace aakd::cli
