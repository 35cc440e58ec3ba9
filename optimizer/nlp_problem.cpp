#include "optimizer/nlp_problem.hpp"

#include <algorithm>
#include <cmath>

#include "optimizer/nlp_detail.hpp"

namespace aakd {

using nlp_detail::demand;

VariableId Problem::add_variables(VariableSet set) {
  const auto size = set.lower.size();
  demand(!set.name.empty(), [] { return std::string("a variable set needs a name"); });
  demand(set.upper.size() == size && set.initial.size() == size, [&] {
    return "variable set '" + set.name + "': lower, upper and initial have sizes " + std::to_string(size) + ", " +
           std::to_string(set.upper.size()) + ", " + std::to_string(set.initial.size());
  });
  for (const auto& other : variable_sets_)
    demand(other.name != set.name, [&] { return "variable set '" + set.name + "' added twice"; });
  for (Eigen::Index i = 0; i < size; ++i) {
    demand(set.lower[i] <= set.upper[i] && std::isfinite(set.initial[i]), [&] {
      return "variable set '" + set.name + "'[" + std::to_string(i) + "]: needs lower <= upper and a finite "
             "initial value, got [" + nlp_detail::number(set.lower[i]) + ", " + nlp_detail::number(set.upper[i]) +
             "], initial " + nlp_detail::number(set.initial[i]);
    });
  }
  const VariableId id{static_cast<int>(variable_sets_.size()), static_cast<int>(size)};
  variable_offsets_.push_back(num_variables_);
  num_variables_ += id.size;
  variable_sets_.push_back(std::move(set));
  return id;
}

VariableId Problem::variable_id(const std::string& name) const {
  for (std::size_t i = 0; i < variable_sets_.size(); ++i)
    if (variable_sets_[i].name == name)
      return {static_cast<int>(i), static_cast<int>(variable_sets_[i].lower.size())};
  nlp_detail::fail("no variable set named '" + name + "'");
}

void Problem::require_own_variable(const std::string& term, VariableId id) const {
  demand(id.index >= 0 && id.index < static_cast<int>(variable_sets_.size()) &&
             variable_sets_[static_cast<std::size_t>(id.index)].lower.size() == id.size,
         [&] {
           return "term '" + term + "' refers to variable set #" + std::to_string(id.index) + " of size " +
                  std::to_string(id.size) + ", which is not a variable set of this problem";
         });
}

void Problem::add_hessian_pattern(Term& term, std::vector<int>& targets) {
  for (auto& entry : term.hessian_blocks().entries()) {
    require_own_variable(term.name(), entry.row_var);
    require_own_variable(term.name(), entry.col_var);
    entry.block.freeze();
    const int row0 = variable_offset(entry.row_var);
    const int col0 = variable_offset(entry.col_var);
    for (int e = 0; e < entry.block.nonzeros(); ++e) {
      const int local_row = entry.block.row_of(e);
      const int local_col = entry.block.col_of(e);
      demand(!(entry.row_var == entry.col_var) || local_row >= local_col, [&] {
        return "term '" + term.name() + "': Hessian block of '" +
               variable_sets_[static_cast<std::size_t>(entry.row_var.index)].name + "' declares (" +
               std::to_string(local_row) + ", " + std::to_string(local_col) +
               ") above the diagonal; declare the lower triangle only";
      });
      // Lower triangle of the global matrix: an off-diagonal block above the diagonal lands transposed.
      const int row = std::max(row0 + local_row, col0 + local_col);
      const int col = std::min(row0 + local_row, col0 + local_col);
      const auto [it, inserted] = hessian_index_.try_emplace({row, col}, static_cast<int>(hessian_rows_.size()));
      if (inserted) {
        hessian_rows_.push_back(row);
        hessian_cols_.push_back(col);
      }
      targets.push_back(it->second);
    }
  }
}

ConstraintSet& Problem::add_constraint(std::unique_ptr<ConstraintSet> constraint) {
  demand(constraint != nullptr, [] { return std::string("null constraint"); });
  for (const auto& other : constraints_)
    demand(other->name() != constraint->name(),
           [&] { return "two constraint sets named '" + constraint->name() + "' (rows would be ambiguous)"; });
  const int row0 = num_rows_;
  jacobian_offsets_.push_back(static_cast<int>(jacobian_rows_.size()));
  for (auto& entry : constraint->jacobian_blocks().entries()) {
    require_own_variable(constraint->name(), entry.col_var);
    entry.block.freeze();
    const int col0 = variable_offset(entry.col_var);
    for (int e = 0; e < entry.block.nonzeros(); ++e) {
      jacobian_rows_.push_back(row0 + entry.block.row_of(e));
      jacobian_cols_.push_back(col0 + entry.block.col_of(e));
    }
  }
  constraint_hessian_targets_.emplace_back();
  add_hessian_pattern(*constraint, constraint_hessian_targets_.back());
  row_offsets_.push_back(row0);
  num_rows_ += constraint->num_rows();
  constraints_.push_back(std::move(constraint));
  return *constraints_.back();
}

Cost& Problem::add_cost(std::unique_ptr<Cost> cost) {
  demand(cost != nullptr, [] { return std::string("null cost"); });
  for (const auto& [id, g] : cost->gradient_blocks().entries()) require_own_variable(cost->name(), id);
  cost_hessian_targets_.emplace_back();
  add_hessian_pattern(*cost, cost_hessian_targets_.back());
  costs_.push_back(std::move(cost));
  return *costs_.back();
}

RowLocation Problem::locate_row(int row) const {
  demand(row >= 0 && row < num_rows_, [&] { return "constraint row " + std::to_string(row) + " out of range"; });
  const auto it = std::upper_bound(row_offsets_.begin(), row_offsets_.end(), row);
  const int c = static_cast<int>(it - row_offsets_.begin()) - 1;
  const int local = row - row_offsets_[static_cast<std::size_t>(c)];
  return {c, local, constraints_[static_cast<std::size_t>(c)]->knot_of_row(local)};
}

bool Problem::provides_hessian() const { return first_term_without_hessian().empty(); }

std::string Problem::first_term_without_hessian() const {
  for (const auto& c : constraints_)
    if (!c->provides_hessian()) return "constraint '" + c->name() + "'";
  for (const auto& c : costs_)
    if (!c->provides_hessian()) return "cost '" + c->name() + "'";
  return {};
}

void Problem::variable_bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const {
  for (std::size_t i = 0; i < variable_sets_.size(); ++i) {
    const auto& set = variable_sets_[i];
    lower.segment(variable_offsets_[i], set.lower.size()) = set.lower;
    upper.segment(variable_offsets_[i], set.upper.size()) = set.upper;
  }
}

Eigen::VectorXd Problem::initial_point() const {
  Eigen::VectorXd x(num_variables_);
  for (std::size_t i = 0; i < variable_sets_.size(); ++i)
    x.segment(variable_offsets_[i], variable_sets_[i].initial.size()) = variable_sets_[i].initial;
  return x;
}

void Problem::set_initial_point(const Eigen::VectorXd& x) {
  demand(x.size() == num_variables_, [&] {
    return "set_initial_point: expected " + std::to_string(num_variables_) + " values, got " + std::to_string(x.size());
  });
  for (std::size_t i = 0; i < variable_sets_.size(); ++i)
    variable_sets_[i].initial = x.segment(variable_offsets_[i], variable_sets_[i].initial.size());
}

void Problem::constraint_bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const {
  for (std::size_t c = 0; c < constraints_.size(); ++c) {
    const int rows = constraints_[c]->num_rows();
    constraints_[c]->bounds(lower.segment(row_offsets_[c], rows), upper.segment(row_offsets_[c], rows));
  }
}

double Problem::objective(const double* x) const {
  const VariableValues values = view(x);
  double f = 0;
  for (const auto& cost : costs_) f += cost->value(values);
  return f;
}

void Problem::objective_gradient(const double* x, Eigen::Ref<Eigen::VectorXd> gradient) {
  const VariableValues values = view(x);
  gradient.setZero();
  for (auto& cost : costs_) {
    cost->gradient_blocks().set_zero();
    cost->gradient(values, cost->gradient_blocks());
    for (const auto& [id, g] : cost->gradient_blocks().entries()) gradient.segment(variable_offset(id), id.size) += g;
  }
}

Problem::~Problem() = default;

void Problem::set_threads(int threads) {
  demand(threads >= 1, [&] { return "set_threads: " + std::to_string(threads) + " threads (at least 1)"; });
  // One term runs on one thread at a time: threads beyond the term count would only wait.
  const int useful = std::min(threads, static_cast<int>(constraints_.size() + costs_.size()));
  workers_ = useful > 1 ? std::make_unique<WorkerPool>(useful) : nullptr;
}

void Problem::for_each_term(int count, const std::function<void(int)>& task) const {
  if (workers_) {
    workers_->run(count, task);
  } else {
    for (int i = 0; i < count; ++i) task(i);
  }
}

void Problem::constraint_values(const double* x, Eigen::Ref<Eigen::VectorXd> g) const {
  const VariableValues values = view(x);
  for_each_term(static_cast<int>(constraints_.size()), [&](int c) {
    const auto& constraint = *constraints_[static_cast<std::size_t>(c)];
    constraint.values(values, g.segment(row_offsets_[static_cast<std::size_t>(c)], constraint.num_rows()));
  });
}

void Problem::jacobian_values(const double* x, Eigen::Ref<Eigen::VectorXd> values) {
  const VariableValues variables = view(x);
  for_each_term(static_cast<int>(constraints_.size()), [&](int c) {
    auto& constraint = *constraints_[static_cast<std::size_t>(c)];
    constraint.jacobian_blocks().set_zero();
    constraint.jacobian(variables, constraint.jacobian_blocks());
    Eigen::Index e = jacobian_offsets_[static_cast<std::size_t>(c)];
    for (const auto& entry : constraint.jacobian_blocks().entries()) {
      values.segment(e, entry.block.nonzeros()) = entry.block.values();
      e += entry.block.nonzeros();
    }
  });
}

void Problem::hessian_values(const double* x, double objective_weight, const double* multipliers,
                             Eigen::Ref<Eigen::VectorXd> values) {
  demand(provides_hessian(),
         [&] { return first_term_without_hessian() + " provides no Hessian; use a limited-memory approximation"; });
  const VariableValues variables = view(x);
  values.setZero();
  const auto scatter = [&](Term& term, const std::vector<int>& targets) {
    std::size_t t = 0;
    for (const auto& entry : term.hessian_blocks().entries())
      for (int e = 0; e < entry.block.nonzeros(); ++e) values[targets[t++]] += entry.block.values()[e];
  };
  // Each term fills its own blocks (side by side on the workers), then they are summed in one fixed order.
  const int n_constraints = static_cast<int>(constraints_.size());
  for_each_term(n_constraints + static_cast<int>(costs_.size()), [&](int t) {
    if (t < n_constraints) {
      auto& constraint = *constraints_[static_cast<std::size_t>(t)];
      if (constraint.hessian_blocks().entries().empty()) return;  // linear: zero Hessian
      constraint.hessian_blocks().set_zero();
      const Eigen::Map<const Eigen::VectorXd> lambda(multipliers + row_offsets_[static_cast<std::size_t>(t)],
                                                     constraint.num_rows());
      constraint.hessian(variables, lambda, constraint.hessian_blocks());
    } else {
      auto& cost = *costs_[static_cast<std::size_t>(t - n_constraints)];
      if (cost.hessian_blocks().entries().empty()) return;
      cost.hessian_blocks().set_zero();
      cost.hessian(variables, objective_weight, cost.hessian_blocks());
    }
  });
  for (std::size_t c = 0; c < constraints_.size(); ++c) scatter(*constraints_[c], constraint_hessian_targets_[c]);
  for (std::size_t c = 0; c < costs_.size(); ++c) scatter(*costs_[c], cost_hessian_targets_[c]);
}

ConstraintViolation Problem::worst_violation(const Eigen::VectorXd& g) const {
  demand(g.size() == num_rows_, [&] { return "worst_violation: g has " + std::to_string(g.size()) + " rows"; });
  Eigen::VectorXd lower(num_rows_), upper(num_rows_);
  constraint_bounds(lower, upper);
  ConstraintViolation worst;
  int worst_row = -1;
  for (int i = 0; i < num_rows_; ++i) {
    // NaN counts as the worst possible violation: it must never hide behind a finite one.
    const double v = std::isnan(g[i]) ? kUnbounded : std::max({lower[i] - g[i], g[i] - upper[i], 0.0});
    if (worst_row < 0 || v > worst.violation) {
      worst.violation = v;
      worst_row = i;
    }
  }
  if (worst_row >= 0) {
    const RowLocation where = locate_row(worst_row);
    worst.constraint_set = constraints_[static_cast<std::size_t>(where.constraint)]->name();
    worst.row = where.row;
    worst.knot = where.knot;
  }
  return worst;
}

std::string Problem::describe_row(int row) const {
  const RowLocation where = locate_row(row);
  std::string text = "constraint '" + constraints_[static_cast<std::size_t>(where.constraint)]->name() + "' row " +
                     std::to_string(where.row);
  if (where.knot != kNoKnot) text += " (knot " + std::to_string(where.knot) + ")";
  return text;
}

std::string Problem::describe_variable(int variable) const {
  demand(variable >= 0 && variable < num_variables_,
         [&] { return "variable " + std::to_string(variable) + " out of range"; });
  const auto it = std::upper_bound(variable_offsets_.begin(), variable_offsets_.end(), variable);
  const std::size_t set = static_cast<std::size_t>(it - variable_offsets_.begin()) - 1;
  return variable_sets_[set].name + "[" + std::to_string(variable - variable_offsets_[set]) + "]";
}

}  // namespace aakd
