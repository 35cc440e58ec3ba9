// The Ipopt adapter on NLPs with known solutions, plus its contracts: statuses, the worst row, progress,
// cancellation, thread safety, no ./ipopt.opt, no stdout.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "models/error.hpp"
#include "optimizer/ipopt_solver.hpp"
#include "tests/optimizer/test_problems.hpp"

namespace aakd {
namespace {

// Ipopt stops when the scaled KKT error is below tol = 1e-8; a solution error of 1e-6 leaves room for the
// problem's conditioning (HS071's published digits are 9 significant, i.e. ~1e-8 absolute).
constexpr double kSolutionTolerance = 1e-6;

IpoptOptions with_hessian(HessianMode mode) {
  IpoptOptions options;
  options.hessian = mode;
  return options;
}

class IpoptBothHessians : public ::testing::TestWithParam<HessianMode> {};

TEST_P(IpoptBothHessians, Rosenbrock) {
  Problem problem;
  VariableSet x("x", 2);
  x.initial << -1.2, 1.0;  // the classic start
  const VariableId id = problem.add_variables(std::move(x));
  problem.add_cost(std::make_unique<test::RosenbrockCost>(id));
  const SolveResult result = solve_with_ipopt(problem, with_hessian(GetParam()));
  ASSERT_TRUE(result.succeeded()) << result.summary();
  EXPECT_NEAR(result.variable_values("x")[0], 1, kSolutionTolerance);
  EXPECT_NEAR(result.variable_values("x")[1], 1, kSolutionTolerance);
  EXPECT_NEAR(result.objective, 0, 1e-10);
  EXPECT_GT(result.iterations, 5);  // a curved valley: not solved by accident at the start
  EXPECT_TRUE(result.worst.constraint_set.empty());
}

TEST_P(IpoptBothHessians, Hs071PublishedSolution) {
  Problem problem;
  test::add_hs071(problem);
  const SolveResult result = solve_with_ipopt(problem, with_hessian(GetParam()));
  ASSERT_EQ(result.status, SolveStatus::kSolved) << result.summary();
  const Eigen::Vector4d published(1.00000000, 4.74299963, 3.82114998, 1.37940829);
  EXPECT_LT((result.variable_values("x") - published).cwiseAbs().maxCoeff(), kSolutionTolerance)
      << result.variable_values("x").transpose();
  EXPECT_NEAR(result.objective, 17.0140173, kSolutionTolerance);
  EXPECT_LT(result.primal_infeasibility, 1e-7);
  EXPECT_EQ(result.ipopt_status, "Solve_Succeeded");
}

TEST_P(IpoptBothHessians, LinearEqualityConstrained) {
  // min ½|x|² s.t. a·x = b: x* = b a / |a|².
  Problem problem;
  const VariableId x = problem.add_variables(VariableSet("x", 3));
  problem.add_cost(std::make_unique<test::DistanceCost>(x, Eigen::Vector3d::Zero()));
  const Eigen::RowVector3d a(1, 2, 3);
  constexpr double kB = 7;
  problem.add_constraint(std::make_unique<test::LinearConstraint>("plane", x, a, Eigen::VectorXd::Constant(1, kB),
                                                                  Eigen::VectorXd::Constant(1, kB)));
  const SolveResult result = solve_with_ipopt(problem, with_hessian(GetParam()));
  ASSERT_EQ(result.status, SolveStatus::kSolved) << result.summary();
  const Eigen::Vector3d expected = kB * a.transpose() / a.squaredNorm();
  EXPECT_LT((result.x - expected).cwiseAbs().maxCoeff(), kSolutionTolerance) << result.x.transpose();
}

TEST_P(IpoptBothHessians, ActiveBounds) {
  // min ½|x − (2, −3, 0.5)|² with 0 <= x <= 1: the projection (1, 0, 0.5), two bounds active.
  Problem problem;
  VariableSet x("x", 3);
  x.lower.setZero();
  x.upper.setOnes();
  x.initial.setConstant(0.5);
  const VariableId id = problem.add_variables(std::move(x));
  problem.add_cost(std::make_unique<test::DistanceCost>(id, Eigen::Vector3d(2, -3, 0.5)));
  const SolveResult result = solve_with_ipopt(problem, with_hessian(GetParam()));
  ASSERT_EQ(result.status, SolveStatus::kSolved) << result.summary();
  EXPECT_LT((result.x - Eigen::Vector3d(1, 0, 0.5)).cwiseAbs().maxCoeff(), kSolutionTolerance);
}

TEST_P(IpoptBothHessians, InfeasibleProblemReportsTheViolatedRow) {
  // |x|² <= 1 and x0 + x1 >= 3 cannot both hold (the line is at distance 3/√2 ≈ 2.1 from the origin).
  Problem problem;
  VariableSet x("x", 2);
  x.initial << 0.1, 0.2;
  const VariableId id = problem.add_variables(std::move(x));
  problem.add_cost(std::make_unique<test::DistanceCost>(id, Eigen::Vector2d::Zero()));
  problem.add_constraint(std::make_unique<test::SquaredNormConstraint>("unit_disk", id, -kUnbounded, 1.0));
  problem.add_constraint(std::make_unique<test::LinearConstraint>(
      "half_plane", id, Eigen::RowVector2d(1, 1), Eigen::VectorXd::Constant(1, 3.0), Eigen::VectorXd::Constant(1, kUnbounded)));
  const SolveResult result = solve_with_ipopt(problem, with_hessian(GetParam()));
  EXPECT_EQ(result.status, SolveStatus::kInfeasible) << result.summary();
  EXPECT_FALSE(result.succeeded());
  EXPECT_FALSE(result.worst.constraint_set.empty());
  // The smallest achievable worst violation is positive: min over x of max(|x|² − 1, 3 − x0 − x1) ≈ 0.39.
  EXPECT_GT(result.primal_infeasibility, 0.3);
  EXPECT_NE(result.summary().find(result.worst.constraint_set), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Hessians, IpoptBothHessians,
                         ::testing::Values(HessianMode::kExact, HessianMode::kLimitedMemory),
                         [](const auto& info) { return info.param == HessianMode::kExact ? "Exact" : "LimitedMemory"; });

TEST(Ipopt, PendulumSwingUpSatisfiesTheDynamics) {
  Problem problem;
  test::add_pendulum_swing_up(problem, 61, 4.0, 5.0);
  const SolveResult result = solve_with_ipopt(problem);
  ASSERT_EQ(result.status, SolveStatus::kSolved) << result.summary();
  EXPECT_LT(result.primal_infeasibility, 1e-6);  // below constr_viol_tol (1e-4) by far once converged
  EXPECT_EQ(result.worst.constraint_set, "pendulum_dynamics");
  EXPECT_NE(result.worst.knot, kNoKnot);
  EXPECT_LE(result.variable_values("u").cwiseAbs().maxCoeff(), 5.0 + 1e-6);  // bound kept (Ipopt relaxes by 1e-8)
}

TEST(Ipopt, ExactHessianNeedsEveryTermsHessian) {
  class NoHessian final : public Cost {
   public:
    explicit NoHessian(VariableId x) : Cost("no_hessian"), x_(x) { declare_gradient(x); }
    double value(const VariableValues& v) const override { return v[x_].squaredNorm(); }
    void gradient(const VariableValues& v, GradientBlocks& g) const override { g(x_) = 2 * v[x_]; }

   private:
    VariableId x_;
  };
  Problem problem;
  VariableSet x("x", 2);
  x.initial << 1, 2;
  const VariableId id = problem.add_variables(std::move(x));
  problem.add_cost(std::make_unique<NoHessian>(id));
  EXPECT_FALSE(problem.provides_hessian());
  try {
    solve_with_ipopt(problem, with_hessian(HessianMode::kExact));
    FAIL() << "expected InternalError";
  } catch (const InternalError& e) {
    EXPECT_NE(std::string(e.what()).find("no_hessian"), std::string::npos) << e.what();
  }
  const SolveResult result = solve_with_ipopt(problem, with_hessian(HessianMode::kLimitedMemory));
  ASSERT_TRUE(result.succeeded()) << result.summary();
  EXPECT_LT(result.x.norm(), kSolutionTolerance);
}

TEST(Ipopt, ProgressIsReportedOncePerIteration) {
  Problem problem;
  test::add_hs071(problem);
  std::vector<IterationProgress> rows;
  const SolveResult result = solve_with_ipopt(problem, {}, [&](const IterationProgress& row) {
    rows.push_back(row);
    return true;
  });
  ASSERT_TRUE(result.succeeded());
  // Iteration 0 is the starting point, then one row per iteration.
  ASSERT_EQ(static_cast<int>(rows.size()), result.iterations + 1);
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i].iteration, static_cast<int>(i));
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_GE(rows[i].elapsed_s, rows[i - 1].elapsed_s);
  EXPECT_NEAR(rows.back().objective, result.objective, 1e-6);
  EXPECT_LT(rows.back().primal_infeasibility, 1e-7);
  EXPECT_GT(rows.front().primal_infeasibility, 1);  // the start (1,5,5,1) has |x|² = 52, not 40
}

TEST(Ipopt, CallbackCancels) {
  Problem problem;
  test::add_hs071(problem);
  constexpr int kStopAt = 3;
  int calls = 0;
  const SolveResult result = solve_with_ipopt(problem, {}, [&](const IterationProgress& row) {
    ++calls;
    return row.iteration < kStopAt;
  });
  EXPECT_EQ(result.status, SolveStatus::kCancelled) << result.summary();
  EXPECT_EQ(result.iterations, kStopAt);
  EXPECT_EQ(calls, kStopAt + 1);
  EXPECT_EQ(result.x.size(), 4);
}

TEST(Ipopt, WallTimeLimitStops) {
  Problem problem;
  test::add_hs071(problem);
  IpoptOptions options;
  options.max_wall_time_s = 0;  // exceeded at the first check (iteration 0)
  const SolveResult result = solve_with_ipopt(problem, options);
  EXPECT_EQ(result.status, SolveStatus::kTimeLimit) << result.summary();
  EXPECT_EQ(result.iterations, 0);
}

TEST(Ipopt, StallExitStopsAtAFeasiblePointWhoseObjectiveNoLongerMoves) {
  auto solve = [](int stall_iterations) {
    Problem problem;
    test::add_pendulum_swing_up(problem, 61, 4.0, 10.0);
    IpoptOptions options = with_hessian(HessianMode::kLimitedMemory);
    options.stall_iterations = stall_iterations;
    options.stall_objective_change = 1e-4;
    options.stall_constraint_violation = 1e-6;
    return solve_with_ipopt(problem, options);
  };
  const SolveResult strict = solve(0), stalled = solve(5);
  ASSERT_EQ(strict.status, SolveStatus::kSolved) << strict.summary();
  ASSERT_EQ(stalled.status, SolveStatus::kSolvedToAcceptableLevel) << stalled.summary();
  EXPECT_TRUE(stalled.succeeded());
  EXPECT_LT(stalled.iterations, strict.iterations);
  EXPECT_LE(stalled.primal_infeasibility, 1e-6);  // the stall test's feasibility bound held
  // The stall window allows 5 × 1e-4 of relative change; a stop short of the optimum by more than that would mean
  // the criterion fired while the objective was still falling (measured: 28 vs 33 iterations, 1e-9 apart).
  EXPECT_NEAR(stalled.objective, strict.objective, 5e-4 * std::abs(strict.objective));
}

TEST(Ipopt, WarmStartFromASolutionReconvergesQuicklyToIt) {
  // The swing-up solved, then re-solved from that solution after the torque bound moves a little: with the
  // multipliers too (warm) it must reach the optimum a primal-only start from the same point (cold) reaches, in
  // fewer iterations. (From the default initial guess the non-convex swing-up finds another local optimum.)
  auto make = [](double max_torque, Problem& problem) { test::add_pendulum_swing_up(problem, 61, 4.0, max_torque); };
  Problem first;
  make(5.0, first);
  const SolveResult start = solve_with_ipopt(first);
  ASSERT_EQ(start.status, SolveStatus::kSolved) << start.summary();
  ASSERT_EQ(start.multipliers.constraint_multipliers.size(), first.num_constraints());
  ASSERT_EQ(start.multipliers.bound_multipliers_lower.size(), first.num_variables());

  Problem cold_problem, warm_problem;
  make(5.2, cold_problem);
  make(5.2, warm_problem);
  cold_problem.set_initial_point(start.x);
  const SolveResult cold = solve_with_ipopt(cold_problem);
  warm_problem.set_initial_point(start.x);
  IpoptOptions options;
  options.warm_start = start.multipliers;
  const SolveResult warm = solve_with_ipopt(warm_problem, options);
  ASSERT_EQ(cold.status, SolveStatus::kSolved) << cold.summary();
  ASSERT_EQ(warm.status, SolveStatus::kSolved) << warm.summary();
  EXPECT_LT(warm.iterations, cold.iterations);
  // Both converge to tol 1e-8 (scaled): the same local optimum to far better than 1e-6 relative.
  EXPECT_NEAR(warm.objective, cold.objective, 1e-6 * std::abs(cold.objective));
}

TEST(Ipopt, WarmStartOfAnotherSizeIsAnError) {
  Problem problem;
  test::add_pendulum_swing_up(problem, 21, 4.0, 5.0);
  IpoptOptions options;
  options.warm_start = WarmStart{Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(2)};
  EXPECT_THROW(solve_with_ipopt(problem, options), InternalError);
}

TEST(Ipopt, IterationLimit) {
  Problem problem;
  test::add_hs071(problem);
  IpoptOptions options;
  options.max_iterations = 2;
  const SolveResult result = solve_with_ipopt(problem, options);
  EXPECT_EQ(result.status, SolveStatus::kIterationLimit) << result.summary();
  EXPECT_EQ(result.iterations, 2);
  EXPECT_GT(result.primal_infeasibility, 0);
}

TEST(Ipopt, FailedStartHasNoStatisticsButAResult) {
  // Two equalities on one variable: Ipopt refuses before iterating (Statistics() is null then).
  Problem problem;
  const VariableId x = problem.add_variables(VariableSet("x", 1));
  problem.add_cost(std::make_unique<test::DistanceCost>(x, Eigen::VectorXd::Zero(1)));
  problem.add_constraint(std::make_unique<test::LinearConstraint>("two_equalities", x, Eigen::Vector2d(1, 2),
                                                                  Eigen::Vector2d(1, 1), Eigen::Vector2d(1, 1)));
  const SolveResult result = solve_with_ipopt(problem);
  EXPECT_EQ(result.status, SolveStatus::kInvalidProblem) << result.summary();
  EXPECT_EQ(result.ipopt_status, "Not_Enough_Degrees_Of_Freedom");
  EXPECT_EQ(result.iterations, 0);
  EXPECT_EQ(result.worst.constraint_set, "two_equalities");
}

class ThrowingCost final : public Cost {
 public:
  explicit ThrowingCost(VariableId x) : Cost("throwing"), x_(x) { provide_zero_hessian(); declare_gradient(x); }
  double value(const VariableValues& v) const override {
    if (v[x_][0] > 1) throw std::domain_error("throwing cost: x0 > 1");
    return -v[x_][0];
  }
  void gradient(const VariableValues&, GradientBlocks& g) const override { g(x_)[0] = -1; }

