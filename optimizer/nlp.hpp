#pragma once
/// The generic NLP layer's building blocks (ifopt's composition, design-lessons.md §1):
///  - VariableSet: a named block of decision variables with bounds and an initial value (plain vectors: any mapping
///    such as a unit quaternion or a tangent parameterisation around a reference is the constraints' business).
///  - ConstraintSet: a named block of rows with bounds, values and one Jacobian block per variable set it touches.
///  - Cost: a named scalar with a gradient per variable set it touches.
///  - Terms may provide Hessian blocks (exact Hessian of the Lagrangian) or declare none (limited-memory only).
/// Every Jacobian/Hessian block has a FIXED sparsity pattern, declared once in the term's constructor; evaluations
/// overwrite the values in place (never rebuilt from a dense matrix). Problem (nlp_problem.hpp) stacks the terms.
#include <Eigen/Core>
#include <deque>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace aakd {

/// Use for a missing bound: lower = -kUnbounded, upper = kUnbounded.
inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();
/// knot_of_row() of a constraint that is not sampled per knot.
inline constexpr int kNoKnot = -1;

/// Handle to a variable set inside one Problem (returned by Problem::add_variables).
struct VariableId {
  int index = -1;  ///< position of the set in the problem
  int size = 0;    ///< number of variables in the set
  friend bool operator==(const VariableId&, const VariableId&) = default;
};

/// A named block of decision variables. Plain struct: fill the vectors, then hand it to Problem::add_variables.
struct VariableSet {
  /// Unbounded, starting at zero.
  VariableSet(std::string name, int size);

  std::string name;         ///< unique within a problem; names the block in results and reports
  Eigen::VectorXd lower;    ///< dim size; -kUnbounded where unbounded
  Eigen::VectorXd upper;    ///< dim size; kUnbounded where unbounded
  Eigen::VectorXd initial;  ///< dim size; the starting point of the solve
};

/// Read-only view of the decision vector, by variable set: x[id] is that set's values (dim id.size).
class VariableValues {
 public:
  VariableValues(const double* x, const std::vector<int>& offsets) : x_(x), offsets_(&offsets) {}
  Eigen::Map<const Eigen::VectorXd> operator[](VariableId id) const {
    return {x_ + (*offsets_)[static_cast<std::size_t>(id.index)], id.size};
  }

 private:
  const double* x_;
  const std::vector<int>* offsets_;
};

/// A sparse matrix block with a fixed pattern (row-compressed). declare*() builds the pattern; freeze() (called by
/// Problem when the term is added) fixes it; after that at()/set_block() overwrite values of declared entries only,
/// and writing an undeclared entry throws InternalError (the pattern is the contract with Ipopt).
class SparseBlock {
 public:
  SparseBlock(int rows, int cols);

  int rows() const { return rows_; }
  int cols() const { return cols_; }

  /// Pattern declaration (before freeze); duplicates are merged.
  void declare(int row, int col);
  void declare_dense(int row0, int col0, int rows, int cols);
  /// Entries (row0 + i, col0 + i), i < n.
  void declare_diagonal(int row0, int col0, int n);
  void freeze();
  bool frozen() const { return frozen_; }

  /// Value of a declared entry (after freeze).
  double& at(int row, int col);
  /// Overwrites the dense sub-block at (row0, col0); every entry of it must be declared.
  template <typename Derived>
  void set_block(int row0, int col0, const Eigen::MatrixBase<Derived>& m) {
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j)
        at(row0 + static_cast<int>(i), col0 + static_cast<int>(j)) = m(i, j);
  }
  void set_zero() { values_.setZero(); }

  /// Nonzeros in row-major order: entry e is (row_of(e), col_of(e)) with value values()[e].
  int nonzeros() const { return static_cast<int>(cols_of_.size()); }
  int row_of(int e) const { return rows_of_[static_cast<std::size_t>(e)]; }
  int col_of(int e) const { return cols_of_[static_cast<std::size_t>(e)]; }
  bool contains(int row, int col) const { return find(row, col) >= 0; }
  Eigen::VectorXd& values() { return values_; }
  const Eigen::VectorXd& values() const { return values_; }
  Eigen::MatrixXd to_dense() const;

 private:
  int find(int row, int col) const;  // entry index, or -1 when not declared
  void require_in_range(int row, int col) const;

  int rows_;
  int cols_;
  bool frozen_ = false;
  std::vector<std::pair<int, int>> declared_;  // (row, col) before freeze
  std::vector<int> row_start_;                 // dim rows + 1, after freeze
  std::vector<int> rows_of_;
  std::vector<int> cols_of_;
  Eigen::VectorXd values_;
};

