// Actuator-model benchmarks.
//   cmake -S . -B build-bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DAAKD_BUILD_BENCH=ON
//   cmake --build build-bench --target bench_actuators
//   build-bench/bench/bench_actuators --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "models/actuator_fit.hpp"
#include "models/dyno.hpp"
#include "models/motor_file.hpp"

namespace {

aakd::MotorModule u10() {
  return aakd::load_motor_file(std::string(AAKD_SOURCE_DIR) + "/models/robots/actuators/u10.yaml").module;
}

/// The target: a 100k-sample log (1 % noise, 1 % outliers, bus current logged) fitted in under 1 s.
/// Arguments: solver threads; noise as % of full scale (0) or of reading (1).
void BM_Fit100kSamples(benchmark::State& state) {
  const aakd::MotorModule truth = u10();
  aakd::DynoSynthOptions so;
  so.samples = 100000;
  so.noise_scale = state.range(1) == 0 ? aakd::NoiseScale::kFullScale : aakd::NoiseScale::kReading;
  const aakd::DynoLog log = aakd::synthesize_dyno_log(truth, so);
  aakd::FitOptions fo;
  fo.prior = truth;
  fo.prior.motor.flux_linkage_Wb *= 1.05;  // start away from the truth, as a real prior would
  fo.prior.friction.coulomb_Nm *= 1.3;
  fo.threads = static_cast<int>(state.range(0));
  int iterations = 0;
  for (auto _ : state) {
    const aakd::ActuatorFit fit = aakd::fit_motor_module(log, fo);
    iterations = fit.iterations;
    benchmark::DoNotOptimize(fit.residual_rms_Nm);
  }
  state.counters["solver_iterations"] = iterations;
}
BENCHMARK(BM_Fit100kSamples)
    ->ArgNames({"threads", "noise_of_reading"})
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// One admissible-torque query (exact dq, no field weakening): what the simulator asks per joint per step.
void BM_TorqueLimits(benchmark::State& state) {
  const aakd::MotorModule m = u10();
  double w = 0;
  for (auto _ : state) {
    w = w > 50 ? -50 : w + 0.37;
    benchmark::DoNotOptimize(aakd::module_torque_limits(m, w, 58.0));
  }
}
BENCHMARK(BM_TorqueLimits);

void BM_TorqueLimitsFieldWeakening(benchmark::State& state) {
  const aakd::MotorModule m = u10();
  const aakd::EnvelopeOptions fw{aakd::VoltageModel::kExactDq, true, true};
  double w = 0;
  for (auto _ : state) {
    w = w > 50 ? -50 : w + 0.37;
    benchmark::DoNotOptimize(aakd::module_torque_limits(m, w, 58.0, fw));
  }
}
BENCHMARK(BM_TorqueLimitsFieldWeakening);

}  // namespace

BENCHMARK_MAIN();
