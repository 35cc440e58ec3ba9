#include "optimizer/qp_mpc.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/Jacobi>
#include <algorithm>
#include <array>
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
/// Rows of one contact-step are linearly dependent when the 3-D determinant (or cross product) of their normals is
/// below this fraction of the product of their lengths. The normals are O(1) ([∓1, 0, μ], [0, 0, 1]), so only an
/// exact dependency (the pyramid's apex, or μ = 0) comes close.
constexpr double kDependencyTolerance = 1e-12;
/// Breakdown of the range-space update: the Schur complement nᵀH⁻¹n − wᵀS⁻¹w of a row judged independent must stay
/// above this fraction of nᵀH⁻¹n (round-off is ~1e-16 times the condition of H, ~1e7 here).
constexpr double kSchurBreakdown = 1e-14;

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
  H_.setZero(n_max, n_max);
  g_.setZero(n_max);
  A_eq_.setZero(0, n_max);
  b_eq_.setZero(0);
  C_.setZero(m_max, n_max);
  l_.setZero(m_max);
  u_.setZero(m_max);
  variable_of_.reserve(n_max);
  row_key_.reserve(m_max);
  stage_size_.assign(N, 0);
  stage_offset_.assign(N, 0);
  stage_of_contact_step_.reserve(N * dims.contact_count);
  previous_sides_.setZero(m_max);
  guess_.setZero(m_max);
  B_red_.assign(N, Eigen::MatrixXd::Zero(nx, nu));
  R_red_.assign(N, Eigen::MatrixXd::Zero(nu, nu));
  PB_.assign(N, Eigen::MatrixXd::Zero(nx, nu));
  G_.assign(N, Eigen::MatrixXd::Zero(nu, nu));
  K_.assign(N, Eigen::MatrixXd::Zero(nu, nx));
  GBt_.assign(N, Eigen::MatrixXd::Zero(nu, nx));
  A_closed_.assign(N, Eigen::MatrixXd::Zero(nx, nx));
  P_stage_.assign(N + 1, Eigen::MatrixXd::Zero(nx, nx));
  M_.setZero(nx, nx);
  feedforward_.setZero(nu, N);
  for (Eigen::VectorXd* v : {&costate_, &costate_sum_, &state_, &state_next_}) v->setZero(nx);
  stage_rhs_.setZero(nu);
  for (Eigen::VectorXd* v : {&x_, &y_, &z_, &v_}) v->setZero(n_max);
  // At most n linearly independent rows are active at once.
  Y_active_.setZero(n_max, n_max);
  L_active_.setZero(n_max, n_max);
  w_.setZero(n_max);
  r_.setZero(n_max);
  multipliers_.setZero(n_max);
  active_.reserve(n_max);
  in_active_.setZero(m_max);
  result_.x_.setZero(n_max);
  result_.y_eq_.setZero(0);
  result_.z_in_.setZero(m_max);
  result_.active_sides_.setZero(m_max);
  result_.redundant_rows_.setZero(0);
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

void MpcQpSolver::select_contacts(const MpcQpProblem& p) {
  const int nc = dims_.contact_count, nu = dims_.force_size(), N = dims_.horizon;
  variable_of_.clear();
  row_key_.clear();
  stage_of_contact_step_.clear();
  for (int k = 0; k < N; ++k) {
    stage_offset_[k] = static_cast<int>(variable_of_.size());
    for (int i = 0; i < nc; ++i) {
      if (!p.in_contact(i, k)) continue;
      for (int a = 0; a < kForceDim; ++a) variable_of_.push_back(k * nu + kForceDim * i + a);
      for (int row = 0; row < kRowsPerContact; ++row) row_key_.push_back((k * nc + i) * kRowsPerContact + row);
      stage_of_contact_step_.push_back(k);
    }
    stage_size_[k] = static_cast<int>(variable_of_.size()) - stage_offset_[k];
  }
  n_qp_ = static_cast<int>(variable_of_.size());
  m_qp_ = static_cast<int>(row_key_.size());
}