/// The derivative blocks of one term, keyed by variable set (Jacobian, gradient) or by a pair of variable sets
/// (Hessian: block (a, b) holds d²/da db).
class BlockSet {
 public:
  /// Jacobian block of the term's rows with respect to `var`; throws InternalError when not declared.
  SparseBlock& operator()(VariableId var) { return find(var, var, true); }
  /// Hessian block (row_var, col_var); throws InternalError when not declared.
  SparseBlock& operator()(VariableId row_var, VariableId col_var) { return find(row_var, col_var, false); }

  struct Entry {
    VariableId row_var;  ///< Hessian only
    VariableId col_var;
    bool is_jacobian;
    SparseBlock block;
  };
  /// Returns the existing block or adds one of size rows × col_var.size (rows = row_var.size for a Hessian).
  SparseBlock& get_or_add_jacobian(VariableId var, int rows);
  SparseBlock& get_or_add_hessian(VariableId row_var, VariableId col_var);
  std::deque<Entry>& entries() { return entries_; }
  const std::deque<Entry>& entries() const { return entries_; }
  void set_zero();

 private:
  SparseBlock& find(VariableId row_var, VariableId col_var, bool is_jacobian);
  std::deque<Entry> entries_;  // a deque: references to blocks stay valid while more blocks are added
};

/// Dense gradient blocks of a cost, one per variable set it touches.
class GradientBlocks {
 public:
  /// The gradient with respect to `var` (dim var.size); throws InternalError when not declared.
  Eigen::VectorXd& operator()(VariableId var);
  void add(VariableId var);
  const std::vector<std::pair<VariableId, Eigen::VectorXd>>& entries() const { return entries_; }
  void set_zero();

 private:
  std::vector<std::pair<VariableId, Eigen::VectorXd>> entries_;
};

/// What constraints and costs share: a name and the optional Hessian.
///
/// Hessian convention: the term provides the LOWER triangle of its symmetric Hessian in the problem's variable
/// order. A block (a, a) declares only entries with row >= col; for a != b declare one of (a, b) or (b, a) (the
/// problem adds it at the right place; it stands for both it and its transpose). A term that never calls
/// declare_hessian() or provide_zero_hessian() provides no Hessian, and its problem can only be solved with a
/// quasi-Newton (limited-memory) approximation.
class Term {
 public:
  explicit Term(std::string name);
  virtual ~Term() = default;
  Term(const Term&) = delete;
  Term& operator=(const Term&) = delete;

  const std::string& name() const { return name_; }
  bool provides_hessian() const { return provides_hessian_; }
  BlockSet& hessian_blocks() { return hessian_; }
  const BlockSet& hessian_blocks() const { return hessian_; }

 protected:
  SparseBlock& declare_hessian(VariableId row_var, VariableId col_var);
  /// For terms that are linear in the variables: their exact Hessian is zero.
  void provide_zero_hessian() { provides_hessian_ = true; }

 private:
  std::string name_;
  bool provides_hessian_ = false;
  BlockSet hessian_;
};

/// A block of constraint rows: lower <= g(x) <= upper (equal bounds for equalities).
class ConstraintSet : public Term {
 public:
  ConstraintSet(std::string name, int num_rows);

  int num_rows() const { return num_rows_; }

  /// Row bounds (dim num_rows each); ±kUnbounded for a missing side.
  virtual void bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const = 0;
  /// g(x), dim num_rows.
  virtual void values(const VariableValues& x, Eigen::Ref<Eigen::VectorXd> g) const = 0;
  /// Writes dg/dx into the declared blocks of `jacobian` (set to zero before the call).
  virtual void jacobian(const VariableValues& x, BlockSet& jacobian) const = 0;
  /// Writes Σ_i multipliers_i ∇²g_i(x) into the declared Hessian blocks (set to zero before the call). Only called
  /// when provides_hessian(). multipliers: dim num_rows.
  virtual void hessian(const VariableValues& x, Eigen::Ref<const Eigen::VectorXd> multipliers,
                       BlockSet& hessian) const;
  /// The knot a row belongs to (kNoKnot when the set is not sampled per knot): for failure reports.
  virtual int knot_of_row(int row) const;

  BlockSet& jacobian_blocks() { return jacobian_; }
  const BlockSet& jacobian_blocks() const { return jacobian_; }

