#pragma once
/// The landing MPC's QP (paper, "Landing Model-Predictive Control"; Cheetah-Software's convex MPC) over the contact
/// forces.
///
///   minimise   Σ_{k=0}^{N−1}  ‖x_{k+1} − x_ref,k+1‖²_Q + ‖f_k‖²_R
///   subject to x_{k+1} = A_k x_k + B_k f_k + d_k,  x_0 given            (LTV or LTI, any state size)
///              |f_x| ≤ μ f_z,  |f_y| ≤ μ f_z,  0 ≤ f_z ≤ f_z,max          per contact in contact at step k
///              f = 0                                                    per contact not in contact at step k
///
/// f_k stacks one 3-D world-frame force (on the robot) per contact point: dim 3·contact_count. Forces of contacts that
/// are off at a step are eliminated from the QP (Cheetah does the same), so the QP has 3 variables and 5 rows per
/// active contact-step: 180 variables and 300 rows for 4 contacts over 15 steps.
///
/// Two methods (docs/qp.md has the measurements that chose the default):
/// - Riccati (default): Goldfarb–Idnani dual active set in range-space form, where every product with H⁻¹ is an
///   unconstrained LQ solve by a Riccati recursion over the stages (O(N·nx³) to factor, O(N·nx²) per product), and
///   each constraint row touches the 3 forces of one contact-step, so products with constraint normals are 3-term
///   dot products. The condensed Hessian is never formed.
/// - Condensed: the O(N²) condensing recursion (P_s = Q + A_sᵀP_{s+1}A_s) and the dense solver (optimizer/qp_dense):
///   O((N·nu)³) per solve; kept as the reference the Riccati path is tested against.
#include <Eigen/Core>
#include <vector>

#include "optimizer/qp_dense.hpp"

namespace aakd {

struct MpcQpDimensions {
  int state_size = 12;    ///< nx: [Θ, p, ω, ṗ] in the paper
  int contact_count = 4;  ///< point contacts (left toe, left heel, right toe, right heel)
  int horizon = 15;       ///< N steps
  [[nodiscard]] int force_size() const { return 3 * contact_count; }
};

/// One MPC problem. Construct once with the dimensions, then overwrite the fields each solve (no reallocation when
/// the sizes stay the same).
struct MpcQpProblem {
  explicit MpcQpProblem(const MpcQpDimensions& dims);

  MpcQpDimensions dims;
  std::vector<Eigen::MatrixXd> A;  ///< [k], k = 0..N−1: nx × nx
  std::vector<Eigen::MatrixXd> B;  ///< [k]: nx × 3·contact_count
  std::vector<Eigen::VectorXd> d;  ///< [k]: nx, the affine term (gravity ĝ in the paper)
  Eigen::VectorXd x0;              ///< nx, the measured state
  Eigen::MatrixXd x_ref;           ///< nx × N; column k is the reference for x_{k+1}
  Eigen::MatrixXd Q;               ///< nx × nx, symmetric positive semidefinite, used at every step
  Eigen::MatrixXd R;               ///< 3·contact_count square, symmetric positive definite, used at every step
  double friction_coefficient = 0.4;  ///< μ of the friction pyramid (≥ 0)
  double max_normal_force_N = 1500.0;  ///< f_z,max per contact (may be +infinity)
  /// contact_count × N: whether contact i may push during step k (the contact schedule).
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> in_contact;
};

struct MpcQpSolution {
  QpStatus status = QpStatus::NumericalError;
  int iterations = 0;     ///< active-set changes of the QP solve
  double cost = 0.0;      ///< the objective above, evaluated on the returned trajectory
  Eigen::MatrixXd states;  ///< nx × (N+1): column 0 is x0, column k the predicted x_k
  Eigen::MatrixXd forces;  ///< 3·contact_count × N: column k is f_k (exact zeros for contacts not in contact)
  [[nodiscard]] bool solved() const { return status == QpStatus::Solved; }
};

enum class MpcQpMethod {
  Riccati,    ///< range-space dual active set on a Riccati factorisation (the default)
  Condensed,  ///< condensed Hessian and the dense dual active-set solver
};

struct MpcQpSettings {
  /// Tolerances and the iteration limit; used by both methods.
  DenseQpSettings qp;
  /// Prefer the previous solve's active friction / force-limit rows at the same (step, contact) when adding
  /// constraints. Same solution as a cold start; usually fewer iterations when successive problems are close.
  bool warm_start = true;
  MpcQpMethod method = MpcQpMethod::Riccati;
};

/// Solves MpcQpProblems of fixed dimensions; all workspace is allocated at construction.
class MpcQpSolver {
 public:
  explicit MpcQpSolver(const MpcQpDimensions& dims, MpcQpSettings settings = {});

  /// Throws InputError naming the field when the problem's sizes or parameters are wrong.
  const MpcQpSolution& solve(const MpcQpProblem& problem);

  /// The condensed QP of `problem` (variables: forces of the active contact-steps, step-major order; rows: 5 per
  /// active contact-step). Builds it (a condensing) for tests and diagnosis; the Riccati method never needs it.
  DenseQpView condensed_qp(const MpcQpProblem& problem);
  /// The QP solution of the last solve in the condensed QP's variables and rows: x, multipliers, active sides.
  [[nodiscard]] const DenseQpResult& qp_result() const;
  [[nodiscard]] const MpcQpSolution& solution() const { return solution_; }

