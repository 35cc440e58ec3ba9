#pragma once
/// Problem: variable sets, constraint sets and costs stacked into one sparse NLP
///   min Σ costs(x)  s.t.  lower_g <= g(x) <= upper_g,  lower_x <= x <= upper_x.
/// The layout (variable offsets, constraint rows, the global Jacobian and lower-triangle Hessian patterns) is
/// built incrementally as terms are added, and is fixed from then on. Solvers (ipopt_solver.hpp) and the derivative
/// checker (derivative_check.hpp) talk to this class only.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "optimizer/nlp.hpp"
#include "optimizer/worker_pool.hpp"

namespace aakd {

/// Where a global constraint row comes from.
struct RowLocation {
  int constraint = -1;  ///< index into constraints()
  int row = -1;         ///< row within that constraint set
  int knot = kNoKnot;   ///< knot of that row, kNoKnot when not sampled per knot
};

/// The most violated constraint row at a point.
struct ConstraintViolation {
  std::string constraint_set;  ///< name of the set; empty when the problem has no constraints
  int row = -1;                ///< row within the set
  int knot = kNoKnot;
  double violation = 0;        ///< max(lower - g, g - upper, 0), in the constraint's units
};

class Problem {
 public:
  Problem() = default;
  ~Problem();
  Problem(const Problem&) = delete;
  Problem& operator=(const Problem&) = delete;

  /// Adds a variable set: its name must be unique and non-empty, its vectors of one size, lower <= upper.
  VariableId add_variables(VariableSet set);
  /// Adds a constraint set: freezes its patterns and checks every block refers to this problem's variables.
  ConstraintSet& add_constraint(std::unique_ptr<ConstraintSet> constraint);
  Cost& add_cost(std::unique_ptr<Cost> cost);
  /// Evaluates the terms' values, Jacobians and Hessians on this many threads (the caller's included; 1, the
  /// default, starts none; at most one per term added so far). The terms share nothing mutable, so each runs on one
  /// thread at a time; the results are the same to the bit whatever the count.
  void set_threads(int threads);
  int threads() const { return workers_ ? workers_->threads() : 1; }

  int num_variables() const { return num_variables_; }
  int num_constraints() const { return num_rows_; }
  const std::vector<VariableSet>& variable_sets() const { return variable_sets_; }
  VariableId variable_id(const std::string& name) const;  ///< throws InternalError for an unknown name
  int variable_offset(VariableId id) const { return variable_offsets_[static_cast<std::size_t>(id.index)]; }
  const std::vector<std::unique_ptr<ConstraintSet>>& constraints() const { return constraints_; }
  const std::vector<std::unique_ptr<Cost>>& costs() const { return costs_; }
  int row_offset(int constraint) const { return row_offsets_[static_cast<std::size_t>(constraint)]; }
  RowLocation locate_row(int row) const;
  /// True when every term provides a Hessian (an exact-Hessian solve is possible).
  bool provides_hessian() const;
  /// The first term without a Hessian (for error messages), empty when provides_hessian().
  std::string first_term_without_hessian() const;

  VariableValues view(const double* x) const { return {x, variable_offsets_}; }

  // Assembled NLP (dimensions: n = num_variables(), m = num_constraints()).
  void variable_bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const;
  Eigen::VectorXd initial_point() const;
  /// Replaces the variable sets' initial values (a warm start from an earlier solution); dim num_variables().
  void set_initial_point(const Eigen::VectorXd& x);
  void constraint_bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const;
  double objective(const double* x) const;
  void objective_gradient(const double* x, Eigen::Ref<Eigen::VectorXd> gradient);
  void constraint_values(const double* x, Eigen::Ref<Eigen::VectorXd> g) const;
  /// Jacobian triplets: entry e is (jacobian_rows()[e], jacobian_cols()[e]).
  const std::vector<int>& jacobian_rows() const { return jacobian_rows_; }
  const std::vector<int>& jacobian_cols() const { return jacobian_cols_; }
  void jacobian_values(const double* x, Eigen::Ref<Eigen::VectorXd> values);
  /// Lower-triangle (row >= col) pattern of the Lagrangian Hessian: the union of all terms' blocks.
  const std::vector<int>& hessian_rows() const { return hessian_rows_; }
  const std::vector<int>& hessian_cols() const { return hessian_cols_; }
  /// ∇²(objective_weight · f + Σ multipliers_i g_i); requires provides_hessian(). multipliers: dim m.
  void hessian_values(const double* x, double objective_weight, const double* multipliers,
                      Eigen::Ref<Eigen::VectorXd> values);

  /// The worst constraint row at x (g already evaluated at x; dim m).
  ConstraintViolation worst_violation(const Eigen::VectorXd& g) const;
  /// "set 'name' row r (knot k)" for row r of the global constraint vector.
  std::string describe_row(int row) const;
  /// "name[i]" for global variable i.
  std::string describe_variable(int variable) const;

 private:
  void add_hessian_pattern(Term& term, std::vector<int>& targets);
  /// Runs task(i) for each term index i < count, on the workers when there are any. In the order the terms were
  /// added: ordered dearest first by their timings, the front flip solved no faster (10.4–10.7 s both ways).
  void for_each_term(int count, const std::function<void(int)>& task) const;
  void require_own_variable(const std::string& term, VariableId id) const;

  std::vector<VariableSet> variable_sets_;
  std::vector<int> variable_offsets_;
  int num_variables_ = 0;

  std::vector<std::unique_ptr<ConstraintSet>> constraints_;
  std::vector<int> row_offsets_;
  int num_rows_ = 0;
  std::vector<int> jacobian_rows_;
  std::vector<int> jacobian_cols_;

  std::vector<std::unique_ptr<Cost>> costs_;

  // Hessian: global lower-triangle pattern, and for each term the global entry of each of its nonzeros, in the
  // order of its blocks' nonzeros.
  std::vector<int> hessian_rows_;
  std::vector<int> hessian_cols_;
  std::map<std::pair<int, int>, int> hessian_index_;  // (row, col) -> entry
  std::vector<std::vector<int>> constraint_hessian_targets_;
  std::vector<std::vector<int>> cost_hessian_targets_;

  std::vector<int> jacobian_offsets_;  // per constraint set: its first entry in the global Jacobian values
  std::unique_ptr<WorkerPool> workers_;
};

}  // namespace aakd
