#include "optimizer/derivative_check.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "optimizer/nlp_detail.hpp"

namespace aakd {
namespace {

using Mask = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>;

double step(const DerivativeCheckOptions& options, double x_j) {
  return options.relative_step * std::max(1.0, std::abs(x_j));
}

/// Analytic Jacobian of one constraint, dense rows × n, with the declared pattern in `declared`.
Eigen::MatrixXd dense_jacobian(const Problem& problem, const ConstraintSet& constraint, const Eigen::VectorXd& x,
                               Mask* declared = nullptr) {
  BlockSet blocks = constraint.jacobian_blocks();  // a copy: checking leaves the term untouched
  blocks.set_zero();
  constraint.jacobian(problem.view(x.data()), blocks);
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(constraint.num_rows(), problem.num_variables());
  if (declared) *declared = Mask::Constant(constraint.num_rows(), problem.num_variables(), false);
  for (const auto& entry : blocks.entries()) {
    const int col0 = problem.variable_offset(entry.col_var);
    for (int e = 0; e < entry.block.nonzeros(); ++e) {
      jacobian(entry.block.row_of(e), col0 + entry.block.col_of(e)) = entry.block.values()[e];
      if (declared) (*declared)(entry.block.row_of(e), col0 + entry.block.col_of(e)) = true;
    }
  }
  return jacobian;
}

Eigen::VectorXd dense_gradient(const Problem& problem, const Cost& cost, const Eigen::VectorXd& x) {
  GradientBlocks blocks = cost.gradient_blocks();
  blocks.set_zero();
  cost.gradient(problem.view(x.data()), blocks);
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(problem.num_variables());
  for (const auto& [id, g] : blocks.entries()) gradient.segment(problem.variable_offset(id), id.size) = g;
  return gradient;
}

/// The global indices of every variable in the given sets, sorted.
std::vector<int> variables_of(const Problem& problem, const std::vector<VariableId>& sets) {
  std::vector<int> indices;
  for (const VariableId id : sets)
    for (int i = 0; i < id.size; ++i) indices.push_back(problem.variable_offset(id) + i);
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  return indices;
}

/// Analytic Hessian blocks (lower triangle) scattered into a dense symmetric matrix over `variables`.
Eigen::MatrixXd dense_hessian(const Problem& problem, const BlockSet& blocks, const std::vector<int>& variables,
                              Mask& declared) {
  std::vector<int> local(static_cast<std::size_t>(problem.num_variables()), -1);
  for (std::size_t i = 0; i < variables.size(); ++i) local[static_cast<std::size_t>(variables[i])] = static_cast<int>(i);
  const auto n = static_cast<Eigen::Index>(variables.size());
  Eigen::MatrixXd hessian = Eigen::MatrixXd::Zero(n, n);
  declared = Mask::Constant(n, n, false);
  for (const auto& entry : blocks.entries()) {
    const int row0 = problem.variable_offset(entry.row_var);
    const int col0 = problem.variable_offset(entry.col_var);
    for (int e = 0; e < entry.block.nonzeros(); ++e) {
      const int i = local[static_cast<std::size_t>(row0 + entry.block.row_of(e))];
      const int j = local[static_cast<std::size_t>(col0 + entry.block.col_of(e))];
      const double v = entry.block.values()[e];
      hessian(i, j) += v;
      if (i != j) hessian(j, i) += v;
      declared(i, j) = declared(j, i) = true;
    }
  }
  return hessian;
}

/// Compares analytic and numeric entry by entry and fills the report. scale: |value_i| per row.
void compare(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& numeric, const Mask& declared,
             const Eigen::VectorXd& scale, const DerivativeCheckOptions& options,
             const std::function<int(Eigen::Index)>& row_of, const std::function<int(Eigen::Index)>& column_of,
             DerivativeReport& report) {
  for (Eigen::Index i = 0; i < analytic.rows(); ++i) {
    for (Eigen::Index j = 0; j < analytic.cols(); ++j) {
      const double a = analytic(i, j);
      const double n = numeric(i, j);
      const double tolerance = options.absolute_tolerance * std::max(1.0, std::abs(scale[i])) +
                               options.relative_tolerance * std::max(std::abs(a), std::abs(n));
      const double ratio = std::isfinite(a) && std::isfinite(n) ? std::abs(a - n) / tolerance : kUnbounded;
      ++report.entries_checked;
      if (ratio > 1) {
        ++report.failures;
        if (!declared(i, j)) ++report.undeclared_nonzeros;
      }
      if (report.entries_checked == 1 || ratio > report.worst.error_ratio)
        report.worst = {row_of(i), column_of(j), a, n, ratio, declared(i, j)};
    }
  }
}

std::string row_words(const ConstraintSet& constraint, int row) {
  std::string text = "row " + std::to_string(row);
  const int knot = constraint.knot_of_row(row);
  if (knot != kNoKnot) text += " (knot " + std::to_string(knot) + ")";
  return text;
}

std::vector<VariableId> jacobian_sets(const ConstraintSet& constraint) {
  std::vector<VariableId> sets;
  for (const auto& entry : constraint.jacobian_blocks().entries()) sets.push_back(entry.col_var);
  for (const auto& entry : constraint.hessian_blocks().entries()) {
    sets.push_back(entry.row_var);
    sets.push_back(entry.col_var);
  }
  return sets;
}

std::vector<VariableId> gradient_sets(const Cost& cost) {
  std::vector<VariableId> sets;
  for (const auto& [id, g] : cost.gradient_blocks().entries()) sets.push_back(id);
  for (const auto& entry : cost.hessian_blocks().entries()) {
    sets.push_back(entry.row_var);
    sets.push_back(entry.col_var);
  }
  return sets;
}

/// Hessian check shared by constraints and costs: `first_derivative(x)` is the analytic gradient of the scalar whose
/// Hessian `blocks` holds (dim n).
DerivativeReport check_hessian_of(const Problem& problem, const BlockSet& blocks, const std::vector<int>& variables,
                                  const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& first_derivative,
                                  const Eigen::VectorXd& x, const DerivativeCheckOptions& options,
                                  DerivativeReport report) {
  report.derivative = "hessian";
  Mask declared;
  const Eigen::MatrixXd analytic = dense_hessian(problem, blocks, variables, declared);
  const auto n = static_cast<Eigen::Index>(variables.size());
  Eigen::MatrixXd numeric(n, n);
  const Eigen::VectorXd at_x = first_derivative(x);
  Eigen::VectorXd scale(n);
  for (Eigen::Index i = 0; i < n; ++i) scale[i] = at_x[variables[static_cast<std::size_t>(i)]];
  Eigen::VectorXd xp = x;
  for (Eigen::Index j = 0; j < n; ++j) {
    const int v = variables[static_cast<std::size_t>(j)];
    const double h = step(options, x[v]);
    xp[v] = x[v] + h;
    const Eigen::VectorXd plus = first_derivative(xp);
    xp[v] = x[v] - h;
    const Eigen::VectorXd minus = first_derivative(xp);
    xp[v] = x[v];
    for (Eigen::Index i = 0; i < n; ++i) {
      const int u = variables[static_cast<std::size_t>(i)];
      numeric(i, j) = (plus[u] - minus[u]) / (2 * h);
    }
  }
  const auto global = [&](Eigen::Index i) { return variables[static_cast<std::size_t>(i)]; };
  compare(analytic, numeric, declared, scale, options, global, global, report);
  if (report.entries_checked > 0)
    report.worst_where = problem.describe_variable(report.worst.row) + ", " +
                         problem.describe_variable(report.worst.column);
  return report;
}

}  // namespace

std::string DerivativeReport::summary() const {
  std::string text = term + " " + derivative + ": " + (passed() ? "ok" : "FAILED") + ", " +
                     std::to_string(entries_checked) + " entries checked, " + std::to_string(failures) +
                     " above tolerance (" + std::to_string(undeclared_nonzeros) + " outside the declared pattern)";
  if (entries_checked > 0)
    text += "; worst at " + worst_where + ": analytic " + nlp_detail::number(worst.analytic) + ", numeric " +
            nlp_detail::number(worst.numeric) + " (" + nlp_detail::number(worst.error_ratio) + " x tolerance" +
            (worst.declared ? "" : ", not declared") + ")";
  return text;
}

DerivativeReport check_jacobian(const Problem& problem, const ConstraintSet& constraint, const Eigen::VectorXd& x,
                                const DerivativeCheckOptions& options) {
  DerivativeReport report;
  report.term = "constraint '" + constraint.name() + "'";
  report.derivative = "jacobian";
  const VariableValues view = problem.view(x.data());
  const int m = constraint.num_rows();
  Mask declared;
  const Eigen::MatrixXd analytic = dense_jacobian(problem, constraint, x, &declared);
  Eigen::VectorXd g(m), plus(m), minus(m);
  constraint.values(view, g);
  Eigen::MatrixXd numeric(m, problem.num_variables());
  Eigen::VectorXd xp = x;
  for (int j = 0; j < problem.num_variables(); ++j) {
    const double h = step(options, x[j]);
    xp[j] = x[j] + h;
    constraint.values(problem.view(xp.data()), plus);
    xp[j] = x[j] - h;
    constraint.values(problem.view(xp.data()), minus);
    xp[j] = x[j];
    numeric.col(j) = (plus - minus) / (2 * h);
  }
  compare(analytic, numeric, declared, g, options, [](Eigen::Index i) { return static_cast<int>(i); },
          [](Eigen::Index j) { return static_cast<int>(j); }, report);
  if (report.entries_checked > 0)
    report.worst_where = row_words(constraint, report.worst.row) + ", " + problem.describe_variable(report.worst.column);
  return report;
}

DerivativeReport check_gradient(const Problem& problem, const Cost& cost, const Eigen::VectorXd& x,
                                const DerivativeCheckOptions& options) {
  DerivativeReport report;
  report.term = "cost '" + cost.name() + "'";
  report.derivative = "gradient";
  const int n = problem.num_variables();
  const Eigen::MatrixXd analytic = dense_gradient(problem, cost, x).transpose();
  Mask declared = Mask::Constant(1, n, false);
  for (const int v : variables_of(problem, gradient_sets(cost))) declared(0, v) = true;
  Eigen::MatrixXd numeric(1, n);
  Eigen::VectorXd xp = x;
  for (int j = 0; j < n; ++j) {
    const double h = step(options, x[j]);
    xp[j] = x[j] + h;
    const double plus = cost.value(problem.view(xp.data()));
    xp[j] = x[j] - h;
    const double minus = cost.value(problem.view(xp.data()));
    xp[j] = x[j];
    numeric(0, j) = (plus - minus) / (2 * h);
  }
  const Eigen::VectorXd scale = Eigen::VectorXd::Constant(1, cost.value(problem.view(x.data())));
  compare(analytic, numeric, declared, scale, options, [](Eigen::Index) { return 0; },
          [](Eigen::Index j) { return static_cast<int>(j); }, report);
  if (report.entries_checked > 0) report.worst_where = problem.describe_variable(report.worst.column);
  return report;
}

DerivativeReport check_hessian(const Problem& problem, const ConstraintSet& constraint, const Eigen::VectorXd& x,
                               const DerivativeCheckOptions& options) {
  std::mt19937 random(options.multiplier_seed);
  std::uniform_real_distribution<double> uniform(0.5, 1.5);  // nonzero, unequal weights: no row can cancel another
  Eigen::VectorXd lambda(constraint.num_rows());
  for (Eigen::Index i = 0; i < lambda.size(); ++i) lambda[i] = uniform(random);

  BlockSet blocks = constraint.hessian_blocks();
  blocks.set_zero();
  if (constraint.provides_hessian()) constraint.hessian(problem.view(x.data()), lambda, blocks);
  DerivativeReport report;
  report.term = "constraint '" + constraint.name() + "'";
  return check_hessian_of(
      problem, blocks, variables_of(problem, jacobian_sets(constraint)),
      [&](const Eigen::VectorXd& at) -> Eigen::VectorXd {
        return dense_jacobian(problem, constraint, at).transpose() * lambda;
      },
      x, options, report);
}

DerivativeReport check_hessian(const Problem& problem, const Cost& cost, const Eigen::VectorXd& x,
                               const DerivativeCheckOptions& options) {
  constexpr double kUnitWeight = 1.0;
  BlockSet blocks = cost.hessian_blocks();
  blocks.set_zero();
  if (cost.provides_hessian()) cost.hessian(problem.view(x.data()), kUnitWeight, blocks);
  DerivativeReport report;
  report.term = "cost '" + cost.name() + "'";
  return check_hessian_of(
      problem, blocks, variables_of(problem, gradient_sets(cost)),
      [&](const Eigen::VectorXd& at) { return dense_gradient(problem, cost, at); }, x, options, report);
}

std::vector<DerivativeReport> check_derivatives(const Problem& problem, const Eigen::VectorXd& x,
                                                const DerivativeCheckOptions& options) {
  std::vector<DerivativeReport> reports;
  for (const auto& constraint : problem.constraints()) {
    reports.push_back(check_jacobian(problem, *constraint, x, options));
    if (options.check_hessians && constraint->provides_hessian())
      reports.push_back(check_hessian(problem, *constraint, x, options));
  }
  for (const auto& cost : problem.costs()) {
    reports.push_back(check_gradient(problem, *cost, x, options));
    if (options.check_hessians && cost->provides_hessian()) reports.push_back(check_hessian(problem, *cost, x, options));
  }
  return reports;
}

}  // namespace aakd
