#include "optimizer/nlp.hpp"

#include <algorithm>

#include "optimizer/nlp_detail.hpp"

namespace aakd {

using nlp_detail::demand;
using nlp_detail::fail;

VariableSet::VariableSet(std::string name_, int size)
    : name(std::move(name_)),
      lower(Eigen::VectorXd::Constant(size, -kUnbounded)),
      upper(Eigen::VectorXd::Constant(size, kUnbounded)),
      initial(Eigen::VectorXd::Zero(size)) {
  demand(size >= 0, [&] { return "variable set '" + name + "': negative size " + std::to_string(size); });
}

// ---------------------------------------------------------------------------------------------------------------
SparseBlock::SparseBlock(int rows, int cols) : rows_(rows), cols_(cols) {
  demand(rows >= 0 && cols >= 0, [&] {
    return "sparse block of negative size " + std::to_string(rows) + " x " + std::to_string(cols);
  });
}

void SparseBlock::require_in_range(int row, int col) const {
  demand(row >= 0 && row < rows_ && col >= 0 && col < cols_, [&] {
    return "entry (" + std::to_string(row) + ", " + std::to_string(col) + ") outside a " + std::to_string(rows_) +
           " x " + std::to_string(cols_) + " block";
  });
}

void SparseBlock::declare(int row, int col) {
  demand(!frozen_, [] { return "sparsity pattern declared after the term was added to a problem"; });
  require_in_range(row, col);
  declared_.emplace_back(row, col);
}

void SparseBlock::declare_dense(int row0, int col0, int rows, int cols) {
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) declare(row0 + i, col0 + j);
}

void SparseBlock::declare_diagonal(int row0, int col0, int n) {
  for (int i = 0; i < n; ++i) declare(row0 + i, col0 + i);
}

void SparseBlock::freeze() {
  if (frozen_) return;
  std::sort(declared_.begin(), declared_.end());
  declared_.erase(std::unique(declared_.begin(), declared_.end()), declared_.end());
  row_start_.assign(static_cast<std::size_t>(rows_) + 1, 0);
  rows_of_.reserve(declared_.size());
  cols_of_.reserve(declared_.size());
  for (const auto& [row, col] : declared_) {
    ++row_start_[static_cast<std::size_t>(row) + 1];
    rows_of_.push_back(row);
    cols_of_.push_back(col);
  }
  for (std::size_t r = 0; r < static_cast<std::size_t>(rows_); ++r) row_start_[r + 1] += row_start_[r];
  values_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(cols_of_.size()));
  declared_.clear();
  declared_.shrink_to_fit();
  frozen_ = true;
}

int SparseBlock::find(int row, int col) const {
  if (!frozen_ || row < 0 || row >= rows_) return -1;
  const auto begin = cols_of_.begin() + row_start_[static_cast<std::size_t>(row)];
  const auto end = cols_of_.begin() + row_start_[static_cast<std::size_t>(row) + 1];
  const auto it = std::lower_bound(begin, end, col);
  return (it != end && *it == col) ? static_cast<int>(it - cols_of_.begin()) : -1;
}

double& SparseBlock::at(int row, int col) {
  const int e = find(row, col);
  if (e < 0) {
    require_in_range(row, col);
    fail(frozen_ ? "write to entry (" + std::to_string(row) + ", " + std::to_string(col) +
                       ") that is not in the declared sparsity pattern"
                 : std::string("values written before the pattern was frozen (add the term to a problem first)"));
  }
  return values_[e];
}

Eigen::MatrixXd SparseBlock::to_dense() const {
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(rows_, cols_);
  for (int e = 0; e < nonzeros(); ++e) dense(row_of(e), col_of(e)) = values_[e];
  return dense;
}

// ---------------------------------------------------------------------------------------------------------------
SparseBlock& BlockSet::get_or_add_jacobian(VariableId var, int rows) {
  for (auto& entry : entries_)
    if (entry.is_jacobian && entry.col_var == var) return entry.block;
  entries_.push_back(Entry{var, var, true, SparseBlock(rows, var.size)});
  return entries_.back().block;
}

SparseBlock& BlockSet::get_or_add_hessian(VariableId row_var, VariableId col_var) {
  for (auto& entry : entries_)
    if (!entry.is_jacobian && entry.row_var == row_var && entry.col_var == col_var) return entry.block;
  entries_.push_back(Entry{row_var, col_var, false, SparseBlock(row_var.size, col_var.size)});
  return entries_.back().block;
}

