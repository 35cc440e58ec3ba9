#pragma once
/// Small NLP terms with known derivatives, shared by the optimizer tests and bench/bench_optimizer.cpp.
#include <memory>

#include "optimizer/nlp_problem.hpp"

namespace aakd::test {

/// f = (1 − x0)² + 100 (x1 − x0²)²; minimum 0 at (1, 1). x: dim 2.
class RosenbrockCost final : public Cost {
 public:
  explicit RosenbrockCost(VariableId x);
  double value(const VariableValues& v) const override;
  void gradient(const VariableValues& v, GradientBlocks& gradient) const override;
  void hessian(const VariableValues& v, double weight, BlockSet& hessian) const override;

 private:
  VariableId x_;
};

/// f = ½ Σ (x_i − target_i)². Linear gradient, constant Hessian.
class DistanceCost final : public Cost {
 public:
  DistanceCost(VariableId x, Eigen::VectorXd target);
  double value(const VariableValues& v) const override;
  void gradient(const VariableValues& v, GradientBlocks& gradient) const override;
  void hessian(const VariableValues& v, double weight, BlockSet& hessian) const override;

 private:
  VariableId x_;
  Eigen::VectorXd target_;
};

/// lower <= A x <= upper, with A's nonzeros as the pattern. Zero Hessian.
class LinearConstraint final : public ConstraintSet {
 public:
  LinearConstraint(std::string name, VariableId x, Eigen::MatrixXd a, Eigen::VectorXd lower, Eigen::VectorXd upper);
  void bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const override;
  void values(const VariableValues& v, Eigen::Ref<Eigen::VectorXd> g) const override;
  void jacobian(const VariableValues& v, BlockSet& jacobian) const override;

 private:
  VariableId x_;
  Eigen::MatrixXd a_;
  Eigen::VectorXd lower_;
  Eigen::VectorXd upper_;
};

/// lower <= Σ x_i² <= upper (one row).
class SquaredNormConstraint final : public ConstraintSet {
 public:
  SquaredNormConstraint(std::string name, VariableId x, double lower, double upper);
  void bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const override;
  void values(const VariableValues& v, Eigen::Ref<Eigen::VectorXd> g) const override;
  void jacobian(const VariableValues& v, BlockSet& jacobian) const override;
  void hessian(const VariableValues& v, Eigen::Ref<const Eigen::VectorXd> multipliers,
               BlockSet& hessian) const override;

 private:
  VariableId x_;
  double lower_;
  double upper_;
};

/// Hock–Schittkowski problem 71 (Ipopt's example): min x0 x3 (x0 + x1 + x2) + x2 subject to x0 x1 x2 x3 >= 25,
/// Σ x_i² = 40, 1 <= x <= 5, from (1, 5, 5, 1). Published solution: x* = (1.00000000, 4.74299963, 3.82114998,
/// 1.37940829), f* = 17.0140173.
class Hs071Cost final : public Cost {
 public:
  explicit Hs071Cost(VariableId x);
  double value(const VariableValues& v) const override;
  void gradient(const VariableValues& v, GradientBlocks& gradient) const override;
  void hessian(const VariableValues& v, double weight, BlockSet& hessian) const override;

 private:
  VariableId x_;
};

class Hs071ProductConstraint final : public ConstraintSet {
 public:
  explicit Hs071ProductConstraint(VariableId x);
  void bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const override;
  void values(const VariableValues& v, Eigen::Ref<Eigen::VectorXd> g) const override;
  void jacobian(const VariableValues& v, BlockSet& jacobian) const override;
  void hessian(const VariableValues& v, Eigen::Ref<const Eigen::VectorXd> multipliers,
               BlockSet& hessian) const override;

 private:
  VariableId x_;
};

/// Builds HS071 into `problem` (variable set "x").
void add_hs071(Problem& problem);

/// A damped pendulum, backward Euler between knots (a chained problem shaped like the planner's):
///   θ_{k+1} − θ_k − dt ω_{k+1} = 0
///   ω_{k+1} − ω_k − dt (−(g/l) sin θ_{k+1} − b ω_{k+1} + u_k) = 0,   k = 0 … K−2.
/// Variable sets "theta" (K), "omega" (K), "u" (K − 1): one set per quantity over all knots, as in TOWR.
class PendulumDynamics final : public KnotConstraint {
 public:
  PendulumDynamics(VariableId theta, VariableId omega, VariableId u, double dt_s);

 protected:
  void knot_values(int k, const VariableValues& v, Eigen::Ref<Eigen::VectorXd> g_k) const override;
  void knot_jacobian(int k, const VariableValues& v, KnotJacobian& jacobian_k) const override;
  void knot_hessian(int k, const VariableValues& v, Eigen::Ref<const Eigen::VectorXd> multipliers_k,
                    BlockSet& hessian) const override;

 private:
  VariableId theta_;
  VariableId omega_;
  VariableId u_;
  double dt_s_;
};

/// Pendulum swing-up over `knots` knots and `duration_s`: from hanging at rest to upright at rest, minimising
/// ½ Σ u_k² (cost "effort"), |u| <= max_torque. Initial guess: θ linear from 0 to π, ω and u zero.
void add_pendulum_swing_up(Problem& problem, int knots, double duration_s, double max_torque);

}  // namespace aakd::test
