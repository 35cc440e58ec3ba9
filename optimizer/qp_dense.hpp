#pragma once
/// Dense convex QP solver for the online controllers (WBIC at 500 Hz, the condensed landing MPC at 10 Hz).
///
///   minimise    ½ xᵀ H x + gᵀ x
///   subject to  A_eq x = b_eq
///               l ≤ C x ≤ u        (entries of l / u may be ∓infinity; l = u is allowed)
///
/// Method: Goldfarb–Idnani dual active set (the algorithm of QuadProg++, which Cheetah-Software's WBIC uses), written
/// on Eigen with a workspace sized once at construction: solving a problem within those sizes does not allocate.
/// - Strictly convex H: solved directly from the unconstrained minimum, adding violated constraints one at a time.
/// - Positive semidefinite H (zero-curvature directions): proximal-point iterations on H + ρI, each a strictly convex
///   solve on the same factorisation; they converge to a minimiser of the original problem, or stop with Unbounded when
///   they find a direction of unbounded descent (checked as a certificate, not guessed).
/// - Linearly dependent equality rows (toe + heel of one foot) are detected when they are added: consistent ones are
///   skipped (multiplier 0, flagged in the result), inconsistent ones make the problem Infeasible.
/// - Dependent inequalities (duplicates, the friction pyramid's shared apex) are handled by the dual steps of the method.
/// Failures are reported in the status; x is then the last iterate and must not be used as a solution.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string_view>
#include <vector>

namespace aakd {

enum class QpStatus {
  Solved,          ///< KKT point within tolerance
  Infeasible,      ///< constraints are inconsistent (or l > u for some row)
  Unbounded,       ///< H is only semidefinite and the objective decreases without bound along a feasible ray
  NonConvex,       ///< H has a negative eigenvalue
  MaxIterations,   ///< the active-set (or proximal) iteration limit was reached
  NumericalError,  ///< non-finite data or a breakdown of the factorisation updates
};
std::string_view to_string(QpStatus status);

struct DenseQpSettings {
  /// Active-set changes (each added or dropped constraint) allowed per strictly convex solve.
  int max_iterations = 1000;
  /// A row counts as satisfied when its violation is at most this times max(1, |bound|, ‖c_i‖·‖x‖∞): relative to the
  /// size of the terms in that row, so that newtons and radians are judged alike.
  double primal_tolerance = 1e-9;
  /// A new constraint normal is linearly dependent on the active ones when its part outside their span (in the H⁻¹
  /// metric) is below this fraction of its length. Round-off on exactly dependent rows is ~1e-15.
  double dependency_tolerance = 1e-9;
  /// H counts as strictly convex when its smallest Cholesky pivot² is above this fraction of the largest; otherwise
  /// the semidefinite path is taken (bounds the condition number the dual method has to live with).
  double definiteness_ratio = 1e-12;
  /// Proximal weight ρ for semidefinite H, relative to max(1, max H_ii).
  double proximal_weight = 1e-6;
  /// Proximal-point iterations allowed for semidefinite H.
  int max_proximal_iterations = 200;
};

/// Non-owning view of a QP; blocks of larger preallocated matrices can be passed without copies.
/// Only the lower triangle of H is read.
struct DenseQpView {
  Eigen::Ref<const Eigen::MatrixXd> H;     ///< n × n, symmetric positive (semi)definite
  Eigen::Ref<const Eigen::VectorXd> g;     ///< n
  Eigen::Ref<const Eigen::MatrixXd> A_eq;  ///< m_eq × n (may have 0 rows)
  Eigen::Ref<const Eigen::VectorXd> b_eq;  ///< m_eq
  Eigen::Ref<const Eigen::MatrixXd> C;     ///< m_in × n (may have 0 rows)
  Eigen::Ref<const Eigen::VectorXd> l;     ///< m_in, −infinity for no lower bound
  Eigen::Ref<const Eigen::VectorXd> u;     ///< m_in, +infinity for no upper bound
};

/// An owning QP (tests, tools); `view()` gives what the solver takes.
struct DenseQp {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  Eigen::MatrixXd A_eq;
  Eigen::VectorXd b_eq;
  Eigen::MatrixXd C;
  Eigen::VectorXd l;
  Eigen::VectorXd u;
  /// Zero-filled problem of the given sizes with infinite inequality bounds.
  DenseQp(int n, int m_eq, int m_in);
  [[nodiscard]] DenseQpView view() const { return {H, g, A_eq, b_eq, C, l, u}; }
};

/// Which side of an inequality row is active.
enum class ActiveSide : signed char { Upper = -1, Inactive = 0, Lower = 1 };

/// Result of a solve. Vectors are sized at the solver's maxima; the accessors return the problem-sized parts.
/// Multipliers follow  H x + g = A_eqᵀ y + Cᵀ z,  with z_i ≥ 0 on an active lower bound and z_i ≤ 0 on an upper one.
class DenseQpResult {
 public:
  QpStatus status = QpStatus::NumericalError;
  int iterations = 0;         ///< active-set changes, summed over proximal iterations
  double objective = 0.0;     ///< ½ xᵀHx + gᵀx at x
  int redundant_equalities = 0;  ///< equality rows skipped as consistent linear combinations of others

