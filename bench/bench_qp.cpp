// Online QP solvers: the WBIC QP (500 Hz, 2 ms budget, target ≤ 100 µs for the whole tick) and the landing-MPC QP
// (10 Hz, 100 ms budget, target ≤ 1 ms). Reports medians over repetitions; see docs/qp.md for the command and figures.
#include <benchmark/benchmark.h>

#include <Eigen/SparseCholesky>
#include <vector>

#include "optimizer/qp_dense.hpp"
#include "optimizer/qp_mpc.hpp"
#include "tests/qp/landing_mpc_model.hpp"
#include "tests/qp/wbic_shaped_qp.hpp"

namespace aakd {
namespace {

/// WBIC QP, 18 variables / 6 equalities / 24 rows. range(0): spread of the MPC forces in N (10: few rows active,
/// 60: many friction rows active). Cycles through several problems so that branch predictors see variety.
void BM_WbicQp(benchmark::State& state) {
  std::vector<DenseQp> problems;
  for (unsigned seed = 1; seed <= 8; ++seed) problems.push_back(test::wbic_shaped_qp(seed, double(state.range(0))));
  DenseQpSolver solver(18, 6, 24);
  std::size_t i = 0;
  int iterations = 0;
  for (auto _ : state) {
    const DenseQpResult& r = solver.solve(problems[i].view());
    benchmark::DoNotOptimize(r.objective);
    if (!r.solved()) state.SkipWithError("WBIC QP not solved");
    iterations += r.iterations;
    i = (i + 1) % problems.size();
  }
  state.counters["active_set_changes"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_WbicQp)->Arg(10)->Arg(60)->Unit(benchmark::kMicrosecond);

/// Landing MPC, 15 steps × 4 contacts, the whole solve (factorisation or condensing, active set, predicted states).
/// range(0): 0 = Riccati method (default), 1 = condensed + dense solver. range(1) = 1: warm start from the previous
/// solve while the state moves between replanning instants.
void BM_MpcQp(benchmark::State& state) {
  MpcQpProblem problem = test::landing_problem();
  problem.friction_coefficient = 0.3;  // some friction rows active, as when braking a landing
  MpcQpSettings settings;
  settings.method = state.range(0) == 0 ? MpcQpMethod::Riccati : MpcQpMethod::Condensed;
  settings.warm_start = state.range(1) == 1;
  MpcQpSolver solver(problem.dims, settings);
  const Eigen::VectorXd x0 = problem.x0;
  int k = 0, iterations = 0;
  for (auto _ : state) {
    // Alternate between nearby measured states (successive 10 Hz replans).
    problem.x0 = x0;
    problem.x0(test::kVel + 2) += 0.02 * (k % 4);
    const MpcQpSolution& s = solver.solve(problem);
    benchmark::DoNotOptimize(s.cost);
    if (!s.solved()) state.SkipWithError("MPC QP not solved");
    iterations += s.iterations;
    ++k;
  }
  state.counters["active_set_changes"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["variables"] = solver.condensed_qp(problem).H.rows();
  state.counters["rows"] = solver.condensed_qp(problem).C.rows();
}
BENCHMARK(BM_MpcQp)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMicrosecond);

/// The sparse alternative's unavoidable kernel: one numeric LDLᵀ of the banded KKT matrix of the multiple-shooting
/// QP (360 primal variables: 15 × 12 states and 15 × 12 forces; 180 dynamics rows; a diagonal barrier term on the
/// forces as an interior-point method adds each iteration). An interior-point method needs ~10–30 such
/// factorisations plus the solves; compare with BM_MpcQp for the whole active-set solve.
void BM_MpcSparseKktFactorization(benchmark::State& state) {
  const MpcQpProblem p = test::landing_problem();
  const int nx = 12, nu = 12, N = 15;
  const int n_primal = N * (nx + nu), n_dual = N * nx, n = n_primal + n_dual;
  // Order per step [u_k, x_{k+1}, λ_k] keeps the matrix banded.
  auto u_index = [&](int k) { return k * (nx + nu + nx); };
  auto x_index = [&](int k) { return u_index(k) + nu; };  // x_{k+1}
  auto lambda_index = [&](int k) { return u_index(k) + nu + nx; };
  std::vector<Eigen::Triplet<double>> entries;
  constexpr double kBarrier = 1e-2;  // typical mid-solve diagonal Σ = Z/S added to the force block
  constexpr double kRegularization = 1e-9;  // dual regularisation of a quasi-definite LDLᵀ
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < nu; ++i) entries.emplace_back(u_index(k) + i, u_index(k) + i, 2.0 * p.R(i, i) + kBarrier);
    for (int i = 0; i < nx; ++i) {
      for (int j = 0; j < nx; ++j) {
        if (p.Q(i, j) != 0.0) entries.emplace_back(x_index(k) + i, x_index(k) + j, 2.0 * p.Q(i, j));
      }
    }
    // Dynamics row k: −x_{k+1} + A_k x_k + B_k u_k = −d_k (x_0 is data).
    for (int i = 0; i < nx; ++i) {
      const int row = lambda_index(k) + i;
      entries.emplace_back(row, row, -kRegularization);
      auto couple = [&](int col, double v) {
        entries.emplace_back(row, col, v);
        entries.emplace_back(col, row, v);
      };
      couple(x_index(k) + i, -1.0);
      for (int j = 0; j < nu; ++j) {
        if (p.B[k](i, j) != 0.0) couple(u_index(k) + j, p.B[k](i, j));
      }
      if (k > 0) {
        for (int j = 0; j < nx; ++j) {
          if (p.A[k](i, j) != 0.0) couple(x_index(k - 1) + j, p.A[k](i, j));
        }
      }
    }
  }
  Eigen::SparseMatrix<double> kkt(n, n);
  kkt.setFromTriplets(entries.begin(), entries.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>> ldlt;
  ldlt.analyzePattern(kkt);
  for (auto _ : state) {
    ldlt.factorize(kkt);
    benchmark::DoNotOptimize(ldlt.info());
  }
  if (ldlt.info() != Eigen::Success) state.SkipWithError("KKT factorisation failed");
  state.counters["kkt_size"] = n;
  state.counters["nonzeros"] = static_cast<double>(kkt.nonZeros());
}
BENCHMARK(BM_MpcSparseKktFactorization)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace aakd
