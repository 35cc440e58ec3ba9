#include "optimizer/qp_dense.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Jacobi>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "models/error.hpp"

namespace aakd {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Row norms below this are treated as zero rows when scaling violations.
constexpr double kTinyRowNorm = 1e-300;
/// Relative tolerance of the unbounded-ray certificate (‖H r‖, A_eq r, C r against a unit ray r).
constexpr double kRayTolerance = 1e-8;
/// Two successive proximal steps are "the same step" (a ray being followed) within this relative difference.
constexpr double kRepeatedStepTolerance = 1e-6;
/// Negative eigenvalues of H within this fraction of the largest count as round-off on a zero eigenvalue.
constexpr double kNegativeCurvatureTolerance = 1e-10;

void demand_size(bool ok, const char* what, Eigen::Index expected, Eigen::Index got) {
  if (!ok) {
    throw InputError("DenseQpSolver: " + std::string(what) + ": expected " + std::to_string(expected) + ", got " +
                     std::to_string(got));
  }
}

/// out = H x reading only the lower triangle of H, column by column. (Eigen's selfadjoint and triangular products
/// trip g++ 12's -Wmaybe-uninitialized inside Eigen, which CI turns into an error.)
template <class Out>
void lower_symmetric_times(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& x,
                           Out&& out) {
  const Eigen::Index n = H.rows();
  out = H.diagonal().cwiseProduct(x);
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index below = n - j - 1;
    if (below == 0) continue;
    out.tail(below) += x(j) * H.col(j).tail(below);
    out(j) += H.col(j).tail(below).dot(x.tail(below));
  }
}

}  // namespace

std::string_view to_string(QpStatus status) {
  switch (status) {
    case QpStatus::Solved: return "solved";
    case QpStatus::Infeasible: return "infeasible";
    case QpStatus::Unbounded: return "unbounded";
    case QpStatus::NonConvex: return "non-convex (H has a negative eigenvalue)";
    case QpStatus::MaxIterations: return "iteration limit reached";
    case QpStatus::NumericalError: return "numerical error";
  }
  return "unknown";
}

DenseQp::DenseQp(int n, int m_eq, int m_in)
    : H(Eigen::MatrixXd::Zero(n, n)),
      g(Eigen::VectorXd::Zero(n)),
      A_eq(Eigen::MatrixXd::Zero(m_eq, n)),
      b_eq(Eigen::VectorXd::Zero(m_eq)),
      C(Eigen::MatrixXd::Zero(m_in, n)),
      l(Eigen::VectorXd::Constant(m_in, -kInf)),
      u(Eigen::VectorXd::Constant(m_in, kInf)) {}

DenseQpSolver::DenseQpSolver(int max_variables, int max_equalities, int max_inequalities, DenseQpSettings settings)
    : settings_(settings),
      max_n_(max_variables),
      max_eq_(max_equalities),
      max_in_(max_inequalities) {
  if (max_variables < 1 || max_equalities < 0 || max_inequalities < 0) {
    throw InputError("DenseQpSolver: sizes: expected n >= 1, m_eq >= 0, m_in >= 0, got " +
                     std::to_string(max_variables) + ", " + std::to_string(max_equalities) + ", " +
                     std::to_string(max_inequalities));
  }
  const int n = max_n_;
  const int max_active = n + 1;  // at most n linearly independent normals plus the candidate
  H_work_.resize(n, n);
  J_.resize(n, n);
  R_.setZero(n, n + 1);
  for (Eigen::VectorXd* v : {&x_, &g_eff_, &normal_, &d_, &z_, &x_prev_, &step_, &step_prev_}) v->setZero(n);
  r_.setZero(max_active);
  u_.setZero(max_active);
  slack_.setZero(max_in_);
  row_norm_.setZero(max_in_);
  active_.reserve(max_active);
  in_active_.setZero(max_in_);
  proximal_guess_.setZero(max_in_);
  redundant_.setZero(max_eq_);
  result_.x_.setZero(n);
  result_.y_eq_.setZero(max_eq_);
  result_.z_in_.setZero(max_in_);
  result_.active_sides_.setZero(max_in_);
  result_.redundant_rows_.setZero(max_eq_);
}

const DenseQpResult& DenseQpSolver::solve(const DenseQpView& qp) { return solve_impl(qp, nullptr); }

const DenseQpResult& DenseQpSolver::solve(const DenseQpView& qp, Eigen::Ref<const Eigen::VectorXi> active_guess) {
  demand_size(active_guess.size() == qp.C.rows(), "active_guess size", qp.C.rows(), active_guess.size());
  proximal_guess_.head(active_guess.size()) = active_guess;
  return solve_impl(qp, &proximal_guess_);
}