  [[nodiscard]] bool solved() const { return status == QpStatus::Solved; }
  [[nodiscard]] auto x() const { return x_.head(n_); }
  [[nodiscard]] auto y_eq() const { return y_eq_.head(m_eq_); }
  [[nodiscard]] auto z_in() const { return z_in_.head(m_in_); }
  /// ActiveSide per inequality row, as int (−1, 0, +1).
  [[nodiscard]] auto active_sides() const { return active_sides_.head(m_in_); }
  /// 1 for equality rows that were skipped as redundant, 0 otherwise.
  [[nodiscard]] auto redundant_rows() const { return redundant_rows_.head(m_eq_); }

 private:
  friend class DenseQpSolver;
  friend class MpcQpSolver;  // the MPC's Riccati method reports in the same form
  int n_ = 0, m_eq_ = 0, m_in_ = 0;
  Eigen::VectorXd x_, y_eq_, z_in_;
  Eigen::VectorXi active_sides_, redundant_rows_;
};

/// Solves many QPs of at most the sizes given at construction without allocating.
class DenseQpSolver {
 public:
  DenseQpSolver(int max_variables, int max_equalities, int max_inequalities, DenseQpSettings settings = {});

  /// Solves `qp`. Throws InputError when its dimensions disagree or exceed the construction sizes.
  const DenseQpResult& solve(const DenseQpView& qp);
  /// As above, preferring the rows marked in `active_guess` (one ActiveSide as int per inequality row, e.g. the
  /// active_sides() of a previous solve) when choosing which violated constraint to add: a warm start. The solution
  /// is the same as a cold solve; only the path (and usually the number of iterations) differs.
  const DenseQpResult& solve(const DenseQpView& qp, Eigen::Ref<const Eigen::VectorXi> active_guess);

  [[nodiscard]] const DenseQpResult& result() const { return result_; }
  [[nodiscard]] const DenseQpSettings& settings() const { return settings_; }

 private:
  /// What kind of row an active-set entry refers to.
  enum class RowKind : signed char { Equality, Lower, Upper };
  struct ActiveEntry {
    int row;
    RowKind kind;
  };

  const DenseQpResult& solve_impl(const DenseQpView& qp, const Eigen::VectorXi* guess);
  /// Goldfarb–Idnani from the unconstrained minimum of ½xᵀ(H+ρI)x + g_effᵀx; leaves x in x_.
  QpStatus dual_active_set(const DenseQpView& qp, const Eigen::VectorXd& g_eff, const Eigen::VectorXi* guess);
  void load_normal(const DenseQpView& qp, const ActiveEntry& entry);
  [[nodiscard]] double row_rhs(const DenseQpView& qp, const ActiveEntry& entry) const;
  /// d = Jᵀn, z = J₂d₂ (primal direction), r = R⁻¹d₁ (dual direction) for the normal in normal_.
  void step_directions();
  void add_to_active_set(const ActiveEntry& entry);
  void drop_from_active_set(int position);
  /// Direction of unbounded descent check for the semidefinite path.
  [[nodiscard]] bool is_descent_ray(const DenseQpView& qp, const Eigen::VectorXd& ray) const;
  void write_result(const DenseQpView& qp, QpStatus status);

  DenseQpSettings settings_;
  int max_n_, max_eq_, max_in_;
  int n_ = 0, q_ = 0;  // current problem size, active-set size
  Eigen::MatrixXd H_work_, J_, R_;
  Eigen::VectorXd x_, g_eff_, normal_, d_, z_, r_, u_, slack_, row_norm_, x_prev_, step_, step_prev_;
  std::vector<ActiveEntry> active_;
  Eigen::VectorXi in_active_, redundant_, proximal_guess_;
  int iterations_ = 0;
  DenseQpResult result_;
};

}  // namespace aakd
