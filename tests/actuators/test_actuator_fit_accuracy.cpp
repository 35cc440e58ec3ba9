// The accuracy target: on 100k-sample synthetic logs with 1 % noise and 1 % outliers, k_t, R_s and both
// friction terms come back within 1 % of the truth (and the gearbox efficiency too).
#include <gtest/gtest.h>

#include "fit_helpers.hpp"
#include "models/actuator_fit.hpp"

namespace aakd {
namespace {

using test::perturbed;
using test::rel_error;
using test::shipped;

class FitAccuracy : public ::testing::TestWithParam<const char*> {};

TEST_P(FitAccuracy, WithinOnePercentOfTruth) {
  const MotorModule truth = shipped(GetParam());
  DynoSynthOptions so;
  so.samples = 100000;
  so.seed = 7;
  FitOptions fo;
  fo.prior = perturbed(truth);
  const ActuatorFit r = fit_motor_module(synthesize_dyno_log(truth, so), fo);
  const auto& p = r.motor.fit->parameters;
  constexpr double kTarget = 0.01;  // the figure
  EXPECT_LT(rel_error(p.at("torque_constant_NmA").value, truth.motor.torque_constant()), kTarget);
  EXPECT_LT(rel_error(p.at("phase_resistance_ohm").value, truth.motor.phase_resistance_ohm), kTarget);
  EXPECT_LT(rel_error(p.at("coulomb_Nm").value, truth.friction.coulomb_Nm), kTarget);
  EXPECT_LT(rel_error(p.at("viscous_Nms").value, truth.friction.viscous_Nms), kTarget);
  EXPECT_LT(rel_error(p.at("gearbox_efficiency").value, truth.gearbox.efficiency), kTarget);
  EXPECT_LT(rel_error(p.at("battery_resistance_ohm").value, so.battery_resistance_ohm), 0.02);
}

INSTANTIATE_TEST_SUITE_P(Modules, FitAccuracy, ::testing::Values("u10", "u12"));

}  // namespace
}  // namespace aakd