void MpcQpSolver::reduce_and_constrain(const MpcQpProblem& p) {
  // Lower triangle of the reduced Hessian (variable_of_ is increasing, so lower stays lower).
  for (int b = 0; b < n_qp_; ++b) {
    for (int a = b; a < n_qp_; ++a) H_(a, b) = H_full_(variable_of_[a], variable_of_[b]);
    g_(b) = g_full_(variable_of_[b]);
  }
  auto C = C_.topLeftCorner(m_qp_, n_qp_);
  C.setZero();
  for (int c = 0; c < m_qp_ / kRowsPerContact; ++c) {
    // μ f_z ∓ f_x ≥ 0, μ f_z ∓ f_y ≥ 0, 0 ≤ f_z ≤ f_z,max.
    for (int row = 0; row < kRowsPerContact; ++row) {
      C.row(kRowsPerContact * c + row).segment<kForceDim>(kForceDim * c) =
          row_normal(kRowsPerContact * c + row, p.friction_coefficient).transpose();
    }
    l_.segment(kRowsPerContact * c, kRowsPerContact).setZero();
    u_.segment(kRowsPerContact * c, kRowsPerContact - 1).setConstant(kInf);
    u_(kRowsPerContact * c + kRowsPerContact - 1) = p.max_normal_force_N;
  }
}

Eigen::Vector3d MpcQpSolver::row_normal(int row, double mu) const {
  switch (row % kRowsPerContact) {
    case 0: return {-1.0, 0.0, mu};
    case 1: return {1.0, 0.0, mu};
    case 2: return {0.0, -1.0, mu};
    case 3: return {0.0, 1.0, mu};
    default: return {0.0, 0.0, 1.0};
  }
}

DenseQpView MpcQpSolver::condensed_qp(const MpcQpProblem& problem) {
  validate(problem);
  select_contacts(problem);
  condense(problem);
  reduce_and_constrain(problem);
  return {H_.topLeftCorner(n_qp_, n_qp_), g_.head(n_qp_), A_eq_.leftCols(n_qp_), b_eq_,
          C_.topLeftCorner(m_qp_, n_qp_), l_.head(m_qp_), u_.head(m_qp_)};
}

const DenseQpResult& MpcQpSolver::qp_result() const {
  return settings_.method == MpcQpMethod::Condensed ? qp_solver_.result() : result_;
}

void MpcQpSolver::fill_guess() {
  for (int r = 0; r < m_qp_; ++r) guess_(r) = previous_sides_(row_key_[r]);
}

const MpcQpSolution& MpcQpSolver::solve(const MpcQpProblem& problem) {
  validate(problem);
  select_contacts(problem);
  if (n_qp_ == 0) {  // flight: nothing to decide
    iterations_ = 0;
    active_.clear();
    write_riccati_result(QpStatus::Solved);
    write_solution(problem, QpStatus::Solved);
    return solution_;
  }
  if (settings_.warm_start) fill_guess();
  if (settings_.method == MpcQpMethod::Condensed) {
    condense(problem);
    reduce_and_constrain(problem);
    const DenseQpView qp{H_.topLeftCorner(n_qp_, n_qp_), g_.head(n_qp_), A_eq_.leftCols(n_qp_), b_eq_,
                         C_.topLeftCorner(m_qp_, n_qp_), l_.head(m_qp_), u_.head(m_qp_)};
    if (settings_.warm_start) {
      qp_solver_.solve(qp, guess_.head(m_qp_));
    } else {
      qp_solver_.solve(qp);
    }
    write_solution(problem, qp_solver_.result().status);
    return solution_;
  }
  const bool finite = problem.x0.allFinite() && problem.x_ref.allFinite() && problem.Q.allFinite() &&
                      std::all_of(problem.A.begin(), problem.A.end(), [](const auto& m) { return m.allFinite(); }) &&
                      std::all_of(problem.B.begin(), problem.B.end(), [](const auto& m) { return m.allFinite(); }) &&
                      std::all_of(problem.d.begin(), problem.d.end(), [](const auto& m) { return m.allFinite(); });
  iterations_ = 0;
  active_.clear();
  x_.head(n_qp_).setZero();
  QpStatus status = QpStatus::NumericalError;
  if (finite && factorize(problem)) status = riccati_active_set(problem, settings_.warm_start);
  write_riccati_result(status);
  write_solution(problem, status);
  return solution_;
}

