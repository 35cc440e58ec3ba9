// The finite-difference checker: passes correct terms, catches wrong derivatives and incomplete patterns.
#include <gtest/gtest.h>

#include "optimizer/derivative_check.hpp"
#include "tests/optimizer/test_problems.hpp"

namespace aakd {
namespace {

void expect_all_pass(const Problem& problem, const Eigen::VectorXd& x) {
  const auto reports = check_derivatives(problem, x);
  EXPECT_FALSE(reports.empty());
  for (const auto& report : reports) EXPECT_TRUE(report.passed()) << report.summary();
}

TEST(DerivativeCheck, TestProblemTermsPass) {
  {
    Problem problem;
    test::add_hs071(problem);
    expect_all_pass(problem, Eigen::Vector4d(1.3, 4.2, 3.1, 1.7));
  }
  {
    Problem problem;
    const VariableId x = problem.add_variables(VariableSet("x", 2));
    problem.add_cost(std::make_unique<test::RosenbrockCost>(x));
    expect_all_pass(problem, Eigen::Vector2d(-1.2, 1.0));
  }
  {
    Problem problem;
    constexpr int kKnots = 7;
    test::add_pendulum_swing_up(problem, kKnots, 2.0, 5.0);
    Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(problem.num_variables(), -2.0, 3.0);  // generic, sin/cos nonzero
    const auto reports = check_derivatives(problem, x);
    ASSERT_EQ(reports.size(), 4u);  // dynamics jacobian + hessian, effort gradient + hessian
    for (const auto& report : reports) EXPECT_TRUE(report.passed()) << report.summary();
  }
}

/// g = x0² x1 with a deliberately wrong ∂g/∂x1 (factor 2) or an incomplete pattern (∂g/∂x1 not declared).
class FaultyConstraint final : public ConstraintSet {
 public:
  enum class Fault { kNone, kWrongDerivative, kMissingEntry, kWrongHessian };
  FaultyConstraint(VariableId x, Fault fault) : ConstraintSet("faulty", 1), x_(x), fault_(fault) {
    declare_jacobian(x).declare(0, 0);
    if (fault != Fault::kMissingEntry) declare_jacobian(x).declare(0, 1);
    declare_hessian(x, x).declare(0, 0);
    declare_hessian(x, x).declare(1, 0);
  }
  void bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const override {
    lower.setZero();
    upper.setZero();
  }
  void values(const VariableValues& v, Eigen::Ref<Eigen::VectorXd> g) const override {
    g[0] = v[x_][0] * v[x_][0] * v[x_][1];
  }
  void jacobian(const VariableValues& v, BlockSet& jacobian) const override {
    const auto x = v[x_];
    jacobian(x_).at(0, 0) = 2 * x[0] * x[1];
    if (fault_ == Fault::kMissingEntry) return;  // the author "forgot" the x1 column
    jacobian(x_).at(0, 1) = (fault_ == Fault::kWrongDerivative ? 2.0 : 1.0) * x[0] * x[0];
  }
  void hessian(const VariableValues& v, Eigen::Ref<const Eigen::VectorXd> lambda, BlockSet& hessian) const override {
    const auto x = v[x_];
    hessian(x_, x_).at(0, 0) = lambda[0] * 2 * x[1];
    hessian(x_, x_).at(1, 0) = lambda[0] * 2 * x[0] * (fault_ == Fault::kWrongHessian ? -1.0 : 1.0);
  }

