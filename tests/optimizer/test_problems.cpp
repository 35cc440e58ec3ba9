#include "tests/optimizer/test_problems.hpp"

#include <cmath>
#include <numbers>

namespace aakd::test {

RosenbrockCost::RosenbrockCost(VariableId x) : Cost("rosenbrock"), x_(x) {
  declare_gradient(x);
  declare_hessian(x, x).declare_dense(0, 0, 2, 1);  // (0,0), (1,0)
  declare_hessian(x, x).declare(1, 1);
}

double RosenbrockCost::value(const VariableValues& v) const {
  const auto x = v[x_];
  return std::pow(1 - x[0], 2) + 100 * std::pow(x[1] - x[0] * x[0], 2);
}

void RosenbrockCost::gradient(const VariableValues& v, GradientBlocks& gradient) const {
  const auto x = v[x_];
  gradient(x_) << -2 * (1 - x[0]) - 400 * x[0] * (x[1] - x[0] * x[0]), 200 * (x[1] - x[0] * x[0]);
}

void RosenbrockCost::hessian(const VariableValues& v, double weight, BlockSet& hessian) const {
  const auto x = v[x_];
  SparseBlock& h = hessian(x_, x_);
  h.at(0, 0) = weight * (2 - 400 * (x[1] - x[0] * x[0]) + 800 * x[0] * x[0]);
  h.at(1, 0) = weight * (-400 * x[0]);
  h.at(1, 1) = weight * 200;
}

DistanceCost::DistanceCost(VariableId x, Eigen::VectorXd target) : Cost("distance"), x_(x), target_(std::move(target)) {
  declare_gradient(x);
  declare_hessian(x, x).declare_diagonal(0, 0, x.size);
}

double DistanceCost::value(const VariableValues& v) const { return 0.5 * (v[x_] - target_).squaredNorm(); }

void DistanceCost::gradient(const VariableValues& v, GradientBlocks& gradient) const {
  gradient(x_) = v[x_] - target_;
}

void DistanceCost::hessian(const VariableValues&, double weight, BlockSet& hessian) const {
  SparseBlock& h = hessian(x_, x_);
  for (int i = 0; i < x_.size; ++i) h.at(i, i) = weight;
}

LinearConstraint::LinearConstraint(std::string name, VariableId x, Eigen::MatrixXd a, Eigen::VectorXd lower,
                                   Eigen::VectorXd upper)
    : ConstraintSet(std::move(name), static_cast<int>(a.rows())),
      x_(x),
      a_(std::move(a)),
      lower_(std::move(lower)),
      upper_(std::move(upper)) {
  SparseBlock& block = declare_jacobian(x);
  for (int i = 0; i < a_.rows(); ++i)
    for (int j = 0; j < a_.cols(); ++j)
      if (a_(i, j) != 0) block.declare(i, j);
  provide_zero_hessian();
}

void LinearConstraint::bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const {
  lower = lower_;
  upper = upper_;
}

void LinearConstraint::values(const VariableValues& v, Eigen::Ref<Eigen::VectorXd> g) const { g = a_ * v[x_]; }

void LinearConstraint::jacobian(const VariableValues&, BlockSet& jacobian) const {
  SparseBlock& block = jacobian(x_);
  for (int i = 0; i < a_.rows(); ++i)
    for (int j = 0; j < a_.cols(); ++j)
      if (a_(i, j) != 0) block.at(i, j) = a_(i, j);
}

SquaredNormConstraint::SquaredNormConstraint(std::string name, VariableId x, double lower, double upper)
    : ConstraintSet(std::move(name), 1), x_(x), lower_(lower), upper_(upper) {
  declare_jacobian(x).declare_dense(0, 0, 1, x.size);
  declare_hessian(x, x).declare_diagonal(0, 0, x.size);
}

void SquaredNormConstraint::bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const {
  lower[0] = lower_;
  upper[0] = upper_;
}

void SquaredNormConstraint::values(const VariableValues& v, Eigen::Ref<Eigen::VectorXd> g) const {
  g[0] = v[x_].squaredNorm();
}

void SquaredNormConstraint::jacobian(const VariableValues& v, BlockSet& jacobian) const {
  jacobian(x_).set_block(0, 0, 2 * v[x_].transpose());
}

void SquaredNormConstraint::hessian(const VariableValues&, Eigen::Ref<const Eigen::VectorXd> multipliers,
                                    BlockSet& hessian) const {
  SparseBlock& h = hessian(x_, x_);
  for (int i = 0; i < x_.size; ++i) h.at(i, i) = 2 * multipliers[0];
}

// HS071 -----------------------------------------------------------------------------------------------------------
Hs071Cost::Hs071Cost(VariableId x) : Cost("hs071_objective"), x_(x) {
  declare_gradient(x);
  SparseBlock& h = declare_hessian(x, x);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j <= i; ++j) h.declare(i, j);
}