const DenseQpResult& DenseQpSolver::solve_impl(const DenseQpView& qp, const Eigen::VectorXi* guess) {
  const Eigen::Index n = qp.H.rows();
  const Eigen::Index m_eq = qp.A_eq.rows();
  const Eigen::Index m_in = qp.C.rows();
  demand_size(n >= 1 && n <= max_n_, "number of variables (H rows, at most the construction size)", max_n_, n);
  demand_size(qp.H.cols() == n, "H columns", n, qp.H.cols());
  demand_size(qp.g.size() == n, "g size", n, qp.g.size());
  demand_size(m_eq <= max_eq_, "equality rows (at most the construction size)", max_eq_, m_eq);
  demand_size(qp.A_eq.cols() == n || m_eq == 0, "A_eq columns", n, qp.A_eq.cols());
  demand_size(qp.b_eq.size() == m_eq, "b_eq size", m_eq, qp.b_eq.size());
  demand_size(m_in <= max_in_, "inequality rows (at most the construction size)", max_in_, m_in);
  demand_size(qp.C.cols() == n || m_in == 0, "C columns", n, qp.C.cols());
  demand_size(qp.l.size() == m_in, "l size", m_in, qp.l.size());
  demand_size(qp.u.size() == m_in, "u size", m_in, qp.u.size());

  n_ = static_cast<int>(n);
  iterations_ = 0;
  q_ = 0;
  active_.clear();
  in_active_.head(m_in).setZero();
  redundant_.head(m_eq).setZero();
  x_.head(n).setZero();

  const bool data_finite = qp.H.allFinite() && qp.g.allFinite() && (m_eq == 0 || qp.A_eq.allFinite()) &&
                           qp.b_eq.allFinite() && (m_in == 0 || qp.C.allFinite()) && !qp.l.hasNaN() &&
                           !qp.u.hasNaN();
  if (!data_finite) {
    write_result(qp, QpStatus::NumericalError);
    return result_;
  }
  if (m_in > 0 && (qp.l.array() > qp.u.array()).any()) {
    write_result(qp, QpStatus::Infeasible);
    return result_;
  }
  if (m_in > 0) row_norm_.head(m_in) = qp.C.rowwise().norm();

  // Strictly convex? Try the Cholesky factor of H itself first (the WBIC and MPC case).
  auto H_work = H_work_.topLeftCorner(n, n);
  H_work.triangularView<Eigen::Lower>() = qp.H;
  double rho = 0.0;
  bool strictly_convex = false;
  {
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(H_work);
    if (llt.info() == Eigen::Success) {
      const auto pivots = H_work.diagonal().cwiseAbs2();
      strictly_convex = pivots.minCoeff() > settings_.definiteness_ratio * pivots.maxCoeff();
    }
  }
  if (!strictly_convex) {
    // Semidefinite or indefinite: the eigenvalues give the inertia (a local solver, allocating: this path is off the
    // hot path). Not a pivoted LDLT: on a semidefinite H it can meet an exactly zero pivot above a column of
    // round-off and report failure (rank 3 of 8 under AVX-512 + FMA), though the matrix is convex to rounding.
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(qp.H.selfadjointView<Eigen::Lower>(),
                                                               Eigen::EigenvaluesOnly);
    const auto& lambda = eigen.eigenvalues();
    if (eigen.info() != Eigen::Success || !lambda.allFinite()) {
      write_result(qp, QpStatus::NumericalError);
      return result_;
    }
    const double scale = std::max(1.0, lambda.cwiseAbs().maxCoeff());
    if (lambda.minCoeff() < -kNegativeCurvatureTolerance * scale) {
      write_result(qp, QpStatus::NonConvex);
      return result_;
    }
    rho = settings_.proximal_weight * std::max(1.0, qp.H.diagonal().cwiseAbs().maxCoeff());
    H_work.triangularView<Eigen::Lower>() = qp.H;
    H_work.diagonal().array() += rho;
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(H_work);
    if (llt.info() != Eigen::Success) {
      write_result(qp, QpStatus::NumericalError);
      return result_;
    }
  }
  // J = L⁻ᵀ: the dual method works in the basis where the Hessian is the identity.
  // Column j of L⁻¹ is zero above row j, so solve only the trailing block (a third of the flops of a full
  // triangular solve against the identity, and measured 5x faster than Eigen's matrix solve at n = 180).
  auto J = J_.topLeftCorner(n, n);
  J.setZero();
  for (Eigen::Index j = 0; j < n; ++j) {
    J(j, j) = 1.0;
    auto column = J.col(j).tail(n - j);
    H_work.bottomRightCorner(n - j, n - j).triangularView<Eigen::Lower>().solveInPlace(column);
  }
  J.transposeInPlace();

  if (strictly_convex) {
    g_eff_.head(n) = qp.g;
    write_result(qp, dual_active_set(qp, g_eff_, guess));
    return result_;
  }

  // Proximal point: x⁺ = argmin f(x) + ρ/2 ‖x − x_prev‖² subject to the constraints, until x⁺ = x_prev.
  x_prev_.head(n).setZero();
  step_prev_.head(n).setZero();
  for (int k = 0; k < settings_.max_proximal_iterations; ++k) {
    g_eff_.head(n) = qp.g - rho * x_prev_.head(n);
    const QpStatus status = dual_active_set(qp, g_eff_, guess);
    if (status != QpStatus::Solved) {
      write_result(qp, status);
      return result_;
    }
    // Later proximal solves start from this one's active set.
    proximal_guess_.head(m_in) = in_active_.head(m_in);
    guess = &proximal_guess_;
    step_.head(n) = x_.head(n) - x_prev_.head(n);
    const double step_norm = step_.head(n).lpNorm<Eigen::Infinity>();
    if (step_norm <= settings_.primal_tolerance * (1.0 + x_.head(n).lpNorm<Eigen::Infinity>())) {
      write_result(qp, QpStatus::Solved);
      return result_;
    }
    const bool repeated = k > 0 && (step_.head(n) - step_prev_.head(n)).lpNorm<Eigen::Infinity>() <=
                                       kRepeatedStepTolerance * step_norm;
    if (repeated && is_descent_ray(qp, step_.head(n) / step_.head(n).norm())) {
      write_result(qp, QpStatus::Unbounded);
      return result_;
    }
    step_prev_.head(n) = step_.head(n);
    x_prev_.head(n) = x_.head(n);
  }
  write_result(qp, QpStatus::MaxIterations);
  return result_;
}

