// The Ceres fit on small synthetic logs: recovers the truth, reports honest uncertainties, and says what the log
// cannot determine instead of inventing it. (The 1 %-on-100k-samples target: test_actuator_fit_accuracy.)
#include <gtest/gtest.h>

#include <cmath>

#include "fit_helpers.hpp"
#include "models/actuator_fit.hpp"
#include "models/error.hpp"

namespace aakd {
namespace {

using test::perturbed;
using test::rel_error;
using test::shipped;

ActuatorFit fit(const DynoLog& log, const MotorModule& prior) {
  FitOptions o;
  o.prior = prior;
  return fit_motor_module(log, o);
}

TEST(ActuatorFit, RecoversU10FromANoisyLogWithOutliers) {
  const MotorModule truth = shipped("u10");
  DynoSynthOptions so;
  so.samples = 12000;
  const DynoLog log = synthesize_dyno_log(truth, so);
  const ActuatorFit r = fit(log, perturbed(truth));
  const auto& p = r.motor.fit->parameters;
  // 12k samples with 1 % full-scale noise: k_t and η are determined to ~0.1 %, R_s to ~0.5 %; 2 % leaves margin.
  EXPECT_LT(rel_error(p.at("torque_constant_NmA").value, truth.motor.torque_constant()), 0.01);
  EXPECT_LT(rel_error(p.at("phase_resistance_ohm").value, truth.motor.phase_resistance_ohm), 0.02);
  EXPECT_LT(rel_error(p.at("gearbox_efficiency").value, truth.gearbox.efficiency), 0.01);
  // Friction is small against 1 % of 34 N·m noise; 12k samples give it to ~5 %.
  EXPECT_LT(rel_error(p.at("coulomb_Nm").value, truth.friction.coulomb_Nm), 0.15);
  EXPECT_LT(rel_error(p.at("viscous_Nms").value, truth.friction.viscous_Nms), 0.15);
  EXPECT_TRUE(p.at("saturation_torque_Nm").identifiable);
  EXPECT_LT(rel_error(p.at("saturation_torque_Nm").value, truth.motor.saturation_torque_Nm), 0.05);
  // The reported σ is consistent with the actual error (within 5σ), and not absurdly small or large.
  for (const char* name : {"torque_constant_NmA", "phase_resistance_ohm", "coulomb_Nm"}) {
    const FittedParameter& f = p.at(name);
    EXPECT_GT(f.std_dev, 0) << name;
    EXPECT_LT(f.std_dev, 0.1 * std::abs(f.value)) << name;
  }
  EXPECT_LT(std::abs(p.at("torque_constant_NmA").value - truth.motor.torque_constant()),
            5 * p.at("torque_constant_NmA").std_dev + 1e-4 * truth.motor.torque_constant());
  // Residual RMS ≈ the torque noise (0.01 × 38.5 N·m) combined with the current noise through the gearbox
  // (η·N·k_t × 0.01 × I_max = 0.42 N·m), outliers excluded: √(0.385² + 0.418²) = 0.57 N·m.
  EXPECT_NEAR(r.residual_rms_Nm, std::hypot(0.01 * 38.5, 0.95 * 6 * 0.1575 * 0.01 * 46.68), 0.05);
  // Outliers found: about 1 % of the samples.
  long outliers = 0;
  for (bool o : r.outlier) outliers += o;
  EXPECT_NEAR(static_cast<double>(outliers) / log.size(), 0.01, 0.005);
  // Inductances never come from this data.
  EXPECT_FALSE(p.at("d_inductance_H").identifiable);
  EXPECT_FALSE(p.at("q_inductance_H").identifiable);
  EXPECT_EQ(r.motor.module.motor.q_inductance_H, perturbed(truth).motor.q_inductance_H);
  // Battery: R_b and one open-circuit voltage per experiment (current sweep at 60 V, sweeps at 40/50/60 V).
  EXPECT_TRUE(p.at("battery_resistance_ohm").identifiable);
  EXPECT_LT(rel_error(p.at("battery_resistance_ohm").value, so.battery_resistance_ohm), 0.05);
  ASSERT_EQ(r.segment_open_circuit_V.size(), 4u);
  EXPECT_NEAR(r.segment_open_circuit_V[1], 40, 0.2);
}

TEST(ActuatorFit, ReportsWhatTheLogCannotDetermine) {
  const MotorModule truth = shipped("u10");
  DynoSynthOptions so;
  so.samples = 6000;
  DynoLog log = synthesize_dyno_log(truth, so);
  // Without bus current: no R_s, no R_b — both keep the prior and say why.
  DynoLog no_power = log;
  no_power.bus_A.clear();
  const MotorModule prior = perturbed(truth);
  ActuatorFit r = fit(no_power, prior);
  EXPECT_FALSE(r.motor.fit->parameters.at("phase_resistance_ohm").identifiable);
  EXPECT_NE(r.motor.fit->parameters.at("phase_resistance_ohm").note.find("bus_A"), std::string::npos);
  EXPECT_EQ(r.motor.module.motor.phase_resistance_ohm, prior.motor.phase_resistance_ohm);
  EXPECT_FALSE(r.motor.fit->parameters.at("battery_resistance_ohm").identifiable);
  EXPECT_LT(rel_error(r.motor.fit->parameters.at("torque_constant_NmA").value, truth.motor.torque_constant()), 0.01);

  // Only motoring samples: η cannot be told from k_t.
  DynoLog motoring;
  for (size_t k = 0; k < log.size(); ++k) {
    if (log.iq_A[k] * log.speed_rad_s[k] < 0) continue;
    motoring.time_s.push_back(log.time_s[k]);
    motoring.iq_A.push_back(log.iq_A[k]);
    motoring.speed_rad_s.push_back(log.speed_rad_s[k]);
    motoring.torque_Nm.push_back(log.torque_Nm[k]);
    motoring.bus_V.push_back(log.bus_V[k]);
  }
  r = fit(motoring, prior);
  EXPECT_FALSE(r.motor.fit->parameters.at("gearbox_efficiency").identifiable);
  EXPECT_EQ(r.motor.module.gearbox.efficiency, prior.gearbox.efficiency);

  // A motor without saturation: the fit does not invent one.
  MotorModule linear = truth;
  linear.motor.saturation_torque_Nm = INFINITY;
  MotorModule linear_prior = prior;
  linear_prior.motor.saturation_torque_Nm = INFINITY;
  r = fit(synthesize_dyno_log(linear, so), linear_prior);
  EXPECT_FALSE(r.motor.fit->parameters.at("saturation_torque_Nm").identifiable);
  EXPECT_TRUE(std::isinf(r.motor.module.motor.saturation_torque_Nm));
  EXPECT_LT(rel_error(r.motor.fit->parameters.at("torque_constant_NmA").value, truth.motor.torque_constant()), 0.01);
}

TEST(ActuatorFit, NormalEquationCovarianceMatchesCeresCovariance) {
  const MotorModule truth = shipped("u10");
  DynoSynthOptions so;
  so.samples = 20000;
  const DynoLog log = synthesize_dyno_log(truth, so);
  FitOptions o;
  o.prior = perturbed(truth);
  const ActuatorFit fast = fit_motor_module(log, o);
  o.covariance = CovarianceMethod::kCeresSparseQr;
  const ActuatorFit reference = fit_motor_module(log, o);
  for (const std::string& name : fitted_parameter_names()) {
    const FittedParameter& a = fast.motor.fit->parameters.at(name);
    const FittedParameter& b = reference.motor.fit->parameters.at(name);
    EXPECT_EQ(a.identifiable, b.identifiable) << name;
    EXPECT_DOUBLE_EQ(a.value, b.value) << name;
    // Same estimate through two factorisations: agreement to rounding of an 11 × 11 system, far below 1e-6.
    EXPECT_NEAR(a.std_dev, b.std_dev, 1e-6 * b.std_dev) << name;
    if (b.identifiable) {
      EXPECT_GT(b.std_dev, 0) << name;
    }
  }
}

TEST(ActuatorFit, RefusesATinyLog) {
  DynoLog log;
  for (int k = 0; k < 10; ++k) {
    for (auto* c : {&log.time_s, &log.iq_A, &log.speed_rad_s, &log.torque_Nm, &log.bus_V}) c->push_back(k);
  }
  EXPECT_THROW(fit(log, shipped("u10")), InputError);
}

}  // namespace
}  // namespace aakd
