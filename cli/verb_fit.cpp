// aakd fit LOG.csv --module U10 -o u10.yaml: Ceres fit of a motor module to a dyno log.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/verbs.hpp"
#include "models/actuator_fit.hpp"
#include "models/error.hpp"
#include "models/io.hpp"
#include "models/svg_plot.hpp"

namespace aakd::cli {

namespace {

constexpr size_t kMaxPlotPoints = 3000;  ///< scatter points per series in the SVG (decimated evenly)
constexpr int kEnvelopePoints = 201;

struct FitArgs {
  std::string log, module, output, prior, plot;
  bool json = false;
  int threads = 1;
  CovarianceMethod covariance = CovarianceMethod::kNormalEquations;
};

std::string default_prior(const std::string& module) {
  std::string lower = module;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  return "models/robots/actuators/" + lower + ".yaml";
}

SvgPanel torque_panel(const DynoLog& log, const ActuatorFit& fit, size_t stride) {
  SvgPanel p{"Measured vs fitted output torque", "fitted torque (N·m)", "measured torque (N·m)", {}, {}, {}, {}, {}};
  SvgSeries in{"samples", {}, {}, SeriesStyle::kScatter, "#1f77b4", 1.2};
  SvgSeries out{"outliers (robust loss)", {}, {}, SeriesStyle::kScatter, "#d62728", 1.6};
  double lo = 0, hi = 0;
  for (size_t k = 0; k < log.size(); k += stride) {
    SvgSeries& s = fit.outlier[k] ? out : in;
    s.x.push_back(fit.fitted_torque_Nm[k]);
    s.y.push_back(log.torque_Nm[k]);
    lo = std::min(lo, fit.fitted_torque_Nm[k]);
    hi = std::max(hi, fit.fitted_torque_Nm[k]);
  }
  p.series = {in, out, SvgSeries{"measured = fitted", {lo, hi}, {lo, hi}, SeriesStyle::kLine, "black", 1.0}};
  return p;
}

SvgPanel envelope_panel(const DynoLog& log, const ActuatorFit& fit, size_t stride) {
  SvgPanel p{"Fitted torque-speed envelope over the measured points", "output speed (rad/s)", "output torque (N·m)",
             {}, {}, {}, {}, {}};
  p.series.push_back({"measured", {}, {}, SeriesStyle::kScatter, "#9aa9b8", 1.0});
  for (size_t k = 0; k < log.size(); k += stride) {
    p.series[0].x.push_back(log.speed_rad_s[k]);
    p.series[0].y.push_back(log.torque_Nm[k]);
  }
  const double w_max = *std::max_element(log.speed_rad_s.begin(), log.speed_rad_s.end());
  const double w_min = *std::min_element(log.speed_rad_s.begin(), log.speed_rad_s.end());
  std::vector<double> speeds(kEnvelopePoints);
  for (int i = 0; i < kEnvelopePoints; ++i) speeds[i] = w_min + (w_max - w_min) * i / (kEnvelopePoints - 1);
  std::vector<double> voltages = fit.segment_open_circuit_V;
  if (voltages.empty() || !fit.battery_resistance_ohm.identifiable) {
    voltages = {*std::max_element(log.bus_V.begin(), log.bus_V.end())};
  }
  std::sort(voltages.begin(), voltages.end());
  voltages.erase(std::unique(voltages.begin(), voltages.end(), [](double a, double b) { return std::abs(a - b) < 0.5; }),
                 voltages.end());
  const std::vector<std::string> colors = {"#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#1f77b4"};
  for (size_t i = 0; i < voltages.size(); ++i) {
    const SampledEnvelope env = sample_envelope(fit.motor.module, voltages[i], speeds);
    const std::string& color = colors[i % colors.size()];
    p.series.push_back({fmt::format("envelope at {:.1f} V", voltages[i]), env.speed, env.max_torque, SeriesStyle::kLine,
                        color, 1.8});
    p.series.push_back({"", env.speed, env.min_torque, SeriesStyle::kLine, color, 1.8});
  }
  return p;
}

}  // namespace

void add_fit_verb(CLI::App& app, ExitCode& exit_code) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* fit = app.add_subcommand(
      "fit",
      "Fit a motor module's parameters to a dyno log (Ceres, robust loss): k_t and flux linkage, saturation, gearbox "
      "efficiency, viscous and Coulomb friction, R_s (needs bus_A) and the battery resistance (needs bus_V, bus_A). "
      "Parameters the log cannot determine keep the prior's values and are reported as not identifiable.");
  fit->add_option("log", args->log, "dyno log CSV (docs/actuators.md, \"Dyno log format\")")->required()->check(CLI::ExistingFile);
  fit->add_option("--module", args->module, "module name written into the motor file (U10, U12)")->required();
  fit->add_option("-o,--output", args->output, "motor file to write (format aakd-motor/1)")->required();
  fit->add_option("--prior", args->prior,
                  "motor file with the starting values and the parameters the log cannot identify "
                  "(default: models/robots/actuators/<module>.yaml under the current directory)")
      ->check(CLI::ExistingFile);
  fit->add_option("--plot", args->plot, "write an SVG of measured vs fitted torque and the fitted envelope");
  fit->add_flag("--json", args->json, "print the fitted parameters and standard deviations as JSON on stdout");
  fit->add_option("--threads", args->threads, "solver threads")->capture_default_str()->check(CLI::Range(1, 64));
  const std::map<std::string, CovarianceMethod> covariance_methods = {
      {"normal", CovarianceMethod::kNormalEquations}, {"ceres", CovarianceMethod::kCeresSparseQr}};
  fit->add_option("--covariance", args->covariance,
                  "standard deviations from the normal matrix (normal) or ceres::Covariance's sparse QR (ceres, slower)")
      ->transform(CLI::CheckedTransformer(covariance_methods))
      ->default_str("normal");
  fit->callback([args, &exit_code] {
    const auto start = std::chrono::steady_clock::now();
    const std::string prior_path = args->prior.empty() ? default_prior(args->module) : args->prior;
    if (!std::filesystem::exists(prior_path)) {
      throw InputError("--prior: no prior motor file at '" + prior_path + "'; pass --prior FILE");
    }
    MotorFile prior = load_motor_file(prior_path);
    std::cerr << "fit: reading " << args->log << "\n";
    const DynoLog log = read_dyno_csv(args->log);
    if (!log.ignored_columns.empty()) {
      std::cerr << fmt::format("fit: note: ignoring extra columns: {}\n", fmt::join(log.ignored_columns, ", "));
    }
    FitOptions options;
    options.prior = prior.module;
    options.threads = args->threads;
    options.covariance = args->covariance;
    options.progress = [](const std::string& msg) { std::cerr << msg << "\n"; };
    ActuatorFit result = fit_motor_module(log, options);
    result.motor.module.name = args->module;
    result.motor.fit->log = args->log;
    // Write the plot first: a failure there leaves no motor file claiming a finished fit.
    if (!args->plot.empty()) {
      const size_t stride = std::max<size_t>(1, log.size() / kMaxPlotPoints);
      write_file_atomically(args->plot, render_svg({torque_panel(log, result, stride), envelope_panel(log, result, stride)}));
    }
    write_file_atomically(args->output, format_motor_file(result.motor));
    const FitRecord& rec = *result.motor.fit;
    if (args->json) {
      nlohmann::json j;
      j["module"] = args->module;
      j["log"] = args->log;
      j["samples"] = rec.samples;
      j["residual_rms_Nm"] = rec.residual_rms_Nm;
      j["segment_open_circuit_V"] = result.segment_open_circuit_V;
      for (const auto& name : fitted_parameter_names()) {
        const FittedParameter& p = rec.parameters.at(name);
        j["parameters"][name] = {{"value", p.value}, {"std", p.std_dev}, {"identifiable", p.identifiable}};
        if (!p.note.empty()) j["parameters"][name]["note"] = p.note;
      }
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << fmt::format("{:<24} {:>14} {:>12}  {}\n", "parameter", "value", "std", "");
      for (const auto& name : fitted_parameter_names()) {
        const FittedParameter& p = rec.parameters.at(name);
        std::cout << fmt::format("{:<24} {:>14.6g} {:>12.3g}  {}\n", name, p.value, p.std_dev,
                                 p.identifiable ? "" : "not identifiable: " + p.note);
      }
      std::cout << fmt::format("residual RMS {:.4g} N·m over {} samples\n", rec.residual_rms_Nm, rec.samples);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cerr << fmt::format("fit: wrote {} in {:.2f} s\n", args->output, seconds);
    exit_code.value = 0;
  });
}

}  // namespace aakd::cli
