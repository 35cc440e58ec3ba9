// The accuracy target: on 100k-sample synthetic logs with 1 % noise and 1 % outliers, k_t, R_s and both
// friction terms come back within 1 % of the truth (and the gearbox efficiency too).
//
// "1 % noise" read two ways, both tested:
// - 1 % of reading (σ proportional to each sample's value): everything within 1 %;
// - 1 % of full scale (σ = 0.34 N·m on every U10 torque sample, 0.7 N·m on the U12): k_t, R_s and η within 1 %; the
//   friction terms sit near the statistical floor of such a log (σ(f_c) ≈ 1.7 % of f_c by the covariance, which a
//   seed sweep confirms), so there we check that the error agrees with the reported σ (4σ) and that σ is honest.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fit_helpers.hpp"
#include "models/actuator_fit.hpp"

namespace aakd {
namespace {

using test::perturbed;
using test::rel_error;
using test::shipped;

constexpr double kTarget = 0.01;  // the figure
constexpr long kSamples = 100000;

struct Case {
  const char* module;
  NoiseScale noise;
};

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  return std::string(info.param.module) + (info.param.noise == NoiseScale::kReading ? "_reading" : "_full_scale");
}

class FitAccuracy : public ::testing::TestWithParam<Case> {};

TEST_P(FitAccuracy, RecoversTheTruth) {
  const MotorModule truth = shipped(GetParam().module);
  DynoSynthOptions so;
  so.samples = kSamples;
  so.seed = 7;
  so.noise_scale = GetParam().noise;
  FitOptions fo;
  fo.prior = perturbed(truth);
  const ActuatorFit r = fit_motor_module(synthesize_dyno_log(truth, so), fo);
  const auto& p = r.motor.fit->parameters;
  EXPECT_LT(rel_error(p.at("torque_constant_NmA").value, truth.motor.torque_constant()), kTarget);
  EXPECT_LT(rel_error(p.at("phase_resistance_ohm").value, truth.motor.phase_resistance_ohm), kTarget);
  EXPECT_LT(rel_error(p.at("gearbox_efficiency").value, truth.gearbox.efficiency), kTarget);
  const std::pair<const char*, double> friction[] = {{"coulomb_Nm", truth.friction.coulomb_Nm},
                                                     {"viscous_Nms", truth.friction.viscous_Nms}};
  for (const auto& [name, truth_value] : friction) {
    const FittedParameter& f = p.at(name);
    EXPECT_TRUE(f.identifiable) << name;
    if (GetParam().noise == NoiseScale::kReading) {
      EXPECT_LT(rel_error(f.value, truth_value), kTarget) << name;
    } else {
      EXPECT_LT(std::abs(f.value - truth_value), 4 * f.std_dev) << name;
      EXPECT_LT(f.std_dev, 0.03 * truth_value) << name << ": σ grew; the weighting has regressed";
    }
  }
  // R_b is biased low by ~2 % by the bus-current spikes (errors in the regressor); 3 % bounds it.
  EXPECT_LT(rel_error(p.at("battery_resistance_ohm").value, so.battery_resistance_ohm), 0.03);
}

INSTANTIATE_TEST_SUITE_P(Modules, FitAccuracy,
                         ::testing::Values(Case{"u10", NoiseScale::kReading}, Case{"u12", NoiseScale::kReading},
                                           Case{"u10", NoiseScale::kFullScale}, Case{"u12", NoiseScale::kFullScale}),
                         case_name);

}  // namespace
}  // namespace aakd
