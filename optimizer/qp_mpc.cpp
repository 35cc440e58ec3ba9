#include "optimizer/qp_mpc.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "models/error.hpp"

namespace aakd {
namespace {

/// Friction pyramid (4 rows) and the normal-force range (1 row) per active contact-step.
constexpr int kRowsPerContact = 5;
constexpr int kForceDim = 3;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string shape(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

/// Throws naming `field` (and `[index]` when index >= 0); builds no string unless it fails.
template <class Matrix>
void demand_shape(const Matrix& m, Eigen::Index rows, Eigen::Index cols, const char* field, int index = -1) {
  if (m.rows() != rows || m.cols() != cols) {
    const std::string name = index < 0 ? field : std::string(field) + "[" + std::to_string(index) + "]";
    throw InputError("MpcQpProblem: " + name + ": expected " + shape(rows, cols) + ", got " +
                     shape(m.rows(), m.cols()));
  }
}

}  // namespace

MpcQpProblem::MpcQpProblem(const MpcQpDimensions& dimensions) : dims(dimensions) {
  const int nx = dims.state_size, nu = dims.force_size(), N = dims.horizon;
  A.assign(N, Eigen::MatrixXd::Identity(nx, nx));
  B.assign(N, Eigen::MatrixXd::Zero(nx, nu));
  d.assign(N, Eigen::VectorXd::Zero(nx));
  x0 = Eigen::VectorXd::Zero(nx);
  x_ref = Eigen::MatrixXd::Zero(nx, N);
  Q = Eigen::MatrixXd::Identity(nx, nx);
  R = Eigen::MatrixXd::Identity(nu, nu);
  in_contact = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(dims.contact_count, N, true);
}

MpcQpSolver::MpcQpSolver(const MpcQpDimensions& dims, MpcQpSettings settings)
    : dims_(dims),
      settings_(settings),
      qp_solver_(std::max(1, dims.horizon * dims.force_size()), 0, dims.horizon * dims.contact_count * kRowsPerContact,
                 settings.qp) {
  if (dims.state_size < 1 || dims.contact_count < 1 || dims.horizon < 1) {
    throw InputError("MpcQpDimensions: expected state_size, contact_count, horizon >= 1, got " +
                     std::to_string(dims.state_size) + ", " + std::to_string(dims.contact_count) + ", " +
                     std::to_string(dims.horizon));
  }
  const int nx = dims.state_size, nu = dims.force_size(), N = dims.horizon;
  const int n_max = N * nu, m_max = N * dims.contact_count * kRowsPerContact;
  P_.assign(N, Eigen::MatrixXd::Zero(nx, nx));
  Y_.setZero(nx, nu);
  Y_next_.setZero(nx, nu);
  PA_.setZero(nx, nx);
  error_.setZero(nx);
  force_work_.setZero(nu);
  free_states_.setZero(nx, N + 1);
  lambda_.setZero(nx);
  lambda_next_.setZero(nx);
  H_full_.setZero(n_max, n_max);
  g_full_.setZero(n_max);
  variable_of_.reserve(n_max);
  row_key_.reserve(m_max);
  H_.setZero(n_max, n_max);
  g_.setZero(n_max);
  A_eq_.setZero(0, n_max);
  b_eq_.setZero(0);
  C_.setZero(m_max, n_max);
  l_.setZero(m_max);
  u_.setZero(m_max);
  previous_sides_.setZero(m_max);
  guess_.setZero(m_max);
  solution_.states.setZero(nx, N + 1);
  solution_.forces.setZero(nu, N);
}

void MpcQpSolver::validate(const MpcQpProblem& p) const {
  const int nx = dims_.state_size, nu = dims_.force_size(), N = dims_.horizon;
  if (p.dims.state_size != nx || p.dims.contact_count != dims_.contact_count || p.dims.horizon != N) {
    throw InputError("MpcQpProblem: dims: expected the solver's (state " + std::to_string(nx) + ", contacts " +
                     std::to_string(dims_.contact_count) + ", horizon " + std::to_string(N) + "), got (" +
                     std::to_string(p.dims.state_size) + ", " + std::to_string(p.dims.contact_count) + ", " +
                     std::to_string(p.dims.horizon) + ")");
  }
  if (static_cast<int>(p.A.size()) != N || static_cast<int>(p.B.size()) != N || static_cast<int>(p.d.size()) != N) {
    throw InputError("MpcQpProblem: A, B, d: expected " + std::to_string(N) + " matrices each, got " +
                     std::to_string(p.A.size()) + ", " + std::to_string(p.B.size()) + ", " +
                     std::to_string(p.d.size()));
  }
  for (int k = 0; k < N; ++k) {
    demand_shape(p.A[k], nx, nx, "A", k);
    demand_shape(p.B[k], nx, nu, "B", k);
    demand_shape(p.d[k], nx, 1, "d", k);
  }
  demand_shape(p.x0, nx, 1, "x0");
  demand_shape(p.x_ref, nx, N, "x_ref");
  demand_shape(p.Q, nx, nx, "Q");
  demand_shape(p.R, nu, nu, "R");
  demand_shape(p.in_contact, dims_.contact_count, N, "in_contact");
  if (!(p.friction_coefficient >= 0.0) || !std::isfinite(p.friction_coefficient)) {
    throw InputError("MpcQpProblem: friction_coefficient: expected a finite value >= 0, got " +
                     std::to_string(p.friction_coefficient));
  }
  if (!(p.max_normal_force_N >= 0.0)) {
    throw InputError("MpcQpProblem: max_normal_force_N: expected >= 0 (or infinity), got " +
                     std::to_string(p.max_normal_force_N));
  }
}

void MpcQpSolver::condense(const MpcQpProblem& p) {
  const int nu = dims_.force_size(), N = dims_.horizon;
  // Free response (all forces zero): x_{k+1} = A_k x_k + d_k.
  free_states_.col(0) = p.x0;
  for (int k = 0; k < N; ++k) {
    free_states_.col(k + 1).noalias() = p.A[k] * free_states_.col(k);
    free_states_.col(k + 1) += p.d[k];
  }
  // Gradient g_c = 2 B_cᵀ λ_{c+1}, with λ_N = Q e_N and λ_s = Q e_s + A_sᵀ λ_{s+1}, e_s = x_free,s − x_ref,s.
  for (int s = N; s >= 1; --s) {
    error_ = free_states_.col(s) - p.x_ref.col(s - 1);
    lambda_next_.noalias() = p.Q * error_;
    if (s < N) lambda_next_.noalias() += p.A[s].transpose() * lambda_;
    lambda_.swap(lambda_next_);
    g_full_.segment(static_cast<Eigen::Index>(s - 1) * nu, nu).noalias() = 2.0 * p.B[s - 1].transpose() * lambda_;
  }
  // P_N = Q, P_s = Q + A_sᵀ P_{s+1} A_s: Hessian of the cost from step s on, in x_s.
  P_[N - 1] = p.Q;
  for (int s = N - 1; s >= 1; --s) {
    PA_.noalias() = P_[s] * p.A[s];
    P_[s - 1].noalias() = p.A[s].transpose() * PA_;
    P_[s - 1] += p.Q;
  }
  // H_{c1,c2} = 2 B_{c1}ᵀ Φ(c2+1, c1+1)ᵀ P_{c2+1} B_{c2} for c1 ≤ c2, built by Y ← A_{c1+1}ᵀ Y down the column.
  for (int c2 = 0; c2 < N; ++c2) {
    Y_.noalias() = P_[c2] * p.B[c2];
    auto diagonal = H_full_.block(static_cast<Eigen::Index>(c2) * nu, static_cast<Eigen::Index>(c2) * nu, nu, nu);
    diagonal.noalias() = 2.0 * p.B[c2].transpose() * Y_;
    diagonal += 2.0 * p.R;
    for (int c1 = c2 - 1; c1 >= 0; --c1) {
      Y_next_.noalias() = p.A[c1 + 1].transpose() * Y_;
      Y_.swap(Y_next_);
      // Lower triangle: block (c2, c1) = H_{c1,c2}ᵀ = 2 Yᵀ B_{c1}.
      H_full_.block(static_cast<Eigen::Index>(c2) * nu, static_cast<Eigen::Index>(c1) * nu, nu, nu).noalias() =
          2.0 * Y_.transpose() * p.B[c1];
    }
  }
}

void MpcQpSolver::reduce_and_constrain(const MpcQpProblem& p) {
  const int nc = dims_.contact_count, nu = dims_.force_size(), N = dims_.horizon;
  variable_of_.clear();
  row_key_.clear();
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < nc; ++i) {
      if (!p.in_contact(i, k)) continue;
      for (int a = 0; a < kForceDim; ++a) variable_of_.push_back(k * nu + kForceDim * i + a);
      for (int row = 0; row < kRowsPerContact; ++row) row_key_.push_back((k * nc + i) * kRowsPerContact + row);
    }
  }
  n_qp_ = static_cast<int>(variable_of_.size());
  m_qp_ = static_cast<int>(row_key_.size());
  // Lower triangle of the reduced Hessian (variable_of_ is increasing, so lower stays lower).
  for (int b = 0; b < n_qp_; ++b) {
    for (int a = b; a < n_qp_; ++a) H_(a, b) = H_full_(variable_of_[a], variable_of_[b]);
    g_(b) = g_full_(variable_of_[b]);
  }
  auto C = C_.topLeftCorner(m_qp_, n_qp_);
  C.setZero();
  const double mu = p.friction_coefficient;
  for (int c = 0; c < m_qp_ / kRowsPerContact; ++c) {
    const int row = kRowsPerContact * c, fx = kForceDim * c, fy = fx + 1, fz = fx + 2;
    // μ f_z ∓ f_x ≥ 0, μ f_z ∓ f_y ≥ 0, 0 ≤ f_z ≤ f_z,max.
    C(row + 0, fz) = mu, C(row + 0, fx) = -1.0;
    C(row + 1, fz) = mu, C(row + 1, fx) = 1.0;
    C(row + 2, fz) = mu, C(row + 2, fy) = -1.0;
    C(row + 3, fz) = mu, C(row + 3, fy) = 1.0;
    C(row + 4, fz) = 1.0;
    l_.segment(row, kRowsPerContact).setZero();
    u_.segment(row, kRowsPerContact - 1).setConstant(kInf);
    u_(row + 4) = p.max_normal_force_N;
  }
}

