// Torque-validation benchmarks.
//   cmake -S . -B build-bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DAAKD_BUILD_BENCH=ON
//   cmake --build build-bench --target bench_validate && build-bench/bench/bench_validate
#include <benchmark/benchmark.h>

#include <cmath>

#include "tests/validate/validate_fixtures.hpp"
#include "validate/torque_validation.hpp"

namespace {

/// Period of the synthetic joint motion (s) and its amplitude as a fraction of each joint's no-load speed and
/// limit: every sample goes through the envelope's voltage-limited branch, none is trivially at rest.
constexpr double kMotionPeriod_s = 0.7;
constexpr double kSpeedFraction = 0.5;
constexpr double kTorqueFraction = 0.4;

struct Setup {
  aakd::Model model = aakd::load_model(aakd::test::kHumanoidUrdf);
  aakd::JointActuatorModel actuators{aakd::load_actuator_file(aakd::default_actuator_file(aakd::test::kHumanoidUrdf))};
};

const Setup& setup() {
  static const Setup s;
  return s;
}

aakd::Trajectory moving(int samples, double dt, aakd::TrajectoryKind kind) {
  const Setup& s = setup();
  aakd::Trajectory traj = aakd::test::standing_plan(s.model, samples, kind);
  const double v0 = s.actuators.battery().open_circuit_voltage_V;
  for (int k = 0; k < samples; ++k) {
    traj.time[k] = k * dt;
    const double phase = 2 * M_PI * traj.time[k] / kMotionPeriod_s;
    for (int j = 0; j < s.model.n_joints; ++j) {
      const size_t a = s.actuators.index_of(s.model.joint_names[j]);
      traj.v(k, aakd::Model::v_index(j)) = kSpeedFraction * s.actuators.no_load_speed(a, v0) * std::sin(phase + j);
      traj.vdot(k, aakd::Model::v_index(j)) = 10 * std::cos(phase + j);
      traj.tau(k, j) = kTorqueFraction * s.actuators.torque_limits(a, 0, v0).max * std::cos(phase + j);
    }
  }
  return traj;
}

void BM_ValidatePlan35Knots(benchmark::State& state) {
  const aakd::Trajectory plan = moving(35, 0.025, aakd::TrajectoryKind::Plan);
  for (auto _ : state) {
    const aakd::TorqueValidation r = aakd::validate_torques(setup().model, setup().actuators, plan);
    benchmark::DoNotOptimize(r.joints.data());
  }
}
BENCHMARK(BM_ValidatePlan35Knots)->Unit(benchmark::kMillisecond);

void BM_ValidateLog5sAt1kHz(benchmark::State& state) {
  const aakd::Trajectory log = moving(5000, 0.001, aakd::TrajectoryKind::Log);
  for (auto _ : state) {
    const aakd::TorqueValidation r = aakd::validate_torques(setup().model, setup().actuators, log);
    benchmark::DoNotOptimize(r.joints.data());
  }
}
BENCHMARK(BM_ValidateLog5sAt1kHz)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