 private:
  VariableId x_;
  Fault fault_;
};

struct FaultyProblem {
  explicit FaultyProblem(FaultyConstraint::Fault fault) {
    x_id = problem.add_variables(VariableSet("x", 2));
    constraint = &problem.add_constraint(std::make_unique<FaultyConstraint>(x_id, fault));
  }
  Problem problem;
  VariableId x_id;
  ConstraintSet* constraint;
  Eigen::Vector2d x{1.5, -0.7};
};

TEST(DerivativeCheck, CorrectTermPasses) {
  FaultyProblem p(FaultyConstraint::Fault::kNone);
  const DerivativeReport jacobian = check_jacobian(p.problem, *p.constraint, p.x);
  EXPECT_TRUE(jacobian.passed()) << jacobian.summary();
  EXPECT_EQ(jacobian.entries_checked, 2);
  // Central differences on a cubic are exact up to round-off: far below the tolerance.
  EXPECT_LT(jacobian.worst.error_ratio, 1e-2);
  EXPECT_TRUE(check_hessian(p.problem, *p.constraint, p.x).passed());
}

TEST(DerivativeCheck, CatchesWrongJacobian) {
  FaultyProblem p(FaultyConstraint::Fault::kWrongDerivative);
  const DerivativeReport report = check_jacobian(p.problem, *p.constraint, p.x);
  EXPECT_FALSE(report.passed());
  EXPECT_EQ(report.failures, 1);
  EXPECT_EQ(report.undeclared_nonzeros, 0);
  EXPECT_EQ(report.worst.row, 0);
  EXPECT_EQ(report.worst.column, 1);
  EXPECT_NEAR(report.worst.analytic, 2 * 1.5 * 1.5, 1e-12);
  EXPECT_NEAR(report.worst.numeric, 1.5 * 1.5, 1e-6);  // FD of a cubic: round-off only (≈1e-10)
  EXPECT_NE(report.summary().find("x[1]"), std::string::npos) << report.summary();
}

TEST(DerivativeCheck, CatchesMissingSparsityEntry) {
  FaultyProblem p(FaultyConstraint::Fault::kMissingEntry);
  const DerivativeReport report = check_jacobian(p.problem, *p.constraint, p.x);
  EXPECT_FALSE(report.passed());
  EXPECT_EQ(report.undeclared_nonzeros, 1);
  EXPECT_FALSE(report.worst.declared);
  EXPECT_EQ(report.worst.column, 1);
  EXPECT_EQ(report.worst.analytic, 0);
  EXPECT_NE(report.summary().find("not declared"), std::string::npos) << report.summary();
}

TEST(DerivativeCheck, CatchesWrongHessian) {
  FaultyProblem p(FaultyConstraint::Fault::kWrongHessian);
  EXPECT_TRUE(check_jacobian(p.problem, *p.constraint, p.x).passed());
  const DerivativeReport report = check_hessian(p.problem, *p.constraint, p.x);
  EXPECT_FALSE(report.passed());
  // The symmetric pair (1,0)/(0,1) both differ.
  EXPECT_EQ(report.failures, 2);
  EXPECT_EQ(report.worst.row + report.worst.column, 1);
}

/// Reads a variable set it declared no block for: the Jacobian check perturbs every variable and catches it.
class UndeclaredSetCost final : public Cost {
 public:
  UndeclaredSetCost(VariableId a, VariableId b) : Cost("undeclared_set"), a_(a), b_(b) { declare_gradient(a); }
  double value(const VariableValues& v) const override { return v[a_][0] * v[b_][0]; }
  void gradient(const VariableValues& v, GradientBlocks& g) const override { g(a_)[0] = v[b_][0]; }

 private:
  VariableId a_, b_;
};

TEST(DerivativeCheck, CatchesUndeclaredVariableSet) {
  Problem problem;
  const VariableId a = problem.add_variables(VariableSet("a", 1));
  const VariableId b = problem.add_variables(VariableSet("b", 1));
  const Cost& cost = problem.add_cost(std::make_unique<UndeclaredSetCost>(a, b));
  const DerivativeReport report = check_gradient(problem, cost, Eigen::Vector2d(2, 3));
  EXPECT_FALSE(report.passed());
  EXPECT_EQ(report.undeclared_nonzeros, 1);
  EXPECT_EQ(report.worst_where, "b[0]");
}

}  // namespace
}  // namespace aakd
