#include "executor/sim/contact_solver.hpp"

#include <algorithm>
#include <cmath>

namespace aakd {

namespace {

/// Added to diagonal pivots so a row the robot cannot move (zero effective inertia inverse) stays solvable.
constexpr double kPivotRegularization = 1e-12;
/// Newton iterations and relative tolerance of the disk-constrained local friction solve (quadratic convergence:
/// 3–6 iterations reach the tolerance).
constexpr int kDiskNewtonIterations = 30;
constexpr double kDiskNewtonTolerance = 1e-12;

/// Projects a tangential impulse onto the Coulomb disk of radius μ λ_n.
void project_disk(double radius, double& t1, double& t2) {
  // Squared norms and sqrt here and below, not std::hypot: impulses and pivots are far from overflow, and hypot's
  // care cost 2 % of a standing step.
  const double norm_squared = t1 * t1 + t2 * t2;
  if (norm_squared > radius * radius) {
    const double norm = std::sqrt(norm_squared);
    const double scale = norm > 0 ? radius / norm : 0.0;
    t1 *= scale;
    t2 *= scale;
  }
}


using Support = ConstraintProblem::Segment;

/// x += a · y over the segments where y can be nonzero.
void add_on(double* __restrict x, const double* __restrict y, double a, std::span<const Support> support) {
  for (const Support& s : support) {
    for (int i = s.first; i < s.end; ++i) x[i] += a * y[i];
  }
}

/// Minimises ½ xᵀ A x + gᵀ x over the disk ‖x‖ ≤ radius, A = [a c; c d] symmetric positive definite.
/// Outside the disk the minimiser is x(ν) = −(A + ν I)⁻¹ g on the boundary; ν ≥ 0 solves the secular equation
/// 1/‖x(ν)‖ = 1/radius, found by Newton's method (convex and monotone in ν, so it converges from ν = 0).
void minimize_on_disk(double a, double c, double d, double g1, double g2, double radius, double& x1, double& x2) {
  if (radius <= 0) {
    x1 = x2 = 0;
    return;
  }
  const double det = a * d - c * c;
  x1 = -(d * g1 - c * g2) / det;
  x2 = -(a * g2 - c * g1) / det;
  if (x1 * x1 + x2 * x2 <= radius * radius) return;
  // Eigen-decomposition of A: eigenvalues e1 ≤ e2, eigenvector (cos φ, sin φ) for e1.
  const double mean = 0.5 * (a + d), spread = std::sqrt(0.25 * (a - d) * (a - d) + c * c);
  const double e1 = mean - spread, e2 = mean + spread;
  const double phi = 0.5 * std::atan2(2 * c, a - d) + 0.5 * M_PI;  // eigenvector of the smaller eigenvalue
  const double u1 = std::cos(phi), u2 = std::sin(phi);
  const double h1 = u1 * g1 + u2 * g2;    // g in the eigenbasis
  const double h2 = -u2 * g1 + u1 * g2;
  double nu = 0;
  for (int it = 0; it < kDiskNewtonIterations; ++it) {
    const double y1 = h1 / (e1 + nu), y2 = h2 / (e2 + nu);
    const double norm = std::sqrt(y1 * y1 + y2 * y2);
    // φ(ν) = 1/‖y‖ − 1/r; φ'(ν) = (Σ h_i²/(e_i+ν)³) / ‖y‖³.
    const double f = 1 / norm - 1 / radius;
    const double df = (y1 * y1 / (e1 + nu) + y2 * y2 / (e2 + nu)) / (norm * norm * norm);
    const double step = f / df;
    nu = std::max(0.0, nu - step);
    if (std::abs(step) <= kDiskNewtonTolerance * (e1 + nu)) break;
  }
  const double y1 = -h1 / (e1 + nu), y2 = -h2 / (e2 + nu);
  // Back to the original axes, then onto the circle exactly (Newton leaves a tiny radial residual).
  x1 = u1 * y1 - u2 * y2;
  x2 = u2 * y1 + u1 * y2;
  project_disk(radius, x1, x2);
}

}  // namespace

void ConstraintProblem::resize(int contacts, int scalars, int height) {
  n_contacts = contacts;
  n_scalar = scalars;
  const int m = rows();
  if (Y.rows() != height || Y.cols() != m) Y.resize(height, m);
  if (b.size() != m) b.resize(m);
  if (mu.size() != contacts) mu.resize(contacts);
  if (lo.size() != scalars) lo.resize(scalars);
  if (hi.size() != scalars) hi.resize(scalars);
}

void tangent_basis(const Vec3d& n, Vec3d& t1, Vec3d& t2) {
  // Cross with the world axis least aligned with n: well conditioned for every normal.
  const Vec3d helper = std::abs(n.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
  t1 = n.cross(helper).normalized();
  t2 = n.cross(t1);
}

PgsResult solve_pgs(const ConstraintProblem& p, const PgsSettings& settings, VecXd& lambda, PgsWorkspace& work) {
  const int m = p.rows();
  const int nc = p.n_contacts;
  if (lambda.size() != m) lambda = VecXd::Zero(m);
  // Make the warm start feasible.
  for (int k = 0; k < nc; ++k) {
    lambda[3 * k] = std::max(0.0, lambda[3 * k]);
    project_disk(p.mu[k] * lambda[3 * k], lambda[3 * k + 1], lambda[3 * k + 2]);
  }
  for (int s = 0; s < p.n_scalar; ++s) {
    const int r = 3 * nc + s;
    lambda[r] = std::clamp(lambda[r], p.lo[s], p.hi[s]);
  }
  const Support whole{0, static_cast<int>(p.Y.rows())};
  const auto support = [&](int r) { return p.support.empty() ? std::span<const Support>(&whole, 1) : p.support[r]; };
  const auto column = [&](int r) { return &p.Y(0, r); };
  // u = Yλ, and the pieces of G the local solves need.
  VecXd& u = work.y_lambda;
  if (u.size() != p.Y.rows()) u.resize(p.Y.rows());
  u.setZero();
  if (work.diagonal.size() != m) work.diagonal.resize(m);
  if (work.tangent_coupling.size() != nc) work.tangent_coupling.resize(nc);
  for (int r = 0; r < m; ++r) {
    work.diagonal[r] = segment_dot(column(r), column(r), support(r));
    if (lambda[r] != 0) add_on(u.data(), column(r), lambda[r], support(r));
  }
  for (int k = 0; k < nc; ++k) {
    work.tangent_coupling[k] = segment_dot(column(3 * k + 1), column(3 * k + 2), support(3 * k + 1));
  }
  PgsResult result;
  if (m == 0) {
    result.converged = true;
    return result;
  }
  // w_r = b_r + Y_rᵀu; an impulse change Δ moves u by Y_r Δ.
  const auto velocity = [&](int r) { return p.b[r] + segment_dot(column(r), u.data(), support(r)); };
  const auto apply = [&](int r, double delta) {
    if (delta != 0) add_on(u.data(), column(r), delta, support(r));
  };
  for (result.iterations = 1; result.iterations <= settings.max_iterations; ++result.iterations) {
    double change = 0;
    for (int k = 0; k < nc; ++k) {
      const int rn = 3 * k;
      // Normal: a Gauss–Seidel step on w_n = 0, clamped to λ_n ≥ 0.
      const double w_n = velocity(rn);
      const double old_n = lambda[rn];
      lambda[rn] = std::max(0.0, old_n - w_n / (work.diagonal[rn] + kPivotRegularization));
      apply(rn, lambda[rn] - old_n);
      change = std::max(change, std::abs(lambda[rn] - old_n));
      // Tangential: the exact minimiser of the local quadratic over the Coulomb disk (the friction then opposes
      // the contact's slip, maximal dissipation; a radial projection of the unconstrained step would not).
      const int r1 = rn + 1, r2 = rn + 2;
      const double old1 = lambda[r1], old2 = lambda[r2];
      const double a = work.diagonal[r1] + kPivotRegularization, c = work.tangent_coupling[k];
      const double d = work.diagonal[r2] + kPivotRegularization;
      const double w1 = velocity(r1);
      const double w2 = velocity(r2);
      double t1 = 0, t2 = 0;
      minimize_on_disk(a, c, d, w1 - a * old1 - c * old2, w2 - c * old1 - d * old2, p.mu[k] * lambda[rn], t1, t2);
      lambda[r1] = t1;
      lambda[r2] = t2;
      apply(r1, t1 - old1);
      apply(r2, t2 - old2);
      change = std::max(change, std::max(std::abs(t1 - old1), std::abs(t2 - old2)));
    }
    for (int s = 0; s < p.n_scalar; ++s) {
      const int r = 3 * nc + s;
      const double w = velocity(r);
      const double old = lambda[r];
      lambda[r] = std::clamp(old - w / (work.diagonal[r] + kPivotRegularization), p.lo[s], p.hi[s]);
      apply(r, lambda[r] - old);
      change = std::max(change, std::abs(lambda[r] - old));
    }
    result.last_change = change;
    if (change < settings.tolerance) {
      result.converged = true;
      return result;
    }
  }
  result.iterations = settings.max_iterations;
  return result;
}

}  // namespace aakd
