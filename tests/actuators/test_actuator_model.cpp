// The motor + gearbox + battery model against hand calculations, the Cheetah-Software anchors, and its symmetries.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "models/actuator_model.hpp"
#include "models/actuators.hpp"
#include "models/error.hpp"
#include "models/motor_file.hpp"

namespace aakd {
namespace {

const std::filesystem::path kActuatorDir = std::filesystem::path(AAKD_SOURCE_DIR) / "models/robots/actuators";

MotorModule u10() { return load_motor_file(kActuatorDir / "u10.yaml").module; }
MotorModule u12() { return load_motor_file(kActuatorDir / "u12.yaml").module; }

/// The Cheetah-Software ActuatorModel as our parameters: its v = R·i + 2·K_T·ω_m, |v| ≤ V is our exact dq equation
/// with L = 0, p·λ = K_T, R_s = R/2 and a modulation limit of 1/2 (both sides divided by 2).
MotorModule cheetah(double ratio, double kt, double r, double tau_max) {
  MotorModule m;
  m.name = "cheetah";
  m.motor.pole_pairs = 1;
  m.motor.flux_linkage_Wb = kt;
  m.motor.phase_resistance_ohm = r / 2;
  m.motor.max_phase_current_A = tau_max / (1.5 * kt);
  m.motor.modulation_limit = 0.5;
  m.gearbox.ratio = ratio;
  return m;
}

constexpr double kTight = 1e-9;      // closed-form arithmetic, rounding only
constexpr double kAnchor = 1e-5;     // Cheetah anchors are quoted to 6-7 significant figures

TEST(ActuatorModel, ReproducesMiniCheetahAnchors) {
  MotorModule mc = cheetah(6, 0.05, 0.173, 3);
  const EnvelopeOptions off{VoltageModel::kExactDq, false, false};
  EXPECT_NEAR(module_torque_limits(mc, 28.0, 24, off).max, 18, kAnchor);   // full torque held up to 28.47 rad/s
  EXPECT_LT(module_torque_limits(mc, 28.6, 24, off).max, 18 - 0.01);
  EXPECT_NEAR(no_load_speed(mc, 24, off), 40, 1e-6);                        // zero torque at 40 rad/s
  EXPECT_NEAR(module_torque_limits(mc, 35, 24, off).max, 7.803468, kAnchor);
  EXPECT_NEAR(module_torque_limits(mc, 45, 24, off).max, -7.803468, kAnchor);  // beyond no-load: must brake
  mc.friction = {0.2, 0.01};
  EXPECT_NEAR(module_torque_limits(mc, 35, 24).max, 7.253468, kAnchor);
  EXPECT_NEAR(module_torque_limits(mc, -10, 24).max, 18.3, kAnchor);
  EXPECT_NEAR(module_torque_limits(mc, 45, 24).max, -8.453468, kAnchor);
}

TEST(ActuatorModel, ReproducesCheetah3HipAnchor) {
  const MotorModule c3 = cheetah(7.667, 0.266, 0.45, 27.2);
  const EnvelopeOptions off{VoltageModel::kExactDq, false, false};
  EXPECT_NEAR(module_torque_limits(c3, 8.4, 65, off).max, 7.667 * 27.2, 1e-6);  // 208.6 N·m
  EXPECT_LT(module_torque_limits(c3, 8.5, 65, off).max, 7.667 * 27.2 - 0.1);    // ... up to 8.44 rad/s
  EXPECT_NEAR(no_load_speed(c3, 65, off), 15.94, 0.01);
}

TEST(ActuatorModel, U10MatchesHandCalculation) {
  // Values from the closed form in docs/actuators.md evaluated by hand (python, double precision).
  const MotorModule m = u10();
  TorqueInterval t = module_torque_limits(m, 0, 60);
  EXPECT_NEAR(t.max, 33.6016298875405, kTight);  // Table II: 33.6 N·m (current limit + saturation)
  EXPECT_NEAR(t.min, -33.6016298875405, kTight);
  t = module_torque_limits(m, 30, 60);
  EXPECT_NEAR(t.max, 30.09963292367418, kTight);   // voltage-limited motoring
  EXPECT_NEAR(t.min, -38.13172286708089, kTight);  // current-limited braking, back-driven gearbox N·τ/η
  t = module_torque_limits(m, 30, 60, {VoltageModel::kPaperSimplified});
  EXPECT_NEAR(t.max, 32.7016298875405, kTight);
  t = module_torque_limits(m, 30, 48);
  EXPECT_NEAR(t.max, 19.041440849611227, kTight);
  t = module_torque_limits(m, 50, 60);
  EXPECT_NEAR(t.max, 6.025788288043518, kTight);
  EXPECT_NEAR(module_torque_limits(m, 50, 60, {VoltageModel::kPaperSimplified}).max, 22.93088263565307, kTight);
}

TEST(ActuatorModel, TableIIMaximaHold) {
  const EnvelopeOptions no_friction{VoltageModel::kExactDq, false, false};
  // Max speed at 60 V read as the electrical no-load speed (i_q = 0 at the voltage limit, friction excluded).
  EXPECT_NEAR(no_load_speed(u10(), 60, no_friction), 55.0, 1e-3);  // λ rounded to 5 figures in u10.yaml
  EXPECT_NEAR(no_load_speed(u12(), 60, no_friction), 45.0, 1e-3);
  // U12: the gearbox limit binds before the motor (which could give 72 N·m).
  EXPECT_DOUBLE_EQ(module_torque_limits(u12(), 0, 60).max, 68.0);
  MotorModule unlimited = u12();
  unlimited.gearbox.max_torque_Nm = INFINITY;
  EXPECT_NEAR(module_torque_limits(unlimited, 0, 60).max, 72.0, 0.01);
  // U10 saturation: the current-torque slope at 31 N·m output is half the linear slope.
  const MotorParams& p = u10().motor;
  const MotorModule m = u10();
  auto output = [&](double i) { return m.gearbox.efficiency * m.gearbox.ratio * motor_torque(p, i); };
  double lo = 0, hi = p.max_phase_current_A;  // find the current giving 31 N·m
  for (int it = 0; it < 100; ++it) ((output(0.5 * (lo + hi)) < 31 ? lo : hi) = 0.5 * (lo + hi));
  const double h = 1e-4, slope = (output(lo + h) - output(lo - h)) / (2 * h);
  EXPECT_NEAR(slope / (m.gearbox.efficiency * m.gearbox.ratio * p.torque_constant()), 0.5, 0.01);
}

TEST(ActuatorModel, PointSymmetricInSpeedAndTorque) {
  for (const MotorModule& m : {u10(), u12()}) {
    for (VoltageModel vm : {VoltageModel::kExactDq, VoltageModel::kPaperSimplified}) {
      for (bool fw : {false, true}) {
        const EnvelopeOptions o{vm, fw, true};
        for (double w = -70; w <= 70; w += 3.7) {
          const TorqueInterval a = module_torque_limits(m, w, 55, o), b = module_torque_limits(m, -w, 55, o);
          ASSERT_EQ(a.controllable, b.controllable);
          EXPECT_NEAR(a.max, -b.min, 1e-9) << m.name << " w=" << w;
          EXPECT_NEAR(a.min, -b.max, 1e-9) << m.name << " w=" << w;
        }
      }
    }
  }
}

TEST(ActuatorModel, ExactFormSeparatesMotoringFromBraking) {
  // The paper's form is symmetric in i_q at a given speed; the exact one gives braking more room than motoring.
  const MotorModule m = u10();
  const EnvelopeOptions paper{VoltageModel::kPaperSimplified, false, false}, exact{VoltageModel::kExactDq, false, false};
  for (double w = 5; w < 55; w += 5) {
    const TorqueInterval e = module_torque_limits(m, w, 60, exact), p = module_torque_limits(m, w, 60, paper);
    EXPECT_LE(e.max, p.max + 1e-12) << w;   // motoring: the R·i and back-EMF drops add up
    EXPECT_LE(e.min, p.min + 1e-12) << w;   // braking: they cancel, more current fits
  }
}

TEST(ActuatorModel, EnvelopeIsContinuous) {
  // Lipschitz bound on a fine grid: the steepest part (voltage limit) falls by ≈ η·N·k_t·N·p·λ/R per rad/s
  // (≈ 1.6 N·m per rad/s for U10, 3.4 for U12) and steeper beyond no-load; 15 N·m per rad/s bounds it and still
  // catches any jump over 0.015 N·m. Speed 0 is excluded: Coulomb friction
  // and the gearbox's motoring/back-driven switch jump there by design (checked separately).
  for (const MotorModule& m : {u10(), u12()}) {
    for (bool fw : {false, true}) {
      const EnvelopeOptions o{VoltageModel::kExactDq, fw, true};
      const double h = 1e-3, lipschitz = 15.0;
      for (double w = 0.01; w < 60; w += 0.37) {
        const TorqueInterval a = module_torque_limits(m, w, 60, o), b = module_torque_limits(m, w + h, 60, o);
        if (!a.controllable || !b.controllable) continue;
        EXPECT_LT(std::abs(b.max - a.max), lipschitz * h + 1e-9) << m.name << " w=" << w;
        EXPECT_LT(std::abs(b.min - a.min), lipschitz * h + 1e-9) << m.name << " w=" << w;
      }
    }
  }
  // At standstill the jump is exactly 2·f_c (with η = 1).
  MotorModule m = u10();
  m.gearbox.efficiency = 1;
  EXPECT_NEAR(module_torque_limits(m, -1e-9, 60).max - module_torque_limits(m, 1e-9, 60).max,
              2 * m.friction.coulomb_Nm, 1e-6);
}

TEST(ActuatorModel, FieldWeakeningExtendsTheEnvelope) {
  const MotorModule m = u10();
  const EnvelopeOptions fw{VoltageModel::kExactDq, true, true};
  for (double w = 0; w < 54; w += 2) {
    EXPECT_GE(module_torque_limits(m, w, 60, fw).max, module_torque_limits(m, w, 60).max - 1e-9) << w;
  }
  EXPECT_GT(module_torque_limits(m, 50, 60, fw).max, module_torque_limits(m, 50, 60).max + 1);
  EXPECT_GT(no_load_speed(m, 60, fw), no_load_speed(m, 60) + 1);
}

TEST(ActuatorModel, VoltageOfTheOperatingPointMatchesTheLimit) {
  // On the voltage-limited (motoring) edge the drive's stator voltage equals the modulation limit exactly.
  const MotorModule m = u10();
  const double w = 40;
  const CurrentInterval iq = admissible_q_current(m.motor, 0, w * 6, 60, VoltageModel::kExactDq);
  EXPECT_NEAR(stator_voltage(m.motor, iq.hi, 0, w * 6, VoltageModel::kExactDq), m.motor.modulation_limit * 60, 1e-9);
  EXPECT_DOUBLE_EQ(iq.lo, -m.motor.max_phase_current_A);  // braking at this speed is current-limited instead
  EXPECT_LT(stator_voltage(m.motor, iq.lo, 0, w * 6, VoltageModel::kExactDq), m.motor.modulation_limit * 60);
}

TEST(Battery, DroopAtKnownLoads) {
  BatteryParams b{60, 0.1, 3, 0.5};
  BusVoltage v = bus_voltage(b, 1000);
  EXPECT_NEAR(v.voltage_V, 0.5 * (60 + std::sqrt(3600 - 400)), kTight);  // 58.284 V
  EXPECT_EQ(v.state, BusState::kNominal);
  EXPECT_NEAR(v.current_A * v.voltage_V, 1000, 1e-9);  // the power balance it solves
  v = bus_voltage(b, 9000);  // exactly V²/(4R): the maximum-power point sits at 50 %
  EXPECT_NEAR(v.voltage_V, 30, 1e-9);
  EXPECT_EQ(v.state, BusState::kNominal);
  v = bus_voltage(b, 9000.5);
  EXPECT_EQ(v.state, BusState::kPowerUnattainable);
  EXPECT_DOUBLE_EQ(v.voltage_V, 30);
  v = bus_voltage(b, -1000);  // regeneration raises the terminal voltage
  EXPECT_NEAR(v.voltage_V, 0.5 * (60 + std::sqrt(4000)), kTight);
  EXPECT_LT(v.current_A, 0);
  b.min_voltage_fraction = 0.6;
  EXPECT_EQ(bus_voltage(b, 8000).state, BusState::kNominal);  // 40 V > 36 V
  v = bus_voltage(b, 8900);                                   // 33.2 V < 36 V
  EXPECT_EQ(v.state, BusState::kAtMinimum);
  EXPECT_DOUBLE_EQ(v.voltage_V, 36);
}

TEST(Battery, RegenerationIsExplicit) {
  const std::vector<double> qd = {10, -10}, tau = {5, 5};
  // One joint motors 50 W, one brakes 50 W: the bus sees 50/η − 50·η, not the paper's Σq̇τ/η = 0.
  EXPECT_NEAR(bus_power(qd, tau, 0.9), 50 / 0.9 - 50 * 0.9, kTight);
  const std::vector<double> brake_qd = {-10}, brake_tau = {5};
  EXPECT_NEAR(bus_power(brake_qd, brake_tau, 0.9), -45, kTight);
  EXPECT_DOUBLE_EQ(bus_power(brake_qd, brake_tau, 0.9, RegenPolicy::kDissipate), 0);
}

TEST(LinearEnvelope, IsConservativeAndItsErrorIsReported) {
  for (const MotorModule& m : {u10(), u12()}) {
    for (double v : {40.0, 60.0}) {
      auto limits = [&](double w) { return module_torque_limits(m, w, v); };
      const double w_max = no_load_speed(m, v);
      const LinearEnvelope env = fit_linear_envelope(limits, w_max, 201, 4);
      std::printf("%s %.0f V: linear envelope error %.2f N·m of %.1f N·m peak, %zu rows\n", m.name.c_str(), v,
                  env.max_error_Nm, env.rows[0].c, env.rows.size());
      double worst_gap = 0;
      // A grid 7× finer than the fitting grid, offset from it: between-sample behaviour is checked too.
      for (int k = 0; k <= 1400; ++k) {
        const double w = -w_max + 2 * w_max * (k + 0.31) / 1401;
        const TorqueInterval t = limits(w);
        double lin_hi = INFINITY, lin_lo = -INFINITY;
        for (const auto& r : env.rows) {
          if (r.a > 0) lin_hi = std::min(lin_hi, (r.c - r.b * w) / r.a);
          if (r.a < 0) lin_lo = std::max(lin_lo, (r.c - r.b * w) / r.a);
        }
        EXPECT_LE(lin_hi, t.max + 1e-6) << m.name << " V=" << v << " w=" << w;
        EXPECT_GE(lin_lo, t.min - 1e-6) << m.name << " V=" << v << " w=" << w;
        EXPECT_TRUE(satisfies(env, w, 0.5 * (lin_hi + lin_lo), 1e-9));
        worst_gap = std::max(worst_gap, t.max - lin_hi);
      }
      EXPECT_NEAR(env.max_error_Nm, worst_gap, 0.02 * env.rows[0].c);
      // The documented figure (docs/actuators.md): with 4 lines per sign the gap stays below 15 % of the peak.
      EXPECT_LT(env.max_error_Nm, 0.15 * env.rows[0].c) << m.name << " V=" << v;
    }
  }
}

TEST(JointActuatorModel, AppliesBeltRatiosAndBattery) {
  const auto dir = std::filesystem::temp_directory_path() / "aakd_test_actuator_set";
  std::filesystem::create_directories(dir);
  const auto path = dir / "robot.actuators.yaml";
  std::ofstream(path) << "format: aakd-actuators/1\nmodules:\n"
                      << "  U12: {gear_ratio: 6, output_inertia_kgm2: 0.02, mass_kg: 1.174, max_torque_Nm: 68,"
                      << " max_speed_rad_s: 45, motor_file: " << (kActuatorDir / "u12.yaml").string() << "}\n"
                      << "joints:\n  knee: {module: U12, belt_ratio: 2}\n"
                      << "battery: {open_circuit_voltage_V: 60, internal_resistance_ohm: 0.1, capacity_Ah: 3,"
                      << " min_voltage_fraction: 0.5}\n";
  const ActuatorSet set = load_actuator_file(path);
  const JointActuatorModel model(set);
  const size_t knee = model.index_of("knee");
  EXPECT_DOUBLE_EQ(model.torque_limits(knee, 0, 60).max, 136.0);  // Table I: knee 136 N·m
  const TorqueInterval joint = model.torque_limits(knee, 10, 60), module = module_torque_limits(u12(), 20, 60);
  EXPECT_NEAR(joint.max, 2 * module.max, kTight);
  EXPECT_NEAR(model.no_load_speed(knee, 60), no_load_speed(u12(), 60) / 2, 1e-6);  // ≈ 22.5 rad/s (Table I)
  const std::vector<double> qd = {20}, tau = {100};
  EXPECT_NEAR(model.bus_voltage(qd, tau, 0.9).voltage_V, 0.5 * (60 + std::sqrt(3600 - 4 * 2000 / 0.9 * 0.1)), kTight);
  EXPECT_THROW(model.index_of("elbow"), InputError);
  // A motor file whose ratio disagrees with the module is refused, naming both files.
  std::ofstream(path) << "format: aakd-actuators/1\nmodules:\n"
                      << "  U12: {gear_ratio: 9, output_inertia_kgm2: 0.02, mass_kg: 1.174, max_torque_Nm: 68,"
                      << " max_speed_rad_s: 45, motor_file: " << (kActuatorDir / "u12.yaml").string() << "}\n"
                      << "joints:\n  knee: {module: U12}\n"
                      << "battery: {open_circuit_voltage_V: 60, internal_resistance_ohm: 0.1, capacity_Ah: 3,"
                      << " min_voltage_fraction: 0.5}\n";
  try {
    load_actuator_file(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("u12.yaml: gearbox.ratio"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(MotorFile, RoundTripsAndRejectsBadFields) {
  MotorFile f = load_motor_file(kActuatorDir / "u10.yaml");
  f.fit = FitRecord{"log.csv", 10, 0.3, {{"coulomb_Nm", {0.3, 0.001, true, ""}}, {"d_inductance_H", {5e-5, 0, false, "needs phase voltages"}}}};
  const MotorFile g = parse_motor_file(format_motor_file(f), "roundtrip.yaml");
  EXPECT_EQ(g.module.motor.flux_linkage_Wb, f.module.motor.flux_linkage_Wb);
  EXPECT_EQ(g.module.motor.saturation_torque_Nm, f.module.motor.saturation_torque_Nm);
  EXPECT_EQ(g.module.friction.viscous_Nms, f.module.friction.viscous_Nms);
  ASSERT_TRUE(g.fit);
  EXPECT_FALSE(g.fit->parameters.at("d_inductance_H").identifiable);
  EXPECT_EQ(g.fit->parameters.at("coulomb_Nm").std_dev, 0.001);
  std::string text = format_motor_file(f);
  text.replace(text.find("efficiency: 0.95"), 16, "efficiency: 1.5");
  try {
    parse_motor_file(text, "bad.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("gearbox.efficiency"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace aakd