DenseQpView MpcQpSolver::condensed_qp() const {
  return {H_.topLeftCorner(n_qp_, n_qp_), g_.head(n_qp_), A_eq_.leftCols(n_qp_), b_eq_,
          C_.topLeftCorner(m_qp_, n_qp_), l_.head(m_qp_), u_.head(m_qp_)};
}

const MpcQpSolution& MpcQpSolver::solve(const MpcQpProblem& problem) {
  validate(problem);
  condense(problem);
  reduce_and_constrain(problem);
  if (n_qp_ == 0) {  // flight: nothing to decide
    write_solution(problem, QpStatus::Solved);
    return solution_;
  }
  const DenseQpView qp = condensed_qp();
  if (settings_.warm_start) {
    for (int r = 0; r < m_qp_; ++r) guess_(r) = previous_sides_(row_key_[r]);
    qp_solver_.solve(qp, guess_.head(m_qp_));
  } else {
    qp_solver_.solve(qp);
  }
  write_solution(problem, qp_solver_.result().status);
  return solution_;
}

void MpcQpSolver::write_solution(const MpcQpProblem& p, QpStatus status) {
  const int N = dims_.horizon;
  MpcQpSolution& s = solution_;
  s.status = status;
  s.iterations = n_qp_ == 0 ? 0 : qp_solver_.result().iterations;
  s.forces.setZero();
  previous_sides_.setZero();
  if (n_qp_ > 0) {
    const DenseQpResult& r = qp_solver_.result();
    const auto x = r.x();
    for (int a = 0; a < n_qp_; ++a) s.forces.data()[variable_of_[a]] = x(a);
    if (status == QpStatus::Solved) {
      const auto sides = r.active_sides();
      for (int row = 0; row < m_qp_; ++row) previous_sides_(row_key_[row]) = sides(row);
    }
  }
  // Predicted states by forward simulation (exact for the model; the condensed QP never forms them).
  s.states.col(0) = p.x0;
  s.cost = 0.0;
  for (int k = 0; k < N; ++k) {
    s.states.col(k + 1).noalias() = p.A[k] * s.states.col(k);
    s.states.col(k + 1).noalias() += p.B[k] * s.forces.col(k);
    s.states.col(k + 1) += p.d[k];
    error_ = s.states.col(k + 1) - p.x_ref.col(k);
    lambda_next_.noalias() = p.Q * error_;
    force_work_.noalias() = p.R * s.forces.col(k);
    s.cost += error_.dot(lambda_next_) + s.forces.col(k).dot(force_work_);
  }
}

}  // namespace aakd