bool MpcQpSolver::factorize(const MpcQpProblem& p) {
  const int nc = dims_.contact_count, N = dims_.horizon;
  // Reduced B_k, R_k: the columns (and rows) of the contacts in contact at step k.
  for (int k = 0; k < N; ++k) {
    int column = 0;
    for (int i = 0; i < nc; ++i) {
      if (!p.in_contact(i, k)) continue;
      B_red_[k].middleCols<kForceDim>(column) = p.B[k].middleCols<kForceDim>(kForceDim * i);
      int other_column = 0;
      for (int j = 0; j < nc; ++j) {
        if (!p.in_contact(j, k)) continue;
        R_red_[k].block<kForceDim, kForceDim>(column, other_column) =
            p.R.block<kForceDim, kForceDim>(kForceDim * i, kForceDim * j);
        other_column += kForceDim;
      }
      column += kForceDim;
    }
  }
  // Backward Riccati recursion on V_k(x) = ½xᵀP_k x (+ linear terms in lq_solve): P_N = 2Q,
  // P_k = 2Q + A_kᵀ(P_{k+1}A_k + P_{k+1}B_k K_k) for k ≥ 1 (P_0 is not needed: x_0 is data).
  P_stage_[N] = 2.0 * p.Q;
  for (int k = N - 1; k >= 0; --k) {
    const int nu = stage_size_[k];
    const Eigen::MatrixXd& A = p.A[k];
    const Eigen::MatrixXd& P = P_stage_[k + 1];
    M_.noalias() = P * A;
    if (nu > 0) {
      const auto B = B_red_[k].leftCols(nu);
      auto PB = PB_[k].leftCols(nu);
      auto G = G_[k].topLeftCorner(nu, nu);
      auto K = K_[k].topRows(nu);
      PB.noalias() = P * B;
      G = 2.0 * R_red_[k].topLeftCorner(nu, nu);
      G.noalias() += B.transpose() * PB;
      Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(G);
      if (llt.info() != Eigen::Success || !G.diagonal().allFinite()) return false;
      K.noalias() = -PB.transpose() * A;
      G.triangularView<Eigen::Lower>().solveInPlace(K);
      G.triangularView<Eigen::Lower>().transpose().solveInPlace(K);
      M_.noalias() += PB * K;
      auto GBt = GBt_[k].topRows(nu);  // G⁻¹Bᵀ
      GBt = B.transpose();
      G.triangularView<Eigen::Lower>().solveInPlace(GBt);
      G.triangularView<Eigen::Lower>().transpose().solveInPlace(GBt);
      A_closed_[k] = A;
      A_closed_[k].noalias() += B * K;
    } else {
      A_closed_[k] = A;
    }
    if (k == 0) break;
    Eigen::MatrixXd& P_k = P_stage_[k];
    P_k.noalias() = A.transpose() * M_;
    P_k += 2.0 * p.Q;
    // Keep P_k exactly symmetric so that round-off does not accumulate over the horizon.
    for (Eigen::Index j = 0; j < P_k.cols(); ++j) {
      for (Eigen::Index i = j + 1; i < P_k.rows(); ++i) P_k(i, j) = P_k(j, i) = 0.5 * (P_k(i, j) + P_k(j, i));
    }
  }
  return true;
}