QpStatus DenseQpSolver::dual_active_set(const DenseQpView& qp, const Eigen::VectorXd& g_eff,
                                        const Eigen::VectorXi* guess) {
  const int n = n_;
  const Eigen::Index m_eq = qp.A_eq.rows();
  const Eigen::Index m_in = qp.C.rows();
  auto J = J_.topLeftCorner(n, n);
  auto x = x_.head(n);
  // Unconstrained minimum x = −H⁻¹g = −J Jᵀ g.
  d_.head(n).noalias() = J.transpose() * g_eff.head(n);
  x.noalias() = -J * d_.head(n);
  q_ = 0;
  active_.clear();
  in_active_.head(m_in).setZero();
  redundant_.head(m_eq).setZero();

  auto dependent = [&] { return d_.segment(q_, n - q_).norm() <= settings_.dependency_tolerance * d_.head(n).norm(); };
  // Violation accepted for a row: relative to the size of the terms in it (see DenseQpSettings::primal_tolerance).
  auto tolerance = [&](double row_norm, double bound, double x_inf) {
    return settings_.primal_tolerance * std::max({1.0, std::abs(bound), row_norm * x_inf});
  };

  // Equalities first: each is added with a full step (its multiplier has no sign).
  for (Eigen::Index i = 0; i < m_eq; ++i) {
    if (++iterations_ > settings_.max_iterations) return QpStatus::MaxIterations;
    const ActiveEntry entry{static_cast<int>(i), RowKind::Equality};
    load_normal(qp, entry);
    step_directions();
    const double residual = normal_.head(n).dot(x) - qp.b_eq(i);
    if (dependent()) {
      if (std::abs(residual) <= tolerance(normal_.head(n).norm(), qp.b_eq(i), x.lpNorm<Eigen::Infinity>())) {
        redundant_(i) = 1;
        continue;
      }
      return QpStatus::Infeasible;
    }
    const double t = -residual / z_.head(n).dot(normal_.head(n));
    x += t * z_.head(n);
    u_.head(q_) -= t * r_.head(q_);
    u_(q_) = t;
    add_to_active_set(entry);
  }

  // Inequalities: add the most violated one (guessed rows first), with dual steps dropping blocking constraints.
  while (m_in > 0) {
    slack_.head(m_in).noalias() = qp.C * x;
    const double x_inf = x.lpNorm<Eigen::Infinity>();
    int best_row = -1;
    RowKind best_kind = RowKind::Lower;
    double best_score = 0.0;
    bool best_guessed = false;
    for (Eigen::Index i = 0; i < m_in; ++i) {
      if (in_active_(i) != 0) continue;
      const double s = slack_(i);
      RowKind kind;
      double violation;
      if (qp.l(i) - s > tolerance(row_norm_(i), qp.l(i), x_inf)) {
        kind = RowKind::Lower;
        violation = qp.l(i) - s;
      } else if (s - qp.u(i) > tolerance(row_norm_(i), qp.u(i), x_inf)) {
        kind = RowKind::Upper;
        violation = s - qp.u(i);
      } else {
        continue;
      }
      const bool guessed = guess != nullptr && (*guess)(i) == (kind == RowKind::Lower ? 1 : -1);
      const double score = violation / std::max(row_norm_(i), kTinyRowNorm);
      if ((guessed && !best_guessed) || (guessed == best_guessed && score > best_score)) {
        best_row = static_cast<int>(i);
        best_kind = kind;
        best_score = score;
        best_guessed = guessed;
      }
    }
    if (best_row < 0) break;  // primal feasible: optimal

    const ActiveEntry candidate{best_row, best_kind};
    load_normal(qp, candidate);
    const double rhs = row_rhs(qp, candidate);
    u_(q_) = 0.0;
    while (true) {
      if (++iterations_ > settings_.max_iterations) return QpStatus::MaxIterations;
      step_directions();
      // Partial (dual) step: the largest step keeping the multipliers of active inequalities non-negative.
      double t_dual = kInf;
      int blocking = -1;
      for (int j = 0; j < q_; ++j) {
        if (active_[j].kind != RowKind::Equality && r_(j) > 0.0) {
          const double ratio = u_(j) / r_(j);
          if (ratio < t_dual) {
            t_dual = ratio;
            blocking = j;
          }
        }
      }
      // Full (primal) step: makes the candidate active.
      const double violation = normal_.head(n).dot(x) - rhs;
      const double t_primal = dependent() ? kInf : -violation / z_.head(n).dot(normal_.head(n));
      if (!std::isfinite(t_primal) && !std::isfinite(t_dual)) return QpStatus::Infeasible;
      const double t = std::min(t_primal, t_dual);
      if (std::isfinite(t_primal)) x += t * z_.head(n);  // else z = 0: a pure dual step
      u_.head(q_) -= t * r_.head(q_);
      u_(q_) += t;
      if (t_primal <= t_dual) {
        add_to_active_set(candidate);
        in_active_(candidate.row) = candidate.kind == RowKind::Lower ? 1 : -1;
        break;
      }
      if (active_[blocking].kind != RowKind::Equality) in_active_(active_[blocking].row) = 0;
      drop_from_active_set(blocking);
    }
    if (!x.allFinite()) return QpStatus::NumericalError;
  }
  return x.allFinite() ? QpStatus::Solved : QpStatus::NumericalError;
}