 private:
  VariableId x_;
};

TEST(Ipopt, TermExceptionsReachTheCaller) {
  Problem problem;
  VariableSet x("x", 1);
  x.initial << 0.5;
  const VariableId id = problem.add_variables(std::move(x));
  problem.add_cost(std::make_unique<ThrowingCost>(id));  // descends towards x0 > 1
  EXPECT_THROW(solve_with_ipopt(problem), std::domain_error);
}

TEST(Ipopt, ConcurrentSolvesAreSerialisedAndCorrect) {
  // Without the process-wide mutex, Ipopt/MUMPS crash or exit the process here (build-notes.md).
  constexpr int kThreads = 2;
  std::vector<SolveResult> results(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&results, t] {
      Problem problem;
      test::add_pendulum_swing_up(problem, 61, 4.0, 5.0);
      results[static_cast<std::size_t>(t)] = solve_with_ipopt(problem);
    });
  }
  for (auto& thread : threads) thread.join();
  for (const auto& result : results) {
    EXPECT_EQ(result.status, SolveStatus::kSolved) << result.summary();
    EXPECT_LT(result.primal_infeasibility, 1e-6);
  }
  EXPECT_NEAR(results[0].objective, results[1].objective, 1e-12);  // same problem, same deterministic answer
}

TEST(Ipopt, IgnoresIpoptOptFileInWorkingDirectory) {
  const auto dir = std::filesystem::temp_directory_path() / ("aakd_ipopt_opt_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "ipopt.opt") << "max_iter 1\n";  // would make the solve stop at once if read
  const auto previous = std::filesystem::current_path();
  std::filesystem::current_path(dir);
  Problem problem;
  test::add_hs071(problem);
  const SolveResult result = solve_with_ipopt(problem);
  std::filesystem::current_path(previous);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(result.status, SolveStatus::kSolved) << result.summary();
  EXPECT_GT(result.iterations, 1);
}

TEST(Ipopt, PrintsNothingOnStdout) {
  Problem problem;
  test::add_hs071(problem);
  ::testing::internal::CaptureStdout();
  const SolveResult result = solve_with_ipopt(problem);
  const std::string printed = ::testing::internal::GetCapturedStdout();
  EXPECT_TRUE(result.succeeded());
  EXPECT_EQ(printed, "");
}

}  // namespace
}  // namespace aakd
