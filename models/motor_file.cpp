#include "models/motor_file.hpp"

#include <fmt/format.h>

#include <cmath>

#include "models/error.hpp"
#include "models/io.hpp"
#include "models/yaml.hpp"

namespace aakd {

namespace {

constexpr const char* kMotorFormat = "aakd-motor/1";

double positive(YamlMap& m, const std::string& key) {
  const double v = m.require<double>(key);
  if (!(v > 0) || !std::isfinite(v)) throw InputError(m.where(key) + fmt::format("expected a positive number, got {}", v));
  return v;
}

double optional_positive(YamlMap& m, const std::string& key, double fallback) {
  if (!m.has(key)) return fallback;
  return positive(m, key);
}

double non_negative(YamlMap& m, const std::string& key) {
  const double v = m.require<double>(key);
  if (!(v >= 0) || !std::isfinite(v)) throw InputError(m.where(key) + fmt::format("expected a number >= 0, got {}", v));
  return v;
}

MotorParams parse_motor(YamlMap m) {
  MotorParams p;
  p.pole_pairs = m.require<int>("pole_pairs");
  if (p.pole_pairs < 1) throw InputError(m.where("pole_pairs") + fmt::format("expected >= 1, got {}", p.pole_pairs));
  p.flux_linkage_Wb = positive(m, "flux_linkage_Wb");
  p.phase_resistance_ohm = positive(m, "phase_resistance_ohm");
  p.d_inductance_H = non_negative(m, "d_inductance_H");
  p.q_inductance_H = non_negative(m, "q_inductance_H");
  p.saturation_torque_Nm = optional_positive(m, "saturation_torque_Nm", p.saturation_torque_Nm);
  p.saturation_sharpness = optional_positive(m, "saturation_sharpness", p.saturation_sharpness);
  p.max_phase_current_A = positive(m, "max_phase_current_A");
  p.modulation_limit = optional_positive(m, "modulation_limit", p.modulation_limit);
  if (p.modulation_limit > 1) {
    throw InputError(m.where("modulation_limit") + fmt::format("expected <= 1 (volts per bus volt), got {}", p.modulation_limit));
  }
  m.finish();
  return p;
}

GearboxParams parse_gearbox(YamlMap m) {
  GearboxParams g;
  g.ratio = positive(m, "ratio");
  g.efficiency = positive(m, "efficiency");
  if (g.efficiency > 1) throw InputError(m.where("efficiency") + fmt::format("expected a fraction in (0, 1], got {}", g.efficiency));
  g.max_torque_Nm = optional_positive(m, "max_torque_Nm", g.max_torque_Nm);
  m.finish();
  return g;
}

FitRecord parse_fit(YamlMap m) {
  FitRecord r;
  r.log = m.get<std::string>("log", "");
  r.samples = m.get<long>("samples", 0);
  r.residual_rms_Nm = m.get<double>("residual_rms_Nm", 0.0);
  YamlMap params = m.map("parameters");
  for (const std::string& name : params.keys()) {
    YamlMap p = params.map(name);
    FittedParameter f;
    f.value = p.require<double>("value");
    f.std_dev = p.get<double>("std", 0.0);
    f.identifiable = p.get<bool>("identifiable", true);
    f.note = p.get<std::string>("note", "");
    p.finish();
    r.parameters[name] = f;
  }
  params.finish();
  m.finish();
  return r;
}

MotorFile parse_root(const YamlFile& file) {
  YamlMap root(file.root, file.path, "");
  const std::string format = root.require<std::string>("format");
  if (format != kMotorFormat) {
    throw InputError(root.where("format") + "expected '" + kMotorFormat + "', got '" + format + "'");
  }
  MotorFile out;
  out.module.name = root.require<std::string>("module");
  out.module.motor = parse_motor(root.map("motor"));
  out.module.gearbox = parse_gearbox(root.map("gearbox"));
  YamlMap friction = root.map("friction");
  out.module.friction.coulomb_Nm = non_negative(friction, "coulomb_Nm");
  out.module.friction.viscous_Nms = non_negative(friction, "viscous_Nms");
  friction.finish();
  if (root.has("fit")) out.fit = parse_fit(root.map("fit"));
  root.finish();
  return out;
}

/// Shortest text that reads back to the same double.
std::string num(double v) { return fmt::format("{}", v); }

}  // namespace

MotorFile load_motor_file(const std::filesystem::path& path) { return parse_root(load_yaml_file(path)); }

MotorFile parse_motor_file(const std::string& text, const std::string& name) {
  return parse_root(parse_yaml_text(text, name));
}

std::string format_motor_file(const MotorFile& file) {
  const MotorModule& m = file.module;
  std::string s = fmt::format("format: {}\nmodule: {}\n", kMotorFormat, m.name);
  s += "motor:\n";
  s += fmt::format("  pole_pairs: {}\n", m.motor.pole_pairs);
  s += fmt::format("  flux_linkage_Wb: {}\n", num(m.motor.flux_linkage_Wb));
  s += fmt::format("  phase_resistance_ohm: {}\n", num(m.motor.phase_resistance_ohm));
  s += fmt::format("  d_inductance_H: {}\n", num(m.motor.d_inductance_H));
  s += fmt::format("  q_inductance_H: {}\n", num(m.motor.q_inductance_H));
  if (std::isfinite(m.motor.saturation_torque_Nm)) {
    s += fmt::format("  saturation_torque_Nm: {}\n", num(m.motor.saturation_torque_Nm));
  }
  s += fmt::format("  saturation_sharpness: {}\n", num(m.motor.saturation_sharpness));
  s += fmt::format("  max_phase_current_A: {}\n", num(m.motor.max_phase_current_A));
  s += fmt::format("  modulation_limit: {}\n", num(m.motor.modulation_limit));
  s += "gearbox:\n";
  s += fmt::format("  ratio: {}\n  efficiency: {}\n", num(m.gearbox.ratio), num(m.gearbox.efficiency));
  if (std::isfinite(m.gearbox.max_torque_Nm)) s += fmt::format("  max_torque_Nm: {}\n", num(m.gearbox.max_torque_Nm));
  s += fmt::format("friction:\n  coulomb_Nm: {}\n  viscous_Nms: {}\n", num(m.friction.coulomb_Nm),
                   num(m.friction.viscous_Nms));
  if (file.fit) {
    const FitRecord& r = *file.fit;
    s += fmt::format("fit:\n  log: \"{}\"\n  samples: {}\n  residual_rms_Nm: {}\n  parameters:\n", r.log, r.samples,
                     num(r.residual_rms_Nm));
    for (const auto& [name, p] : r.parameters) {
      s += fmt::format("    {}: {{value: {}, std: {}, identifiable: {}", name, num(p.value), num(p.std_dev),
                       p.identifiable ? "true" : "false");
      if (!p.note.empty()) s += fmt::format(", note: \"{}\"", p.note);
      s += "}\n";
    }
  }
  return s;
}

}  // namespace aakd