double Hs071Cost::value(const VariableValues& v) const {
  const auto x = v[x_];
  return x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
}

void Hs071Cost::gradient(const VariableValues& v, GradientBlocks& gradient) const {
  const auto x = v[x_];
  gradient(x_) << x[0] * x[3] + x[3] * (x[0] + x[1] + x[2]), x[0] * x[3], x[0] * x[3] + 1,
      x[0] * (x[0] + x[1] + x[2]);
}

void Hs071Cost::hessian(const VariableValues& v, double weight, BlockSet& hessian) const {
  const auto x = v[x_];
  SparseBlock& h = hessian(x_, x_);
  h.at(0, 0) = weight * 2 * x[3];
  h.at(1, 0) = weight * x[3];
  h.at(2, 0) = weight * x[3];
  h.at(3, 0) = weight * (2 * x[0] + x[1] + x[2]);
  h.at(3, 1) = weight * x[0];
  h.at(3, 2) = weight * x[0];
}

Hs071ProductConstraint::Hs071ProductConstraint(VariableId x) : ConstraintSet("hs071_product", 1), x_(x) {
  declare_jacobian(x).declare_dense(0, 0, 1, 4);
  SparseBlock& h = declare_hessian(x, x);
  for (int i = 1; i < 4; ++i)
    for (int j = 0; j < i; ++j) h.declare(i, j);
}

void Hs071ProductConstraint::bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const {
  constexpr double kMinProduct = 25;
  lower[0] = kMinProduct;
  upper[0] = kUnbounded;
}

void Hs071ProductConstraint::values(const VariableValues& v, Eigen::Ref<Eigen::VectorXd> g) const {
  g[0] = v[x_].prod();
}

void Hs071ProductConstraint::jacobian(const VariableValues& v, BlockSet& jacobian) const {
  const auto x = v[x_];
  jacobian(x_).set_block(0, 0, Eigen::RowVector4d(x[1] * x[2] * x[3], x[0] * x[2] * x[3], x[0] * x[1] * x[3],
                                                  x[0] * x[1] * x[2]));
}

void Hs071ProductConstraint::hessian(const VariableValues& v, Eigen::Ref<const Eigen::VectorXd> multipliers,
                                     BlockSet& hessian) const {
  const auto x = v[x_];
  SparseBlock& h = hessian(x_, x_);
  for (int i = 1; i < 4; ++i)
    for (int j = 0; j < i; ++j) {
      double product = multipliers[0];  // ∂²(x0 x1 x2 x3)/∂xi∂xj = product of the other two
      for (int k = 0; k < 4; ++k)
        if (k != i && k != j) product *= x[k];
      h.at(i, j) = product;
    }
}

void add_hs071(Problem& problem) {
  constexpr double kLower = 1, kUpper = 5, kSquaredNorm = 40;
  VariableSet x("x", 4);
  x.lower.setConstant(kLower);
  x.upper.setConstant(kUpper);
  x.initial << 1, 5, 5, 1;
  const VariableId id = problem.add_variables(std::move(x));
  problem.add_cost(std::make_unique<Hs071Cost>(id));
  problem.add_constraint(std::make_unique<Hs071ProductConstraint>(id));
  problem.add_constraint(std::make_unique<SquaredNormConstraint>("hs071_norm", id, kSquaredNorm, kSquaredNorm));
}

