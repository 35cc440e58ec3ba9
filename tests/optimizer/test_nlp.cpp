// The NLP layer's bookkeeping: fixed sparsity patterns, assembly of the global Jacobian/Hessian, row locations.
#include <gtest/gtest.h>

#include <numbers>

#include "models/error.hpp"
#include "optimizer/nlp_problem.hpp"
#include "tests/optimizer/test_problems.hpp"

namespace aakd {
namespace {

TEST(SparseBlock, PatternIsFixedAfterFreeze) {
  SparseBlock block(3, 4);
  block.declare_dense(0, 1, 2, 2);
  block.declare_diagonal(0, 0, 3);
  block.declare(0, 0);  // duplicate: merged
  block.freeze();
  EXPECT_EQ(block.nonzeros(), 3 + 4 - 1);  // diagonal (3) + 2x2 block (4) sharing (1,1)
  block.at(1, 2) = 5;
  block.set_block(0, 1, Eigen::Matrix2d::Constant(7));
  EXPECT_EQ(block.at(1, 2), 7);
  EXPECT_EQ(block.to_dense()(2, 2), 0);
  EXPECT_TRUE(block.contains(2, 2));
  EXPECT_FALSE(block.contains(2, 3));
  EXPECT_THROW(block.at(2, 3), InternalError);  // undeclared entry: the pattern is a contract
  EXPECT_THROW(block.at(3, 0), InternalError);  // out of range
  EXPECT_THROW(block.declare(2, 3), InternalError);
}

TEST(SparseBlock, EntriesAreRowMajor) {
  SparseBlock block(2, 3);
  block.declare(1, 0);
  block.declare(0, 2);
  block.declare(0, 1);
  block.freeze();
  ASSERT_EQ(block.nonzeros(), 3);
  EXPECT_EQ(std::make_pair(block.row_of(0), block.col_of(0)), std::make_pair(0, 1));
  EXPECT_EQ(std::make_pair(block.row_of(1), block.col_of(1)), std::make_pair(0, 2));
  EXPECT_EQ(std::make_pair(block.row_of(2), block.col_of(2)), std::make_pair(1, 0));
}

TEST(Problem, RejectsInconsistentVariableSets) {
  Problem problem;
  VariableSet bad("a", 2);
  bad.lower[1] = 3;
  bad.upper[1] = 2;
  EXPECT_THROW(problem.add_variables(bad), InternalError);
  problem.add_variables(VariableSet("a", 2));
  EXPECT_THROW(problem.add_variables(VariableSet("a", 1)), InternalError);  // duplicate name
}

TEST(Problem, RejectsTermsOnForeignVariables) {
  Problem other;
  other.add_variables(VariableSet("y", 5));
  const VariableId foreign = other.add_variables(VariableSet("z", 3));
  Problem problem;
  problem.add_variables(VariableSet("x", 2));
  EXPECT_THROW(problem.add_cost(std::make_unique<test::DistanceCost>(foreign, Eigen::VectorXd::Zero(3))),
               InternalError);
}

/// A cost coupling two sets with its Hessian block declared "upside down" (a later set as rows): the problem must
/// place it in the lower triangle. f = a0 · b0² (a declared first).
class CouplingCost final : public Cost {
 public:
  CouplingCost(VariableId a, VariableId b) : Cost("coupling"), a_(a), b_(b) {
    declare_gradient(a);
    declare_gradient(b);
    declare_hessian(a, b).declare(0, 0);  // d²f/da0 db0 with a before b: above the global diagonal
    declare_hessian(b, b).declare(0, 0);
  }
  double value(const VariableValues& v) const override { return v[a_][0] * v[b_][0] * v[b_][0]; }
  void gradient(const VariableValues& v, GradientBlocks& g) const override {
    g(a_)[0] = v[b_][0] * v[b_][0];
    g(b_)[0] = 2 * v[a_][0] * v[b_][0];
  }
  void hessian(const VariableValues& v, double weight, BlockSet& h) const override {
    h(a_, b_).at(0, 0) = weight * 2 * v[b_][0];
    h(b_, b_).at(0, 0) = weight * 2 * v[a_][0];
  }