void DenseQpSolver::load_normal(const DenseQpView& qp, const ActiveEntry& entry) {
  auto normal = normal_.head(n_);
  switch (entry.kind) {
    case RowKind::Equality: normal = qp.A_eq.row(entry.row).transpose(); break;
    case RowKind::Lower: normal = qp.C.row(entry.row).transpose(); break;
    case RowKind::Upper: normal = -qp.C.row(entry.row).transpose(); break;
  }
}

double DenseQpSolver::row_rhs(const DenseQpView& qp, const ActiveEntry& entry) const {
  switch (entry.kind) {
    case RowKind::Equality: return qp.b_eq(entry.row);
    case RowKind::Lower: return qp.l(entry.row);
    case RowKind::Upper: return -qp.u(entry.row);
  }
  return 0.0;
}

void DenseQpSolver::step_directions() {
  const int n = n_;
  const auto J = J_.topLeftCorner(n, n);
  d_.head(n).noalias() = J.transpose() * normal_.head(n);
  z_.head(n).noalias() = J.rightCols(n - q_) * d_.segment(q_, n - q_);
  auto r = r_.head(q_);
  r = d_.head(q_);
  R_.topLeftCorner(q_, q_).triangularView<Eigen::Upper>().solveInPlace(r);
}

void DenseQpSolver::add_to_active_set(const ActiveEntry& entry) {
  // Rotate d = Jᵀn so that only its first q+1 entries are non-zero; the same rotations keep Jᵀ N = [R; 0].
  auto J = J_.topLeftCorner(n_, n_);
  for (int j = n_ - 1; j > q_; --j) {
    Eigen::JacobiRotation<double> rotation;
    double combined = 0.0;
    rotation.makeGivens(d_(j - 1), d_(j), &combined);
    d_(j - 1) = combined;
    d_(j) = 0.0;
    J.applyOnTheRight(j - 1, j, rotation);
  }
  R_.col(q_).head(q_ + 1) = d_.head(q_ + 1);
  active_.push_back(entry);
  ++q_;
}

