#include "models/actuator_model.hpp"

#include <algorithm>

#include "models/error.hpp"

namespace aakd {

namespace {

/// Field weakening: i_d candidates on [−I_max, 0] scanned before the golden-section refinement.
constexpr int kFieldWeakeningScan = 24;
constexpr int kGoldenIterations = 40;
/// No-load speed search: bracket grows from this guess (rad/s, output side), then bisection to this tolerance.
constexpr double kSpeedGuess_rad_s = 1.0;
constexpr double kSpeedTolerance_rad_s = 1e-9;
constexpr int kBisectionIterations = 200;

/// Coefficients of |v|² − V² as a quadratic A·i_q² + B·i_q + C in i_q, for fixed i_d and ω_e.
struct Quadratic {
  double a, b, c;
};

Quadratic voltage_quadratic(const MotorParams& m, double i_d, double omega_e, double v_max, VoltageModel model) {
  const double R = m.phase_resistance_ohm, Ld = m.d_inductance_H, Lq = m.q_inductance_H, lam = m.flux_linkage_Wb;
  const double a = R * R + omega_e * omega_e * Lq * Lq;
  const double flux_d = lam + Ld * i_d;
  const double c = R * R * i_d * i_d + omega_e * omega_e * flux_d * flux_d - v_max * v_max;
  if (model == VoltageModel::kPaperSimplified) return {a, 0.0, c};
  // v_d = R i_d − ω_e L_q i_q, v_q = R i_q + ω_e flux_d: the cross terms are what the paper drops.
  const double b = 2 * R * omega_e * flux_d - 2 * R * i_d * omega_e * Lq;
  return {a, b, c};
}

/// Torque of one (i_q, i_d) pair at the output, before friction and the gearbox limit.
double gear_torque(const MotorModule& mod, double i_q, double i_d, double omega_out) {
  return gearbox_output_torque(motor_torque(mod.motor, i_q, i_d), omega_out, mod.gearbox.ratio, mod.gearbox.efficiency);
}

/// Extreme gear torque over i_d ∈ [−I_max, 0]; `sign` +1 for the largest, −1 for the smallest.
double extreme_gear_torque(const MotorModule& mod, double omega_out, double bus_voltage, VoltageModel model,
                           double sign, bool* any_feasible) {
  const double omega_m = omega_out * mod.gearbox.ratio;
  auto value = [&](double i_d, bool* ok) {
    const CurrentInterval iq = admissible_q_current(mod.motor, i_d, omega_m, bus_voltage, model);
    if (iq.empty()) {
      *ok = false;
      return -std::numeric_limits<double>::infinity();
    }
    *ok = true;
    return sign * gear_torque(mod, sign > 0 ? iq.hi : iq.lo, i_d, omega_out);
  };
  const double i_max = mod.motor.max_phase_current_A;
  double best = -std::numeric_limits<double>::infinity(), best_id = 0;
  *any_feasible = false;
  for (int k = 0; k <= kFieldWeakeningScan; ++k) {
    const double i_d = -i_max * k / kFieldWeakeningScan;
    bool ok = false;
    const double v = value(i_d, &ok);
    if (ok && v > best) { best = v; best_id = i_d; }
    *any_feasible = *any_feasible || ok;
  }
  if (!*any_feasible) return 0;
  // Golden-section refinement in the bracket around the best scanned point.
  const double step = i_max / kFieldWeakeningScan;
  double lo = std::max(-i_max, best_id - step), hi = std::min(0.0, best_id + step);
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  for (int it = 0; it < kGoldenIterations; ++it) {
    const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    bool ok1 = false, ok2 = false;
    const double v1 = value(x1, &ok1), v2 = value(x2, &ok2);
    if (v1 > best) { best = v1; best_id = x1; }
    if (v2 > best) { best = v2; best_id = x2; }
    if (v1 >= v2) hi = x2; else lo = x1;
  }
  return sign * best;
}

}  // namespace

double motor_torque(const MotorParams& m, double i_q, double i_d) {
  const double tau_linear = 1.5 * m.pole_pairs * (m.flux_linkage_Wb + (m.d_inductance_H - m.q_inductance_H) * i_d) * i_q;
  return saturate_torque(tau_linear, m.saturation_torque_Nm, m.saturation_sharpness);
}

double module_output_torque(const MotorModule& module, double i_q, double i_d, double omega_out) {
  const double g = std::clamp(gear_torque(module, i_q, i_d, omega_out), -module.gearbox.max_torque_Nm,
                              module.gearbox.max_torque_Nm);
  return g - friction_torque(omega_out, module.friction.coulomb_Nm, module.friction.viscous_Nms);
}

double stator_voltage(const MotorParams& m, double i_q, double i_d, double omega_motor, VoltageModel model) {
  const double we = m.pole_pairs * omega_motor;
  const double R = m.phase_resistance_ohm;
  const double flux_d = m.flux_linkage_Wb + m.d_inductance_H * i_d;
  if (model == VoltageModel::kPaperSimplified) {
    const double lq = m.q_inductance_H * i_q;
    return std::sqrt(R * R * (i_q * i_q + i_d * i_d) + we * we * (lq * lq + flux_d * flux_d));
  }
  const double v_d = R * i_d - we * m.q_inductance_H * i_q;
  const double v_q = R * i_q + we * flux_d;
  return std::hypot(v_d, v_q);
}

double electrical_power(const MotorParams& m, double i_q, double i_d, double omega_motor) {
  // 3/2 (v_d i_d + v_q i_q): copper loss plus ω_m·τ_em. Saturation lowers τ_em and the back-EMF alike.
  return 1.5 * m.phase_resistance_ohm * (i_q * i_q + i_d * i_d) + omega_motor * motor_torque(m, i_q, i_d);
}

CurrentInterval admissible_q_current(const MotorParams& m, double i_d, double omega_motor, double bus_voltage,
                                     VoltageModel model) {
  const double i_max = m.max_phase_current_A;
  if (std::abs(i_d) > i_max || bus_voltage <= 0) return {1, 0};
  const double iq_max = std::sqrt(i_max * i_max - i_d * i_d);
  const double v_max = m.modulation_limit * bus_voltage;
  const Quadratic q = voltage_quadratic(m, i_d, m.pole_pairs * omega_motor, v_max, model);
  double lo = -iq_max, hi = iq_max;
  if (q.a > 0) {
    const double disc = q.b * q.b - 4 * q.a * q.c;
    if (disc < 0) return {1, 0};
    const double root = std::sqrt(disc);
    lo = std::max(lo, (-q.b - root) / (2 * q.a));
    hi = std::min(hi, (-q.b + root) / (2 * q.a));
  } else if (q.c > 0) {  // R = 0 and ω = 0 cannot happen for a real motor; no current ellipse at all
    return {1, 0};
  }
  return {lo, hi};
}

TorqueInterval module_torque_limits(const MotorModule& module, double omega_out, double bus_voltage,
                                    const EnvelopeOptions& options) {
  TorqueInterval out;
  const double omega_m = omega_out * module.gearbox.ratio;
  double lo = 0, hi = 0;
  if (options.field_weakening) {
    bool ok_hi = false, ok_lo = false;
    hi = extreme_gear_torque(module, omega_out, bus_voltage, options.voltage_model, +1, &ok_hi);
    lo = extreme_gear_torque(module, omega_out, bus_voltage, options.voltage_model, -1, &ok_lo);
    out.controllable = ok_hi && ok_lo;
  } else {
    const CurrentInterval iq = admissible_q_current(module.motor, 0, omega_m, bus_voltage, options.voltage_model);
    out.controllable = !iq.empty();
    if (out.controllable) {
      lo = gear_torque(module, iq.lo, 0, omega_out);
      hi = gear_torque(module, iq.hi, 0, omega_out);
    }
  }
  const double limit = module.gearbox.max_torque_Nm;
  const double friction =
      options.friction ? friction_torque(omega_out, module.friction.coulomb_Nm, module.friction.viscous_Nms) : 0.0;
  out.min = std::clamp(lo, -limit, limit) - friction;
  out.max = std::clamp(hi, -limit, limit) - friction;
  return out;
}

double no_load_speed(const MotorModule& module, double bus_voltage, const EnvelopeOptions& options) {
  auto max_at = [&](double w) {
    const TorqueInterval t = module_torque_limits(module, w, bus_voltage, options);
    return t.controllable ? t.max : -1.0;  // beyond control counts as "no positive torque"
  };
  AAKD_DEMAND(max_at(0) > 0, "module '" + module.name + "' has no positive stall torque at this bus voltage");
  double lo = 0, hi = kSpeedGuess_rad_s;
  while (max_at(hi) > 0) {
    lo = hi;
    hi *= 2;
    AAKD_DEMAND(hi < 1e9, "no-load speed search diverged for module '" + module.name + "'");
  }
  for (int it = 0; it < kBisectionIterations && hi - lo > kSpeedTolerance_rad_s; ++it) {
    const double mid = 0.5 * (lo + hi);
    (max_at(mid) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

SampledEnvelope sample_envelope(const MotorModule& module, double bus_voltage, std::span<const double> speeds,
                                const EnvelopeOptions& options) {
  SampledEnvelope env;
  for (double w : speeds) {
    const TorqueInterval t = module_torque_limits(module, w, bus_voltage, options);
    if (!t.controllable) continue;
    env.speed.push_back(w);
    env.min_torque.push_back(t.min);
    env.max_torque.push_back(t.max);
  }
  return env;
}

bool satisfies(const LinearEnvelope& envelope, double qd, double tau, double slack) {
  for (const auto& r : envelope.rows) {
    if (r.a * tau + r.b * qd > r.c + slack) return false;
  }
  return true;
}

double bus_power(std::span<const double> joint_speeds, std::span<const double> joint_torques, double efficiency,
                 RegenPolicy regen) {
  AAKD_DEMAND(joint_speeds.size() == joint_torques.size(), "bus_power: speeds and torques differ in length");
  AAKD_DEMAND(efficiency > 0 && efficiency <= 1, "bus_power: efficiency must be in (0, 1]");
  double total = 0;
  for (size_t i = 0; i < joint_speeds.size(); ++i) {
    const double mechanical = joint_speeds[i] * joint_torques[i];
    total += mechanical >= 0 ? mechanical / efficiency : mechanical * efficiency;
  }
  return regen == RegenPolicy::kDissipate ? std::max(total, 0.0) : total;
}

BusVoltage bus_voltage(const BatteryParams& b, double power_W) {
  const double v0 = b.open_circuit_voltage_V, r = b.internal_resistance_ohm;
  const double floor = b.min_voltage_fraction * v0;
  BusVoltage out;
  if (r <= 0) {
    out.voltage_V = v0;
    out.current_A = power_W / v0;
    return out;
  }
  const double disc = v0 * v0 - 4 * power_W * r;
  if (disc < 0) {
    out.voltage_V = floor;
    out.state = BusState::kPowerUnattainable;
  } else {
    out.voltage_V = 0.5 * (v0 + std::sqrt(disc));
    if (out.voltage_V < floor) {
      out.voltage_V = floor;
      out.state = BusState::kAtMinimum;
    }
  }
  out.current_A = (v0 - out.voltage_V) / r;
  return out;
}

const char* to_string(BusState state) {
  switch (state) {
    case BusState::kNominal: return "nominal";
    case BusState::kAtMinimum: return "at-minimum";
    case BusState::kPowerUnattainable: return "power-unattainable";
  }
  return "?";
}

}  // namespace aakd
