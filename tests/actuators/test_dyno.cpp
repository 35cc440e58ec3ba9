// Dyno CSV reader: every bad input names its line and column; the synthetic log follows the model it came from.
#include <gtest/gtest.h>

#include <cmath>

#include "models/dyno.hpp"
#include "models/error.hpp"
#include "models/motor_file.hpp"

namespace aakd {
namespace {

const std::string kHeader = "time_s,iq_A,speed_rad_s,torque_Nm,bus_V\n";

std::string error_of(const std::string& text) {
  try {
    parse_dyno_csv(text, "log.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_MESSAGE(text, part) EXPECT_NE(error_of(text).find(part), std::string::npos) << error_of(text)

TEST(DynoCsv, ReadsColumnsInAnyOrderAndNotesExtras) {
  const DynoLog log = parse_dyno_csv(
      "bus_V, torque_Nm,time_s,iq_A,speed_rad_s,comment_text,bus_A\n60,1.5,0,2,3,7,4\n59.5,-1e-3,0.001,2.5,3,8,5\n",
      "log.csv");
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log.bus_V[1], 59.5);
  EXPECT_EQ(log.torque_Nm[1], -1e-3);
  EXPECT_EQ(log.bus_A[0], 4);
  EXPECT_FALSE(log.has_id());
  ASSERT_EQ(log.ignored_columns.size(), 1u);
  EXPECT_EQ(log.ignored_columns[0], "comment_text");
}

TEST(DynoCsv, BadInputNamesLineAndColumn) {
  EXPECT_MESSAGE("", "log.csv: empty file");
  EXPECT_MESSAGE("time_s,iq_A,speed_rad_s,bus_V\n0,1,2,60\n", "missing required column 'torque_Nm'");
  EXPECT_MESSAGE(kHeader + "0,1,2,3,60\n0.1,abc,2,3,60\n", "log.csv:3: column 2 'iq_A': expected a number, got 'abc'");
  EXPECT_MESSAGE(kHeader + "0,1,2,nan,60\n", "log.csv:2: column 4 'torque_Nm': expected a finite number");
  EXPECT_MESSAGE(kHeader + "0,1,2,3,60\n1,1,2,3,60\n0.5,1,2,3,60\n", "log.csv:4: column 1 'time_s'");
  EXPECT_MESSAGE(kHeader + "0,1,2,3,60\n1,1,2,3,60\n0.5,1,2,3,60\n", "time goes backwards");
  EXPECT_MESSAGE("time_s,iq_A,speed_rpm,torque_Nm,bus_V\n", "log.csv:1: column 3 'speed_rpm': wrong units");
  EXPECT_MESSAGE("time_s,iq_A,speed_rad_s,torque_Nm,bus_mV\n", "column 5 'bus_mV': wrong units: expected 'bus_V'");
  EXPECT_MESSAGE(kHeader + "0,1,2,3,60000\n", "log.csv:2: column 5 'bus_V': expected a bus voltage in volts");
  EXPECT_MESSAGE(kHeader + "0,1,2,3\n", "log.csv:2: expected 5 cells");
  EXPECT_MESSAGE(kHeader + "0,1,2,3,60,9\n", "log.csv:2: expected 5 cells");
  EXPECT_MESSAGE(kHeader, "no data rows");
  EXPECT_MESSAGE("time_s,iq_A,iq_A,speed_rad_s,torque_Nm,bus_V\n", "duplicate");
}

TEST(DynoCsv, FormatRoundTrips) {
  DynoSynthOptions o;
  o.samples = 500;
  const MotorModule m = load_motor_file(std::string(AAKD_SOURCE_DIR) + "/models/robots/actuators/u10.yaml").module;
  const DynoLog a = synthesize_dyno_log(m, o);
  const DynoLog b = parse_dyno_csv(format_dyno_csv(a), "x.csv");
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_NEAR(a.torque_Nm[k], b.torque_Nm[k], 1e-8 * (1 + std::abs(a.torque_Nm[k])));  // 9 significant figures
    EXPECT_NEAR(a.bus_A[k], b.bus_A[k], 1e-8 * (1 + std::abs(a.bus_A[k])));
  }
}

TEST(DynoSynth, NoiselessLogFollowsTheModelAndStaysInsideTheEnvelope) {
  DynoSynthOptions o;
  o.samples = 4000;
  o.noise_fraction = 0;
  o.outlier_fraction = 0;
  const MotorModule m = load_motor_file(std::string(AAKD_SOURCE_DIR) + "/models/robots/actuators/u10.yaml").module;
  const DynoLog log = synthesize_dyno_log(m, o);
  ASSERT_EQ(static_cast<long>(log.size()), o.samples);
  bool motoring = false, braking = false;
  for (size_t k = 0; k < log.size(); ++k) {
    ASSERT_GE(log.time_s[k], k ? log.time_s[k - 1] : 0);
    EXPECT_NEAR(log.torque_Nm[k], module_output_torque(m, log.iq_A[k], 0, log.speed_rad_s[k]), 1e-9);
    const TorqueInterval t = module_torque_limits(m, log.speed_rad_s[k], log.bus_V[k]);
    EXPECT_LE(log.torque_Nm[k], t.max + 1e-6);
    EXPECT_GE(log.torque_Nm[k], t.min - 1e-6);
    // Bus power balance: V·I equals copper loss + electromagnetic power.
    EXPECT_NEAR(log.bus_V[k] * log.bus_A[k], electrical_power(m.motor, log.iq_A[k], 0, 6 * log.speed_rad_s[k]), 1e-6);
    motoring = motoring || log.torque_Nm[k] * log.speed_rad_s[k] > 100;
    braking = braking || log.torque_Nm[k] * log.speed_rad_s[k] < -100;
  }
  EXPECT_TRUE(motoring && braking);
}

}  // namespace
}  // namespace aakd