 private:
  /// One active row of the Riccati method: its contact-step, signed 3-D normal and right-hand side.
  struct ActiveRow {
    int row;
    int contact_step;
    int side;  ///< +1 lower bound, −1 upper bound
    Eigen::Vector3d normal;
  };

  void validate(const MpcQpProblem& problem) const;
  /// Which forces and rows the QP has (contacts off are eliminated); per-stage sizes and offsets.
  void select_contacts(const MpcQpProblem& problem);
  /// Full condensed Hessian and gradient over all N·3·contact_count forces.
  void condense(const MpcQpProblem& problem);
  /// Keeps the active contact-steps' variables and writes the friction rows.
  void reduce_and_constrain(const MpcQpProblem& problem);
  void fill_guess();

  /// Riccati factorisation of the reduced problem's Hessian; false when a stage Hessian is not positive definite.
  bool factorize(const MpcQpProblem& problem);
  /// out = argmin ½fᵀHf + (g_offsets − v)ᵀf: with offsets the LQ problem with x0, d and x_ref (out = −H⁻¹g, v null),
  /// without them out = H⁻¹v for a v that is non-zero at stage last_stage only (later stages are skipped).
  void lq_solve(const MpcQpProblem& problem, const Eigen::VectorXd* v, int last_stage, bool offsets,
                Eigen::Ref<Eigen::VectorXd> out);
  QpStatus riccati_active_set(const MpcQpProblem& problem, bool use_guess);
  /// Unsigned 3-D normal of QP row `row` (friction rows: [∓1, 0, μ] / [0, ∓1, μ]; normal-force row [0, 0, 1]).
  [[nodiscard]] Eigen::Vector3d row_normal(int row, double mu) const;
  /// Whether `normal` at `contact_step` is a linear combination of that contact-step's active normals: rows of
  /// different contact-steps touch disjoint variables, so this 3-D test is exact for the whole active set.
  [[nodiscard]] bool dependent_on_active(int contact_step, const Eigen::Vector3d& normal) const;
  void drop_active(int position);
  void write_riccati_result(QpStatus status);
  /// Σ‖x_k − x_ref‖²_Q of the free response (all forces zero).
  double free_response_cost(const MpcQpProblem& problem);
  void write_solution(const MpcQpProblem& problem, QpStatus status);

  MpcQpDimensions dims_;
  MpcQpSettings settings_;
  int n_qp_ = 0, m_qp_ = 0;  // sizes of the last reduced QP
  // Condensed method.
  std::vector<Eigen::MatrixXd> P_;  // [s-1] = P_s, s = 1..N: cost-to-go Hessians of the free response
  Eigen::MatrixXd Y_, Y_next_;      // nx × nu recursion workspace
  Eigen::MatrixXd PA_;              // nx × nx
  Eigen::VectorXd error_, force_work_;
  Eigen::MatrixXd free_states_;     // nx × (N+1): x with all forces zero
  Eigen::VectorXd lambda_, lambda_next_;
  Eigen::MatrixXd H_full_;          // N·nu square
  Eigen::VectorXd g_full_;
  Eigen::MatrixXd H_, A_eq_, C_;
  Eigen::VectorXd g_, b_eq_, l_, u_;
  DenseQpSolver qp_solver_;
  // Both methods.
  std::vector<int> variable_of_;    // full force index of each QP variable
  std::vector<int> row_key_;        // (step·contact_count + contact)·5 + row of each QP inequality row
  std::vector<int> stage_size_, stage_offset_;  // QP variables of stage k and where they start
  std::vector<int> stage_of_contact_step_;      // stage of each active contact-step
  Eigen::VectorXi previous_sides_;  // ActiveSide per (step, contact, row) of the last solve, 0 where unknown
  Eigen::VectorXi guess_;
  // Riccati method: per stage k the reduced B_k and R_k, P_{k+1}B_k, the Cholesky factor of
  // G_k = 2R_k + B_kᵀP_{k+1}B_k, the feedback K_k = −G_k⁻¹B_kᵀP_{k+1}A_k, G_k⁻¹B_kᵀ, the closed loop A_k + B_k K_k;
  // cost-to-go Hessians P_k, k = 1..N.
  std::vector<Eigen::MatrixXd> B_red_, R_red_, PB_, G_, K_, GBt_, A_closed_, P_stage_;
  Eigen::MatrixXd M_, feedforward_;  // nx × nx workspace; nu × N feed-forward terms of an LQ solve
  Eigen::VectorXd costate_, costate_sum_, state_, state_next_, stage_rhs_;
  Eigen::VectorXd x_, y_, z_, v_;    // iterate, H⁻¹n, primal direction, unit linear term
  Eigen::MatrixXd Y_active_, L_active_;  // H⁻¹N (n × q) and the Cholesky factor of NᵀH⁻¹N (q × q)
  Eigen::VectorXd w_, r_, multipliers_;
  std::vector<ActiveRow> active_;
  Eigen::VectorXi in_active_;
  int iterations_ = 0;
  DenseQpResult result_;
  MpcQpSolution solution_;
};

}  // namespace aakd