void MpcQpSolver::lq_solve(const MpcQpProblem& p, const Eigen::VectorXd* v, int last_stage, bool offsets,
                           Eigen::Ref<Eigen::VectorXd> out) {
  const int N = dims_.horizon;
  // Backward: costate_ = linear term of V_{k+1}; stage k picks f_k = K_k x_k + feedforward_k with
  // feedforward_k = G_k⁻¹(v_k − B_kᵀc), c = costate + P_{k+1}d_k, and the costate of V_k is (A_k + B_k K_k)ᵀc − K_kᵀv_k.
  if (offsets) {
    costate_.noalias() = -2.0 * p.Q * p.x_ref.col(N - 1);
  } else {
    costate_.setZero();
  }
  for (int k = N - 1; k >= 0; --k) {
    const int nu = stage_size_[k];
    if (!offsets && k > last_stage) {  // no linear term from here on: V_{k+1} stays purely quadratic
      feedforward_.col(k).head(nu).setZero();
      continue;
    }
    costate_sum_ = costate_;
    if (offsets) costate_sum_.noalias() += P_stage_[k + 1] * p.d[k];
    const bool has_v = v != nullptr && k == last_stage && nu > 0;
    if (nu > 0) {
      auto feedforward = feedforward_.col(k).head(nu);
      feedforward.noalias() = -GBt_[k].topRows(nu) * costate_sum_;
      if (has_v) {
        auto v_k = stage_rhs_.head(nu);
        v_k = v->segment(stage_offset_[k], nu);
        const auto G = G_[k].topLeftCorner(nu, nu);
        G.triangularView<Eigen::Lower>().solveInPlace(v_k);
        G.triangularView<Eigen::Lower>().transpose().solveInPlace(v_k);
        feedforward += v_k;
      }
    }
    if (k == 0) break;
    costate_.noalias() = A_closed_[k].transpose() * costate_sum_;
    if (has_v) costate_.noalias() -= K_[k].topRows(nu).transpose() * v->segment(stage_offset_[k], nu);
    if (offsets) costate_.noalias() -= 2.0 * p.Q * p.x_ref.col(k - 1);
  }
  // Forward: x_0 = x0 (or 0), f_k = K_k x_k + feedforward_k, x_{k+1} = (A_k + B_k K_k) x_k + B_k feedforward_k (+ d_k).
  if (offsets) {
    state_ = p.x0;
  } else {
    state_.setZero();
  }
  for (int k = 0; k < N; ++k) {
    const int nu = stage_size_[k];
    if (nu > 0) {
      auto f = out.segment(stage_offset_[k], nu);
      f = feedforward_.col(k).head(nu);
      f.noalias() += K_[k].topRows(nu) * state_;
    }
    if (k == N - 1) break;
    state_next_.noalias() = A_closed_[k] * state_;
    if (nu > 0) state_next_.noalias() += B_red_[k].leftCols(nu) * feedforward_.col(k).head(nu);
    if (offsets) state_next_ += p.d[k];
    state_.swap(state_next_);
  }
}

bool MpcQpSolver::dependent_on_active(int contact_step, const Eigen::Vector3d& normal) const {
  std::array<Eigen::Vector3d, kForceDim> others;
  int count = 0;
  for (const ActiveRow& a : active_) {
    if (a.contact_step != contact_step) continue;
    if (count == kForceDim) return true;  // (never reached: three independent rows already span R³)
    others[count++] = a.normal;
  }
  const double scale = normal.norm();
  switch (count) {
    case 0: return false;
    case 1: return others[0].cross(normal).norm() <= kDependencyTolerance * others[0].norm() * scale;
    case 2:
      return std::abs(others[0].cross(others[1]).dot(normal)) <=
             kDependencyTolerance * others[0].norm() * others[1].norm() * scale;
    default: return true;
  }
}

