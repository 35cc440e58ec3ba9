// Ipopt through the NLP layer on a chained problem shaped like the planner's (one knot constraint, per-quantity
// variable sets, a quadratic cost): the pendulum swing-up of tests/optimizer/test_problems.hpp.
//   bench_optimizer --benchmark_filter=Solve      full solves, exact Hessian vs limited-memory
//   bench_optimizer --benchmark_filter=Evaluate   the layer's own cost per Ipopt callback
// Counters: ipopt_iterations, ms_per_iteration (solve wall time / iterations), cpu_ms_per_iteration (process CPU
// time / iterations: Ipopt and MUMPS run on one thread, so this is the figure that survives a loaded machine),
// variables, solved (1/0).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>

#include "optimizer/ipopt_solver.hpp"
#include "tests/optimizer/test_problems.hpp"

namespace aakd {
namespace {

constexpr double kDuration_s = 4.0;
constexpr double kMaxTorque = 5.0;  // below g·m·l: the pendulum has to swing up, a nonconvex problem
constexpr int kLimitedMemoryMaxIterations = 3000;

void solve(benchmark::State& state, HessianMode mode) {
  const int knots = static_cast<int>(state.range(0));
  IpoptOptions options;
  options.hessian = mode;
  options.max_iterations = kLimitedMemoryMaxIterations;
  SolveResult result;
  double cpu_s = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Problem problem;
    test::add_pendulum_swing_up(problem, knots, kDuration_s, kMaxTorque);
    state.ResumeTiming();
    const std::clock_t cpu_start = std::clock();
    result = solve_with_ipopt(problem, options);
    cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  }
  state.counters["variables"] = 3.0 * knots - 1;
  state.counters["ipopt_iterations"] = result.iterations;
  state.counters["ms_per_iteration"] = 1e3 * result.wall_time_s / std::max(1, result.iterations);
  state.counters["cpu_ms_per_iteration"] = 1e3 * cpu_s / std::max(1, result.iterations);
  state.counters["solved"] = result.succeeded() ? 1 : 0;
  state.counters["objective"] = result.objective;
  state.SetLabel(std::string(to_string(result.status)));
}

void BM_SolveExactHessian(benchmark::State& state) { solve(state, HessianMode::kExact); }
void BM_SolveLimitedMemory(benchmark::State& state) { solve(state, HessianMode::kLimitedMemory); }

// 334 knots ≈ 1k variables, 3334 knots ≈ 10k variables.
BENCHMARK(BM_SolveExactHessian)->Arg(334)->Arg(3334)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_SolveLimitedMemory)->Arg(334)->Arg(3334)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_EvaluateJacobian(benchmark::State& state) {
  Problem problem;
  test::add_pendulum_swing_up(problem, static_cast<int>(state.range(0)), kDuration_s, kMaxTorque);
  const Eigen::VectorXd x = problem.initial_point();
  Eigen::VectorXd values(static_cast<Eigen::Index>(problem.jacobian_rows().size()));
  for (auto _ : state) {
    problem.jacobian_values(x.data(), values);
    benchmark::DoNotOptimize(values.data());
  }
  state.counters["nonzeros"] = static_cast<double>(values.size());
}
BENCHMARK(BM_EvaluateJacobian)->Arg(3334)->Unit(benchmark::kMicrosecond);

void BM_EvaluateHessian(benchmark::State& state) {
  Problem problem;
  test::add_pendulum_swing_up(problem, static_cast<int>(state.range(0)), kDuration_s, kMaxTorque);
  const Eigen::VectorXd x = problem.initial_point();
  const Eigen::VectorXd multipliers = Eigen::VectorXd::Ones(problem.num_constraints());
  Eigen::VectorXd values(static_cast<Eigen::Index>(problem.hessian_rows().size()));
  for (auto _ : state) {
    problem.hessian_values(x.data(), 1.0, multipliers.data(), values);
    benchmark::DoNotOptimize(values.data());
  }
  state.counters["nonzeros"] = static_cast<double>(values.size());
}
BENCHMARK(BM_EvaluateHessian)->Arg(3334)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace aakd

BENCHMARK_MAIN();