 private:
  VariableId a_, b_;
};

TEST(Problem, AssemblesLowerTriangleHessianAcrossTerms) {
  Problem problem;
  const VariableId a = problem.add_variables(VariableSet("a", 1));
  const VariableId b = problem.add_variables(VariableSet("b", 2));
  problem.add_cost(std::make_unique<CouplingCost>(a, b));
  problem.add_cost(std::make_unique<test::DistanceCost>(b, Eigen::VectorXd::Zero(2)));
  // Pattern: (b0, a0) from the coupling (transposed), (b0, b0) shared by both costs, (b1, b1) from the distance.
  ASSERT_EQ(problem.hessian_rows().size(), 3u);
  for (std::size_t e = 0; e < 3; ++e) EXPECT_GE(problem.hessian_rows()[e], problem.hessian_cols()[e]);

  const Eigen::Vector3d x(3, 5, 7);  // a0, b0, b1
  Eigen::VectorXd values(3);
  constexpr double kWeight = 0.5;
  problem.hessian_values(x.data(), kWeight, nullptr, values);
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t e = 0; e < 3; ++e) h(problem.hessian_rows()[e], problem.hessian_cols()[e]) = values[static_cast<Eigen::Index>(e)];
  EXPECT_DOUBLE_EQ(h(1, 0), kWeight * 2 * 5);            // d²/da0 db0 = 2 b0
  EXPECT_DOUBLE_EQ(h(1, 1), kWeight * (2 * 3 + 1));      // 2 a0 (coupling) + 1 (distance): summed
  EXPECT_DOUBLE_EQ(h(2, 2), kWeight * 1);
}

TEST(Problem, RejectsUpperTriangleInDiagonalBlock) {
  class Upper final : public Cost {
   public:
    explicit Upper(VariableId x) : Cost("upper") {
      declare_gradient(x);
      declare_hessian(x, x).declare(0, 1);
    }
    double value(const VariableValues&) const override { return 0; }
    void gradient(const VariableValues&, GradientBlocks&) const override {}
    void hessian(const VariableValues&, double, BlockSet&) const override {}
  };
  Problem problem;
  const VariableId x = problem.add_variables(VariableSet("x", 2));
  EXPECT_THROW(problem.add_cost(std::make_unique<Upper>(x)), InternalError);
}

TEST(Problem, KnotRowsLocateTheWorstViolation) {
  Problem problem;
  constexpr int kKnots = 6;
  test::add_pendulum_swing_up(problem, kKnots, 1.0, 10.0);
  Eigen::VectorXd x = problem.initial_point();
  Eigen::VectorXd g(problem.num_constraints());
  problem.constraint_values(x.data(), g);
  // Dynamics rows: 2 per knot interval (5 intervals). Raising ω4 by 100 rad/s makes interval 3's ω row (global row 7)
  // off by 100 (1 + dt b) = 102, more than interval 4's ω row (100) and the initial guess's residuals (< 3).
  const int omega0 = problem.variable_offset(problem.variable_id("omega"));
  x[omega0 + 4] += 100;
  problem.constraint_values(x.data(), g);
  const ConstraintViolation worst = problem.worst_violation(g);
  EXPECT_EQ(worst.constraint_set, "pendulum_dynamics");
  EXPECT_EQ(worst.knot, 3);
  EXPECT_EQ(worst.row, 7);
  EXPECT_NEAR(worst.violation, std::abs(g[7]), 0);
  EXPECT_EQ(problem.describe_row(7), "constraint 'pendulum_dynamics' row 7 (knot 3)");
  EXPECT_EQ(problem.describe_variable(omega0 + 4), "omega[4]");
}

TEST(Problem, JacobianTripletsMatchTheBlocks) {
  Problem problem;
  test::add_hs071(problem);
  // hs071_product: 4 dense entries in row 0; hs071_norm: 4 entries in row 1.
  ASSERT_EQ(problem.jacobian_rows().size(), 8u);
  const Eigen::Vector4d x(1, 2, 3, 4);
  Eigen::VectorXd values(8);
  problem.jacobian_values(x.data(), values);
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(2, 4);
  for (std::size_t e = 0; e < 8; ++e)
    jacobian(problem.jacobian_rows()[e], problem.jacobian_cols()[e]) = values[static_cast<Eigen::Index>(e)];
  Eigen::MatrixXd expected(2, 4);
  expected << 24, 12, 8, 6, 2, 4, 6, 8;
  EXPECT_TRUE(jacobian.isApprox(expected, 0)) << jacobian;
}

}  // namespace
}  // namespace aakd
