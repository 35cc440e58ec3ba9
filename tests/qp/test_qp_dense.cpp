// Dense QP solver against Ipopt on random and degenerate QPs, with KKT checks of every returned solution.
#include <gtest/gtest.h>

#include <random>

#include "models/error.hpp"
#include "optimizer/qp_dense.hpp"
#include "tests/qp/ipopt_qp_oracle.hpp"
#include "tests/qp/qp_checks.hpp"
#include "tests/qp/wbic_shaped_qp.hpp"

namespace aakd {
namespace {

using test::kkt_residual;
using test::solve_with_ipopt;

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Our KKT residuals are relative (see kkt_residual); the dual active set method ends at a vertex of the active set
/// solved by orthogonal updates, so round-off of ~1e-13 times the condition number is expected: 1e-8 leaves margin
/// for condition numbers up to ~1e5 (the random H below have λ_min ≥ 0.1, λ_max ~ 10²).
constexpr double kKktTolerance = 1e-8;
/// Ipopt runs with tol 1e-12 and no bound relaxation; an interior point stops at barrier μ ~ 1e-12, which moves the
/// solution by ~√μ-ish amounts near degenerate vertices. 1e-5 (relative) separates "same solution" from any wrong
/// active set, which moves x by O(1) on these problems.
constexpr double kIpoptAgreement = 1e-5;

/// Random strictly convex QP with a known feasible point (so it is feasible) and a mix of one- and two-sided rows.
DenseQp random_qp(std::mt19937& rng, int n, int m_eq, int m_in) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  auto gaussian = [&](Eigen::Index r, Eigen::Index c) {
    Eigen::MatrixXd M(r, c);
    for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = normal(rng);
    return M;
  };
  DenseQp qp(n, m_eq, m_in);
  const Eigen::MatrixXd M = gaussian(n, n);
  qp.H = M * M.transpose() / n + 0.1 * Eigen::MatrixXd::Identity(n, n);
  qp.g = 5.0 * gaussian(n, 1);
  const Eigen::VectorXd x_feasible = gaussian(n, 1);
  qp.A_eq = gaussian(m_eq, n);
  qp.b_eq = qp.A_eq * x_feasible;
  qp.C = gaussian(m_in, n);
  const Eigen::VectorXd cx = qp.C * x_feasible;
  for (int i = 0; i < m_in; ++i) {
    const double kind = uniform(rng);
    if (kind < 0.4 || kind >= 0.8) qp.l(i) = cx(i) - uniform(rng);
    if (kind >= 0.4) qp.u(i) = cx(i) + uniform(rng);
  }
  return qp;
}

void expect_matches_ipopt(const DenseQp& qp, const DenseQpResult& ours) {
  ASSERT_EQ(ours.status, QpStatus::Solved) << to_string(ours.status);
  EXPECT_LE(kkt_residual(qp.view(), ours), kKktTolerance);
  const test::IpoptQpResult ipopt = solve_with_ipopt(qp);
  ASSERT_TRUE(ipopt.solved);
  const double scale = 1.0 + std::abs(ipopt.objective);
  EXPECT_NEAR(ours.objective, ipopt.objective, kIpoptAgreement * scale);
  EXPECT_LE((ours.x() - ipopt.x).lpNorm<Eigen::Infinity>(),
            kIpoptAgreement * (1.0 + ipopt.x.lpNorm<Eigen::Infinity>()));
}

struct Sizes {
  int n, m_eq, m_in;
};

TEST(DenseQp, RandomStrictlyConvexAgreeWithIpopt) {
  // WBIC-sized (18/6/24) and larger; several seeds each.
  for (const Sizes s : {Sizes{3, 0, 4}, Sizes{6, 6, 0}, Sizes{18, 6, 24}, Sizes{30, 5, 60}, Sizes{60, 10, 120}}) {
    DenseQpSolver solver(s.n, s.m_eq, s.m_in);
    for (unsigned seed = 1; seed <= 5; ++seed) {
      std::mt19937 rng(seed * 7919u + static_cast<unsigned>(s.n));
      const DenseQp qp = random_qp(rng, s.n, s.m_eq, s.m_in);
      SCOPED_TRACE(testing::Message() << "n=" << s.n << " seed=" << seed);
      expect_matches_ipopt(qp, solver.solve(qp.view()));
    }
  }
}

TEST(DenseQp, OneSolverServesSmallerProblemsAndGivesTheSameAnswerAfterwards) {
  std::mt19937 rng(42);
  const DenseQp big = random_qp(rng, 20, 4, 30);
  const DenseQp small = random_qp(rng, 7, 2, 9);
  DenseQpSolver reused(20, 4, 30);
  const Eigen::VectorXd first = reused.solve(big.view()).x();
  expect_matches_ipopt(small, reused.solve(small.view()));
  const Eigen::VectorXd again = reused.solve(big.view()).x();
  EXPECT_EQ((first - again).norm(), 0.0);  // same arithmetic on the same data: bitwise equal
}

TEST(DenseQp, WarmStartGivesTheSameSolutionInFewerOrEqualIterations) {
  std::mt19937 rng(3);
  DenseQp qp = random_qp(rng, 40, 5, 80);
  DenseQpSolver solver(40, 5, 80);
  const DenseQpResult cold = solver.solve(qp.view());
  ASSERT_TRUE(cold.solved());
  const Eigen::VectorXi guess = cold.active_sides();
  // A nearby problem (the next control tick): perturb the linear term.
  qp.g += 0.01 * Eigen::VectorXd::Ones(40);
  DenseQpSolver cold_solver(40, 5, 80);
  const DenseQpResult cold_next = cold_solver.solve(qp.view());
  const DenseQpResult& warm_next = solver.solve(qp.view(), guess);
  ASSERT_TRUE(warm_next.solved());
  EXPECT_LE((warm_next.x() - cold_next.x()).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LE(warm_next.iterations, cold_next.iterations);
  EXPECT_LE(kkt_residual(qp.view(), warm_next), kKktTolerance);
}

TEST(DenseQp, InfeasibleInequalitiesAreReported) {
  // x0 + x1 ≥ 2 and x0 + x1 ≤ 1 as two separate rows.
  DenseQp qp(2, 0, 2);
  qp.H.setIdentity();
  qp.C << 1, 1, 1, 1;
  qp.l << 2, -kInf;
  qp.u << kInf, 1;
  DenseQpSolver solver(2, 0, 2);
  EXPECT_EQ(solver.solve(qp.view()).status, QpStatus::Infeasible);
  EXPECT_FALSE(solve_with_ipopt(qp).solved);
}

TEST(DenseQp, InfeasibleBetweenEqualitiesAndInequalitiesIsReported) {
  // Friction-pyramid-like: fz = −1 (equality) with fz ≥ 0.
  DenseQp qp(3, 1, 1);
  qp.H.setIdentity();
  qp.A_eq << 0, 0, 1;
  qp.b_eq << -1;
  qp.C << 0, 0, 1;
  qp.l << 0;
  DenseQpSolver solver(3, 1, 1);
  EXPECT_EQ(solver.solve(qp.view()).status, QpStatus::Infeasible);
  EXPECT_FALSE(solve_with_ipopt(qp).solved);
}

TEST(DenseQp, CrossedBoundsAreInfeasible) {
  DenseQp qp(1, 0, 1);
  qp.H.setIdentity();
  qp.C << 1;
  qp.l << 1;
  qp.u << 0;
  DenseQpSolver solver(1, 0, 1);
  EXPECT_EQ(solver.solve(qp.view()).status, QpStatus::Infeasible);
}

TEST(DenseQp, ConsistentDependentEqualitiesAreSkippedAndFlagged) {
  // WBIC-sized; the last two equality rows are combinations of the first ones (as toe + heel of one foot give).
  std::mt19937 rng(11);
  const DenseQp base = random_qp(rng, 18, 6, 24);
  DenseQp qp(18, 8, 24);
  qp.H = base.H;
  qp.g = base.g;
  qp.C = base.C;
  qp.l = base.l;
  qp.u = base.u;
  qp.A_eq.topRows(6) = base.A_eq;
  qp.b_eq.head(6) = base.b_eq;
  qp.A_eq.row(6) = base.A_eq.row(0) + 2.0 * base.A_eq.row(3);
  qp.b_eq(6) = base.b_eq(0) + 2.0 * base.b_eq(3);
  qp.A_eq.row(7) = -base.A_eq.row(5);
  qp.b_eq(7) = -base.b_eq(5);
  DenseQpSolver solver(18, 8, 24);
  const DenseQpResult& r = solver.solve(qp.view());
  ASSERT_EQ(r.status, QpStatus::Solved) << to_string(r.status);
  EXPECT_EQ(r.redundant_equalities, 2);
  EXPECT_EQ(r.redundant_rows()(6), 1);
  EXPECT_EQ(r.redundant_rows()(7), 1);
  EXPECT_LE(kkt_residual(qp.view(), r), kKktTolerance);
  // Ipopt on the full-rank problem (its MUMPS factorisation does not like exactly dependent rows).
  expect_matches_ipopt(base, r);
}

TEST(DenseQp, InconsistentDependentEqualitiesAreInfeasible) {
  DenseQp qp(3, 2, 0);
  qp.H.setIdentity();
  qp.A_eq << 1, 1, 0, 2, 2, 0;
  qp.b_eq << 1, 3;
  DenseQpSolver solver(3, 2, 0);
  EXPECT_EQ(solver.solve(qp.view()).status, QpStatus::Infeasible);
}

TEST(DenseQp, DuplicateInequalitiesGiveTheSameSolution) {
  std::mt19937 rng(5);
  const DenseQp base = random_qp(rng, 10, 2, 15);
  DenseQp doubled(10, 2, 30);
  doubled.H = base.H;
  doubled.g = base.g;
  doubled.A_eq = base.A_eq;
  doubled.b_eq = base.b_eq;
  doubled.C << base.C, base.C;
  doubled.l << base.l, base.l;
  doubled.u << base.u, base.u;
  DenseQpSolver solver(10, 2, 30);
  const DenseQpResult& r = solver.solve(doubled.view());
  ASSERT_TRUE(r.solved());
  EXPECT_LE(kkt_residual(doubled.view(), r), kKktTolerance);
  expect_matches_ipopt(base, r);
}

TEST(DenseQp, ManyActiveBounds) {
  // Box −1 ≤ x ≤ 1 with the unconstrained minimum far outside in every coordinate: all n bounds end up active.
  const int n = 25;
  DenseQp qp(n, 0, n);
  std::mt19937 rng(8);
  const DenseQp random = random_qp(rng, n, 0, 0);
  qp.H = random.H;
  for (int i = 0; i < n; ++i) qp.g(i) = (i % 2 == 0 ? 1.0 : -1.0) * 1e3;
  qp.C.setIdentity();
  qp.l.setConstant(-1.0);
  qp.u.setConstant(1.0);
  DenseQpSolver solver(n, 0, n);
  const DenseQpResult& r = solver.solve(qp.view());
  expect_matches_ipopt(qp, r);
  EXPECT_EQ(r.active_sides().cwiseAbs().sum(), n);
  // g_i > 0 pushes x_i to its lower bound (side +1), g_i < 0 to its upper bound (side −1).
  for (int i = 0; i < n; ++i) EXPECT_EQ(r.active_sides()(i), i % 2 == 0 ? 1 : -1);
}

TEST(DenseQp, SemidefiniteHessianBoundedByConstraints) {
  // H of rank 3 in 8 variables; a box bounds the flat directions. The minimiser may not be unique: compare the
  // objective with Ipopt and check KKT.
  const int n = 8;
  std::mt19937 rng(21);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd M(n, 3);
  for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = normal(rng);
  DenseQp qp(n, 1, n);
  qp.H = M * M.transpose();
  for (int i = 0; i < n; ++i) qp.g(i) = normal(rng);
  qp.A_eq.setOnes();
  qp.b_eq << 0.5;
  qp.C.setIdentity();
  qp.l.setConstant(-2.0);
  qp.u.setConstant(3.0);
  DenseQpSolver solver(n, 1, n);
  const DenseQpResult& r = solver.solve(qp.view());
  ASSERT_EQ(r.status, QpStatus::Solved) << to_string(r.status);
  // The proximal iterate is a KKT point of the ρ-regularised problem at x ≈ x_prev: the residual includes ρ·step.
  EXPECT_LE(kkt_residual(qp.view(), r), kKktTolerance);
  const test::IpoptQpResult ipopt = solve_with_ipopt(qp);
  ASSERT_TRUE(ipopt.solved);
  EXPECT_NEAR(r.objective, ipopt.objective, kIpoptAgreement * (1.0 + std::abs(ipopt.objective)));
}

TEST(DenseQp, ZeroHessianIsALinearProgram) {
  // min −x0 − 2 x1 over the triangle x ≥ 0, x0 + x1 ≤ 1: the vertex (0, 1), objective −2.
  DenseQp qp(2, 0, 3);
  qp.g << -1, -2;
  qp.C << 1, 0, 0, 1, 1, 1;
  qp.l << 0, 0, -kInf;
  qp.u << kInf, kInf, 1;
  DenseQpSolver solver(2, 0, 3);
  const DenseQpResult& r = solver.solve(qp.view());
  ASSERT_EQ(r.status, QpStatus::Solved) << to_string(r.status);
  EXPECT_NEAR(r.x()(0), 0.0, 1e-9);
  EXPECT_NEAR(r.x()(1), 1.0, 1e-9);
  EXPECT_NEAR(r.objective, -2.0, 1e-9);
  EXPECT_LE(kkt_residual(qp.view(), r), kKktTolerance);
}

TEST(DenseQp, UnboundedFlatDirectionIsReported) {
  // H = diag(1, 0), g = (0, −1), only x1 ≥ −5: x1 → +∞ decreases the objective without bound.
  DenseQp qp(2, 0, 1);
  qp.H(0, 0) = 1.0;
  qp.g << 0, -1;
  qp.C << 0, 1;
  qp.l << -5;
  DenseQpSolver solver(2, 0, 1);
  EXPECT_EQ(solver.solve(qp.view()).status, QpStatus::Unbounded);
}

TEST(DenseQp, IndefiniteHessianIsNonConvex) {
  DenseQp qp(2, 0, 0);
  qp.H << 1, 0, 0, -1;
  DenseQpSolver solver(2, 0, 0);
  EXPECT_EQ(solver.solve(qp.view()).status, QpStatus::NonConvex);
}

TEST(DenseQp, NonFiniteDataIsANumericalError) {
  DenseQp qp(2, 0, 0);
  qp.H.setIdentity();
  qp.g << 1, std::nan("");
  DenseQpSolver solver(2, 0, 0);
  EXPECT_EQ(solver.solve(qp.view()).status, QpStatus::NumericalError);
}

TEST(DenseQp, IterationLimitIsReported) {
  std::mt19937 rng(9);
  DenseQp qp = random_qp(rng, 20, 0, 40);
  qp.g *= 100.0;  // drive many constraints active
  DenseQpSettings settings;
  settings.max_iterations = 2;
  DenseQpSolver solver(20, 0, 40, settings);
  EXPECT_EQ(solver.solve(qp.view()).status, QpStatus::MaxIterations);
}

TEST(DenseQp, WrongDimensionsThrowNamingTheField) {
  DenseQp qp(3, 0, 2);
  qp.H.setIdentity();
  DenseQpSolver small(2, 0, 2);
  try {
    (void)small.solve(qp.view());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("number of variables"), std::string::npos) << e.what();
  }
}

TEST(DenseQp, WbicShapedProblemsAgreeWithIpopt) {
  DenseQpSolver solver(18, 6, 24);
  for (unsigned seed = 1; seed <= 4; ++seed) {
    for (const double spread_N : {10.0, 60.0}) {  // MPC forces inside / far outside the pyramids
      SCOPED_TRACE(testing::Message() << "seed=" << seed << " spread=" << spread_N);
      const DenseQp qp = test::wbic_shaped_qp(seed, spread_N);
      expect_matches_ipopt(qp, solver.solve(qp.view()));
    }
  }
}

}  // namespace
}  // namespace aakd