QpStatus MpcQpSolver::riccati_active_set(const MpcQpProblem& p, bool use_guess) {
  const int n = n_qp_, m = m_qp_;
  const double mu = p.friction_coefficient;
  const DenseQpSettings& s = settings_.qp;
  auto x = x_.head(n);
  in_active_.head(m).setZero();
  lq_solve(p, nullptr, dims_.horizon - 1, true, x);  // unconstrained minimum −H⁻¹g
  if (!x.allFinite()) return QpStatus::NumericalError;

  while (true) {
    // The most violated row (rows of the guess first), as in DenseQpSolver.
    const double x_inf = x.lpNorm<Eigen::Infinity>();
    int best_row = -1, best_side = 0;
    double best_score = 0.0;
    bool best_guessed = false;
    auto consider = [&](int row, int side, double violation, double tolerance, double normal_norm) {
      if (violation <= tolerance || in_active_(row) != 0) return;
      const bool guessed = use_guess && guess_(row) == side;
      const double score = violation / normal_norm;
      if ((guessed && !best_guessed) || (guessed == best_guessed && score > best_score)) {
        best_row = row;
        best_side = side;
        best_score = score;
        best_guessed = guessed;
      }
    };
    const double friction_norm = std::sqrt(1.0 + mu * mu);
    const double friction_tolerance = s.primal_tolerance * std::max(1.0, friction_norm * x_inf);
    const double lower_tolerance = s.primal_tolerance * std::max(1.0, x_inf);
    const double upper_tolerance = s.primal_tolerance * std::max({1.0, p.max_normal_force_N, x_inf});
    for (int c = 0; c < m / kRowsPerContact; ++c) {
      const int row = kRowsPerContact * c;
      const Eigen::Vector3d f = x.segment<kForceDim>(kForceDim * c);
      // Friction rows are μf_z ∓ f ≥ 0 (lower bound 0); the last row 0 ≤ f_z ≤ f_z,max.
      consider(row + 0, 1, f.x() - mu * f.z(), friction_tolerance, friction_norm);
      consider(row + 1, 1, -f.x() - mu * f.z(), friction_tolerance, friction_norm);
      consider(row + 2, 1, f.y() - mu * f.z(), friction_tolerance, friction_norm);
      consider(row + 3, 1, -f.y() - mu * f.z(), friction_tolerance, friction_norm);
      consider(row + 4, 1, -f.z(), lower_tolerance, 1.0);
      consider(row + 4, -1, f.z() - p.max_normal_force_N, upper_tolerance, 1.0);
    }
    if (best_row < 0) return QpStatus::Solved;

    const int contact_step = best_row / kRowsPerContact;
    const int first = kForceDim * contact_step;
    const Eigen::Vector3d normal = best_side * row_normal(best_row, mu);
    const double rhs = best_side > 0 ? 0.0 : -p.max_normal_force_N;
    // y = H⁻¹n for the candidate's normal n (non-zero at one stage only).
    auto v = v_.head(n);
    v.setZero();
    v.segment<kForceDim>(first) = normal;
    auto y = y_.head(n);
    lq_solve(p, &v_, stage_of_contact_step_[contact_step], false, y);
    const double n_y = normal.dot(y.segment<kForceDim>(first));
    double candidate_multiplier = 0.0;
    while (true) {
      if (++iterations_ > s.max_iterations) return QpStatus::MaxIterations;
      const int q = static_cast<int>(active_.size());
      // w = NᵀH⁻¹n, then l = L⁻¹w and the dual direction r = S⁻¹w (S = NᵀH⁻¹N = LLᵀ).
      auto w = w_.head(q);
      for (int j = 0; j < q; ++j) w(j) = active_[j].normal.dot(y.segment<kForceDim>(kForceDim * active_[j].contact_step));
      const auto L = L_active_.topLeftCorner(q, q);
      L.triangularView<Eigen::Lower>().solveInPlace(w);
      const double schur = n_y - w.squaredNorm();
      auto r = r_.head(q);
      r = w;
      L.triangularView<Eigen::Lower>().transpose().solveInPlace(r);
      const bool dependent = dependent_on_active(contact_step, normal);
      if (!dependent && !(schur > kSchurBreakdown * n_y)) return QpStatus::NumericalError;
      // Partial (dual) step: the largest step keeping the active multipliers non-negative.
      double t_dual = kInf;
      int blocking = -1;
      for (int j = 0; j < q; ++j) {
        if (r(j) > 0.0 && multipliers_(j) / r(j) < t_dual) {
          t_dual = multipliers_(j) / r(j);
          blocking = j;
        }
      }
      const double violation = normal.dot(x.segment<kForceDim>(first)) - rhs;
      const double t_primal = dependent ? kInf : -violation / schur;
      if (!std::isfinite(t_primal) && !std::isfinite(t_dual)) return QpStatus::Infeasible;
      const double t = std::min(t_primal, t_dual);
      if (std::isfinite(t_primal)) {
        auto z = z_.head(n);  // primal direction H⁻¹n − H⁻¹N r
        z = y;
        z.noalias() -= Y_active_.topLeftCorner(n, q) * r;
        x += t * z;
      }
      multipliers_.head(q) -= t * r;
      candidate_multiplier += t;
      if (t_primal <= t_dual) {
        // Add: S gains the row [wᵀ S_pp], so L gains [lᵀ √schur].
        Y_active_.col(q).head(n) = y;
        L_active_.row(q).head(q) = w.transpose();
        L_active_(q, q) = std::sqrt(schur);
        multipliers_(q) = candidate_multiplier;
        active_.push_back({best_row, contact_step, best_side, normal});
        in_active_(best_row) = best_side;
        break;
      }
      in_active_(active_[blocking].row) = 0;
      drop_active(blocking);
    }
    if (!x.allFinite()) return QpStatus::NumericalError;
  }
}