SparseBlock& BlockSet::find(VariableId row_var, VariableId col_var, bool is_jacobian) {
  for (auto& entry : entries_) {
    if (entry.is_jacobian != is_jacobian || !(entry.col_var == col_var)) continue;
    if (is_jacobian || entry.row_var == row_var) return entry.block;
  }
  fail(std::string(is_jacobian ? "Jacobian" : "Hessian") + " block for variable set #" +
       std::to_string(is_jacobian ? col_var.index : row_var.index) +
       (is_jacobian ? "" : " x #" + std::to_string(col_var.index)) + " was not declared by this term");
}

void BlockSet::set_zero() {
  for (auto& entry : entries_) entry.block.set_zero();
}

Eigen::VectorXd& GradientBlocks::operator()(VariableId var) {
  for (auto& [id, g] : entries_)
    if (id == var) return g;
  fail("gradient block for variable set #" + std::to_string(var.index) + " was not declared by this cost");
}

void GradientBlocks::add(VariableId var) {
  for (const auto& entry : entries_)
    if (entry.first == var) return;
  entries_.emplace_back(var, Eigen::VectorXd::Zero(var.size));
}

void GradientBlocks::set_zero() {
  for (auto& entry : entries_) entry.second.setZero();
}

// ---------------------------------------------------------------------------------------------------------------
Term::Term(std::string name) : name_(std::move(name)) {
  demand(!name_.empty(), [] { return std::string("a term needs a name (it names rows in failure reports)"); });
}

SparseBlock& Term::declare_hessian(VariableId row_var, VariableId col_var) {
  provides_hessian_ = true;
  return hessian_.get_or_add_hessian(row_var, col_var);
}

ConstraintSet::ConstraintSet(std::string name, int num_rows) : Term(std::move(name)), num_rows_(num_rows) {
  demand(num_rows >= 0, [&] { return "constraint '" + this->name() + "': negative row count"; });
}

void ConstraintSet::hessian(const VariableValues&, Eigen::Ref<const Eigen::VectorXd>, BlockSet&) const {
  demand(hessian_blocks().entries().empty(), [&] {  // a zero Hessian needs no override
    return "constraint '" + name() + "' declares Hessian blocks but does not override hessian()";
  });
}

int ConstraintSet::knot_of_row(int) const { return kNoKnot; }

void Cost::hessian(const VariableValues&, double, BlockSet&) const {
  demand(!provides_hessian(),
         [&] { return "cost '" + name() + "' declares Hessian blocks but does not override hessian()"; });
}

// ---------------------------------------------------------------------------------------------------------------
KnotConstraint::KnotConstraint(std::string name, int num_knots, int rows_per_knot)
    : ConstraintSet(std::move(name), num_knots * rows_per_knot),
      num_knots_(num_knots),
      rows_per_knot_(rows_per_knot) {
  demand(num_knots > 0 && rows_per_knot > 0, [&] {
    return "knot constraint '" + this->name() + "': needs knots and rows per knot > 0, got " +
           std::to_string(num_knots) + " and " + std::to_string(rows_per_knot);
  });
}

void KnotConstraint::bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const {
  for (int k = 0; k < num_knots_; ++k)
    knot_bounds(k, lower.segment(k * rows_per_knot_, rows_per_knot_), upper.segment(k * rows_per_knot_, rows_per_knot_));
}

void KnotConstraint::values(const VariableValues& x, Eigen::Ref<Eigen::VectorXd> g) const {
  for (int k = 0; k < num_knots_; ++k) knot_values(k, x, g.segment(k * rows_per_knot_, rows_per_knot_));
}

void KnotConstraint::jacobian(const VariableValues& x, BlockSet& jacobian) const {
  for (int k = 0; k < num_knots_; ++k) {
    KnotJacobian jacobian_k(jacobian, k * rows_per_knot_);
    knot_jacobian(k, x, jacobian_k);
  }
}

void KnotConstraint::hessian(const VariableValues& x, Eigen::Ref<const Eigen::VectorXd> multipliers,
                             BlockSet& hessian) const {
  for (int k = 0; k < num_knots_; ++k)
    knot_hessian(k, x, multipliers.segment(k * rows_per_knot_, rows_per_knot_), hessian);
}

void KnotConstraint::knot_bounds(int, Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const {
  lower.setZero();
  upper.setZero();
}

void KnotConstraint::knot_hessian(int, const VariableValues&, Eigen::Ref<const Eigen::VectorXd>, BlockSet&) const {
  demand(hessian_blocks().entries().empty(), [&] {  // a zero Hessian needs no override
    return "knot constraint '" + name() + "' declares Hessian blocks but does not override knot_hessian()";
  });
}

}  // namespace aakd