// Pendulum ----------------------------------------------------------------------------------------------------------
namespace {
constexpr double kGravityOverLength_per_s2 = 9.81;  // g / l with l = 1 m
constexpr double kDamping_per_s = 0.1;              // b
constexpr int kRowsPerKnot = 2;
}  // namespace

PendulumDynamics::PendulumDynamics(VariableId theta, VariableId omega, VariableId u, double dt_s)
    : KnotConstraint("pendulum_dynamics", u.size, kRowsPerKnot), theta_(theta), omega_(omega), u_(u), dt_s_(dt_s) {
  for (int k = 0; k < num_knots(); ++k) {
    knot_rows(theta, k).declare(0, k);
    knot_rows(theta, k).declare(0, k + 1);
    knot_rows(theta, k).declare(1, k + 1);
    knot_rows(omega, k).declare(0, k + 1);
    knot_rows(omega, k).declare(1, k);
    knot_rows(omega, k).declare(1, k + 1);
    knot_rows(u, k).declare(1, k);
    declare_hessian(theta, theta).declare(k + 1, k + 1);
  }
}

void PendulumDynamics::knot_values(int k, const VariableValues& v, Eigen::Ref<Eigen::VectorXd> g_k) const {
  const auto theta = v[theta_];
  const auto omega = v[omega_];
  const auto u = v[u_];
  g_k[0] = theta[k + 1] - theta[k] - dt_s_ * omega[k + 1];
  g_k[1] = omega[k + 1] - omega[k] -
           dt_s_ * (-kGravityOverLength_per_s2 * std::sin(theta[k + 1]) - kDamping_per_s * omega[k + 1] + u[k]);
}

void PendulumDynamics::knot_jacobian(int k, const VariableValues& v, KnotJacobian& jacobian_k) const {
  const auto theta = v[theta_];
  KnotRows d_theta = jacobian_k(theta_);
  d_theta.at(0, k) = -1;
  d_theta.at(0, k + 1) = 1;
  d_theta.at(1, k + 1) = dt_s_ * kGravityOverLength_per_s2 * std::cos(theta[k + 1]);
  KnotRows d_omega = jacobian_k(omega_);
  d_omega.at(0, k + 1) = -dt_s_;
  d_omega.at(1, k) = -1;
  d_omega.at(1, k + 1) = 1 + dt_s_ * kDamping_per_s;
  jacobian_k(u_).at(1, k) = -dt_s_;
}

void PendulumDynamics::knot_hessian(int k, const VariableValues& v, Eigen::Ref<const Eigen::VectorXd> multipliers_k,
                                    BlockSet& hessian) const {
  const auto theta = v[theta_];
  hessian(theta_, theta_).at(k + 1, k + 1) +=
      -multipliers_k[1] * dt_s_ * kGravityOverLength_per_s2 * std::sin(theta[k + 1]);
}

void add_pendulum_swing_up(Problem& problem, int knots, double duration_s, double max_torque) {
  VariableSet theta("theta", knots), omega("omega", knots), u("u", knots - 1);
  theta.initial = Eigen::VectorXd::LinSpaced(knots, 0, std::numbers::pi);
  // Boundary conditions as fixed bounds: hanging at rest at knot 0, upright at rest at the last knot.
  theta.lower[0] = theta.upper[0] = 0;
  theta.lower[knots - 1] = theta.upper[knots - 1] = std::numbers::pi;
  omega.lower[0] = omega.upper[0] = 0;
  omega.lower[knots - 1] = omega.upper[knots - 1] = 0;
  u.lower.setConstant(-max_torque);
  u.upper.setConstant(max_torque);
  const VariableId theta_id = problem.add_variables(std::move(theta));
  const VariableId omega_id = problem.add_variables(std::move(omega));
  const VariableId u_id = problem.add_variables(std::move(u));
  problem.add_constraint(
      std::make_unique<PendulumDynamics>(theta_id, omega_id, u_id, duration_s / static_cast<double>(knots - 1)));
  problem.add_cost(std::make_unique<DistanceCost>(u_id, Eigen::VectorXd::Zero(knots - 1)));
}

}  // namespace aakd::test