void MpcQpSolver::drop_active(int position) {
  const int q = static_cast<int>(active_.size());
  const int n = n_qp_;
  for (int j = position; j < q - 1; ++j) {
    Y_active_.col(j).head(n) = Y_active_.col(j + 1).head(n);
    L_active_.row(j).head(q) = L_active_.row(j + 1).head(q);
    multipliers_(j) = multipliers_(j + 1);
  }
  active_.erase(active_.begin() + position);
  // Rows from `position` on now reach one column past the diagonal; rotations on column pairs (which keep LLᵀ)
  // restore the lower-triangular form.
  for (int j = position; j < q - 1; ++j) {
    Eigen::JacobiRotation<double> rotation;
    double combined = 0.0;
    rotation.makeGivens(L_active_(j, j), L_active_(j, j + 1), &combined);
    L_active_(j, j) = combined;
    L_active_(j, j + 1) = 0.0;
    if (j + 1 < q - 1) L_active_.block(j + 1, 0, q - 2 - j, q).applyOnTheRight(j, j + 1, rotation);
  }
}

void MpcQpSolver::write_riccati_result(QpStatus status) {
  DenseQpResult& r = result_;
  r.status = status;
  r.iterations = iterations_;
  r.n_ = n_qp_;
  r.m_eq_ = 0;
  r.m_in_ = m_qp_;
  r.x_.head(n_qp_) = x_.head(n_qp_);
  r.z_in_.head(m_qp_).setZero();
  r.active_sides_.head(m_qp_).setZero();
  r.redundant_equalities = 0;
  for (std::size_t j = 0; j < active_.size(); ++j) {
    r.z_in_(active_[j].row) = active_[j].side * multipliers_(static_cast<Eigen::Index>(j));
    r.active_sides_(active_[j].row) = active_[j].side;
  }
}

double MpcQpSolver::free_response_cost(const MpcQpProblem& p) {
  state_ = p.x0;
  double cost = 0.0;
  for (int k = 0; k < dims_.horizon; ++k) {
    state_next_.noalias() = p.A[k] * state_;
    state_next_ += p.d[k];
    state_.swap(state_next_);
    error_ = state_ - p.x_ref.col(k);
    lambda_next_.noalias() = p.Q * error_;
    cost += error_.dot(lambda_next_);
  }
  return cost;
}

void MpcQpSolver::write_solution(const MpcQpProblem& p, QpStatus status) {
  const int N = dims_.horizon;
  MpcQpSolution& s = solution_;
  s.status = status;
  s.iterations = n_qp_ == 0 ? 0 : qp_result().iterations;
  s.forces.setZero();
  previous_sides_.setZero();
  if (n_qp_ > 0) {
    const DenseQpResult& r = qp_result();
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
  // The condensed objective ½fᵀHf + gᵀf is the cost less its value at f = 0.
  if (settings_.method == MpcQpMethod::Riccati) result_.objective = s.cost - free_response_cost(p);
}

}  // namespace aakd