 protected:
  /// Declares (or returns) the Jacobian block with respect to `var`: num_rows × var.size.
  SparseBlock& declare_jacobian(VariableId var) { return jacobian_.get_or_add_jacobian(var, num_rows_); }

 private:
  int num_rows_;
  BlockSet jacobian_;
};

/// A scalar objective term; the problem minimises the sum of its costs.
class Cost : public Term {
 public:
  explicit Cost(std::string name) : Term(std::move(name)) {}

  virtual double value(const VariableValues& x) const = 0;
  /// Writes df/dx into the declared gradient blocks (set to zero before the call).
  virtual void gradient(const VariableValues& x, GradientBlocks& gradient) const = 0;
  /// Writes weight · ∇²f(x) into the declared Hessian blocks (set to zero before the call). Only called when
  /// provides_hessian().
  virtual void hessian(const VariableValues& x, double weight, BlockSet& hessian) const;

  GradientBlocks& gradient_blocks() { return gradient_; }
  const GradientBlocks& gradient_blocks() const { return gradient_; }

 protected:
  void declare_gradient(VariableId var) { gradient_.add(var); }

 private:
  GradientBlocks gradient_;
};

/// The rows of one knot inside a Jacobian block: row i of the knot is row row0 + i of the block.
class KnotRows {
 public:
  KnotRows(SparseBlock& block, int row0) : block_(&block), row0_(row0) {}
  void declare(int i, int col) { block_->declare(row0_ + i, col); }
  void declare_dense(int i0, int col0, int rows, int cols) { block_->declare_dense(row0_ + i0, col0, rows, cols); }
  void declare_diagonal(int i0, int col0, int n) { block_->declare_diagonal(row0_ + i0, col0, n); }
  double& at(int i, int col) { return block_->at(row0_ + i, col); }
  template <typename Derived>
  void set_block(int i0, int col0, const Eigen::MatrixBase<Derived>& m) {
    block_->set_block(row0_ + i0, col0, m);
  }

 private:
  SparseBlock* block_;
  int row0_;
};

/// TOWR's TimeDiscretizationConstraint: the same rows_per_knot rows at each of num_knots knots, knot k owning rows
/// [k · rows_per_knot, (k+1) · rows_per_knot). Subclasses declare their pattern per knot in their constructor with
/// knot_rows(var, k) and implement the knot_* functions; row bookkeeping and knot_of_row() come from here.
class KnotConstraint : public ConstraintSet {
 public:
  KnotConstraint(std::string name, int num_knots, int rows_per_knot);

  int num_knots() const { return num_knots_; }
  int rows_per_knot() const { return rows_per_knot_; }

  void bounds(Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const final;
  void values(const VariableValues& x, Eigen::Ref<Eigen::VectorXd> g) const final;
  void jacobian(const VariableValues& x, BlockSet& jacobian) const final;
  void hessian(const VariableValues& x, Eigen::Ref<const Eigen::VectorXd> multipliers,
               BlockSet& hessian) const final;
  int knot_of_row(int row) const final { return row / rows_per_knot_; }

  /// Jacobian rows of knot k with respect to `var`, to fill inside knot_jacobian().
  class KnotJacobian {
   public:
    KnotJacobian(BlockSet& blocks, int row0) : blocks_(&blocks), row0_(row0) {}
    KnotRows operator()(VariableId var) { return {(*blocks_)(var), row0_}; }

   private:
    BlockSet* blocks_;
    int row0_;
  };

 protected:
  /// Declares (creating the block on first use) the pattern of knot k's rows with respect to `var`.
  KnotRows knot_rows(VariableId var, int k) { return {declare_jacobian(var), k * rows_per_knot_}; }

  /// Bounds of knot k's rows (dim rows_per_knot each). Default: equalities g_k = 0.
  virtual void knot_bounds(int k, Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const;
  /// g_k(x), dim rows_per_knot.
  virtual void knot_values(int k, const VariableValues& x, Eigen::Ref<Eigen::VectorXd> g_k) const = 0;
  virtual void knot_jacobian(int k, const VariableValues& x, KnotJacobian& jacobian_k) const = 0;
  /// Adds Σ_i multipliers_k[i] ∇²g_k,i into `hessian` (shared by all knots: add, do not overwrite).
  virtual void knot_hessian(int k, const VariableValues& x, Eigen::Ref<const Eigen::VectorXd> multipliers_k,
                            BlockSet& hessian) const;

 private:
  int num_knots_;
  int rows_per_knot_;
};

}  // namespace aakd