void DenseQpSolver::drop_from_active_set(int position) {
  // Remove column `position` of R and its multiplier (the candidate's multiplier at u(q) shifts down too).
  for (int j = position; j < q_ - 1; ++j) R_.col(j).head(q_) = R_.col(j + 1).head(q_);
  for (int j = position; j < q_; ++j) u_(j) = u_(j + 1);
  active_.erase(active_.begin() + position);
  --q_;
  // R is now upper Hessenberg from `position` on; Givens rotations on its rows (and J's columns) restore it.
  auto J = J_.topLeftCorner(n_, n_);
  for (int j = position; j < q_; ++j) {
    Eigen::JacobiRotation<double> rotation;
    double combined = 0.0;
    rotation.makeGivens(R_(j, j), R_(j + 1, j), &combined);
    R_(j, j) = combined;
    R_(j + 1, j) = 0.0;
    if (j + 1 < q_) R_.middleCols(j + 1, q_ - j - 1).applyOnTheLeft(j, j + 1, rotation.adjoint());
    J.applyOnTheRight(j, j + 1, rotation);
  }
}

bool DenseQpSolver::is_descent_ray(const DenseQpView& qp, const Eigen::VectorXd& ray) const {
  const double h_scale = std::max(1.0, qp.H.cwiseAbs().maxCoeff());
  Eigen::VectorXd H_ray(ray.size());
  lower_symmetric_times(qp.H, ray, H_ray);
  if (H_ray.lpNorm<Eigen::Infinity>() > kRayTolerance * h_scale) return false;
  if (qp.g.dot(ray) >= 0.0) return false;
  for (Eigen::Index i = 0; i < qp.A_eq.rows(); ++i) {
    if (std::abs(qp.A_eq.row(i).dot(ray)) > kRayTolerance * std::max(1.0, qp.A_eq.row(i).norm())) return false;
  }
  for (Eigen::Index i = 0; i < qp.C.rows(); ++i) {
    const double c_ray = qp.C.row(i).dot(ray);
    const double tol = kRayTolerance * std::max(1.0, qp.C.row(i).norm());
    if ((std::isfinite(qp.l(i)) && c_ray < -tol) || (std::isfinite(qp.u(i)) && c_ray > tol)) return false;
  }
  return true;
}

void DenseQpSolver::write_result(const DenseQpView& qp, QpStatus status) {
  const Eigen::Index n = qp.H.rows();
  const Eigen::Index m_eq = qp.A_eq.rows();
  const Eigen::Index m_in = qp.C.rows();
  DenseQpResult& r = result_;
  r.status = status;
  r.iterations = iterations_;
  r.n_ = static_cast<int>(n);
  r.m_eq_ = static_cast<int>(m_eq);
  r.m_in_ = static_cast<int>(m_in);
  r.x_.head(n) = x_.head(n);
  r.y_eq_.head(m_eq).setZero();
  r.z_in_.head(m_in).setZero();
  r.active_sides_.head(m_in).setZero();
  r.redundant_rows_.head(m_eq) = redundant_.head(m_eq);
  r.redundant_equalities = static_cast<int>(redundant_.head(m_eq).sum());
  for (int j = 0; j < q_ && j < static_cast<int>(active_.size()); ++j) {
    const ActiveEntry& e = active_[j];
    switch (e.kind) {
      case RowKind::Equality: r.y_eq_(e.row) = u_(j); break;
      case RowKind::Lower:
        r.z_in_(e.row) = u_(j);
        r.active_sides_(e.row) = static_cast<int>(ActiveSide::Lower);
        break;
      case RowKind::Upper:
        r.z_in_(e.row) = -u_(j);
        r.active_sides_(e.row) = static_cast<int>(ActiveSide::Upper);
        break;
    }
  }
  if (x_.head(n).allFinite() && qp.H.allFinite() && qp.g.allFinite()) {
    lower_symmetric_times(qp.H, x_.head(n), step_.head(n));
    r.objective = 0.5 * x_.head(n).dot(step_.head(n)) + qp.g.dot(x_.head(n));
  } else {
    r.objective = std::numeric_limits<double>::quiet_NaN();
  }
}

}  // namespace aakd
