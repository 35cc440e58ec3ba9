#pragma once
/// The landing MPC's QP (paper, "Landing Model-Predictive Control"; Cheetah-Software's convex MPC), condensed onto
/// the contact forces and solved with the dense dual active-set solver.
///
///   minimise   Σ_{k=0}^{N−1}  ‖x_{k+1} − x_ref,k+1‖²_Q + ‖f_k‖²_R
///   subject to x_{k+1} = A_k x_k + B_k f_k + d_k,  x_0 given            (LTV or LTI, any state size)
///              |f_x| ≤ μ f_z,  |f_y| ≤ μ f_z,  0 ≤ f_z ≤ f_z,max          per contact in contact at step k
///              f = 0                                                    per contact not in contact at step k
///
/// f_k stacks one 3-D world-frame force (on the robot) per contact point: dim 3·contact_count. Forces of contacts that
/// are off at a step are eliminated from the QP (Cheetah does the same), so the QP has 3 variables and 5 rows per
/// active contact-step: 180 variables and 300 rows for 4 contacts over 15 steps.
/// Condensing uses the O(N²) backward recursion (P_s = Q + A_sᵀP_{s+1}A_s), not the explicit block matrices, so
/// building the Hessian costs about as much as a few iterations of the solver. docs/qp.md records why the condensed
/// form was chosen over a sparse one (measured).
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

struct MpcQpSettings {
  DenseQpSettings qp;
  /// Prefer the previous solve's active friction / force-limit rows at the same (step, contact) when adding
  /// constraints. Same solution as a cold start; usually fewer iterations when successive problems are close.
  bool warm_start = true;
};

/// Condenses and solves MpcQpProblems of fixed dimensions; all workspace is allocated at construction.
class MpcQpSolver {
 public:
  explicit MpcQpSolver(const MpcQpDimensions& dims, MpcQpSettings settings = {});

  /// Throws InputError naming the field when the problem's sizes or parameters are wrong.
  const MpcQpSolution& solve(const MpcQpProblem& problem);

  /// The condensed QP of the last solve (variables: forces of the active contact-steps, in step-major order).
  [[nodiscard]] DenseQpView condensed_qp() const;
  [[nodiscard]] const DenseQpResult& qp_result() const { return qp_solver_.result(); }
  [[nodiscard]] const MpcQpSolution& solution() const { return solution_; }

 private:
  void validate(const MpcQpProblem& problem) const;
  /// Full condensed Hessian and gradient over all N·3·contact_count forces.
  void condense(const MpcQpProblem& problem);
  /// Keeps the active contact-steps' variables and writes the friction rows.
  void reduce_and_constrain(const MpcQpProblem& problem);
  void write_solution(const MpcQpProblem& problem, QpStatus status);

  MpcQpDimensions dims_;
  MpcQpSettings settings_;
  int n_qp_ = 0, m_qp_ = 0;  // sizes of the last reduced QP
  std::vector<Eigen::MatrixXd> P_;  // [s-1] = P_s, s = 1..N: cost-to-go Hessians of the free response
  Eigen::MatrixXd Y_, Y_next_;      // nx × nu recursion workspace
  Eigen::MatrixXd PA_;              // nx × nx
  Eigen::VectorXd error_, force_work_;
  Eigen::MatrixXd free_states_;     // nx × (N+1): x with all forces zero
  Eigen::VectorXd lambda_, lambda_next_;
  Eigen::MatrixXd H_full_;          // N·nu square
  Eigen::VectorXd g_full_;
  std::vector<int> variable_of_;    // full force index of each QP variable
  std::vector<int> row_key_;        // (step·contact_count + contact)·5 + row of each QP inequality row
  Eigen::MatrixXd H_, A_eq_, C_;
  Eigen::VectorXd g_, b_eq_, l_, u_;
  Eigen::VectorXi previous_sides_;  // ActiveSide per (step, contact, row) of the last solve, 0 where unknown
  Eigen::VectorXi guess_;
  DenseQpSolver qp_solver_;
  MpcQpSolution solution_;
};

}  // namespace aakd
