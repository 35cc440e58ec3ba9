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
  const double norm = std::hypot(t1, t2);
  if (norm > radius) {
    const double scale = norm > 0 ? radius / norm : 0.0;
    t1 *= scale;
    t2 *= scale;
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
  if (std::hypot(x1, x2) <= radius) return;
  // Eigen-decomposition of A: eigenvalues e1 ≤ e2, eigenvector (cos φ, sin φ) for e1.
  const double mean = 0.5 * (a + d), spread = std::hypot(0.5 * (a - d), c);
  const double e1 = mean - spread, e2 = mean + spread;
  const double phi = 0.5 * std::atan2(2 * c, a - d) + 0.5 * M_PI;  // eigenvector of the smaller eigenvalue
  const double u1 = std::cos(phi), u2 = std::sin(phi);
  const double h1 = u1 * g1 + u2 * g2;    // g in the eigenbasis
  const double h2 = -u2 * g1 + u1 * g2;
  double nu = 0;
  for (int it = 0; it < kDiskNewtonIterations; ++it) {
    const double y1 = h1 / (e1 + nu), y2 = h2 / (e2 + nu);
    const double norm = std::hypot(y1, y2);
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

void ConstraintProblem::resize(int contacts, int scalars) {
  n_contacts = contacts;
  n_scalar = scalars;
  const int m = rows();
  if (G.rows() != m) G.resize(m, m);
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

PgsResult solve_pgs(const ConstraintProblem& p, const PgsSettings& settings, VecXd& lambda) {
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
  PgsResult result;
  if (m == 0) {
    result.converged = true;
    return result;
  }
  for (result.iterations = 1; result.iterations <= settings.max_iterations; ++result.iterations) {
    double change = 0;
    for (int k = 0; k < nc; ++k) {
      const int rn = 3 * k;
      // Normal: a Gauss–Seidel step on w_n = 0, clamped to λ_n ≥ 0.
      const double w_n = p.b[rn] + p.G.col(rn).dot(lambda);
      const double old_n = lambda[rn];
      lambda[rn] = std::max(0.0, old_n - w_n / (p.G(rn, rn) + kPivotRegularization));
      change = std::max(change, std::abs(lambda[rn] - old_n));
      // Tangential: the exact minimiser of the local quadratic over the Coulomb disk (the friction then opposes
      // the contact's slip, maximal dissipation; a radial projection of the unconstrained step would not).
      const int r1 = rn + 1, r2 = rn + 2;
      const double old1 = lambda[r1], old2 = lambda[r2];
      const double a = p.G(r1, r1) + kPivotRegularization, c = p.G(r1, r2), d = p.G(r2, r2) + kPivotRegularization;
      const double w1 = p.b[r1] + p.G.col(r1).dot(lambda);
      const double w2 = p.b[r2] + p.G.col(r2).dot(lambda);
      double t1 = 0, t2 = 0;
      minimize_on_disk(a, c, d, w1 - a * old1 - c * old2, w2 - c * old1 - d * old2, p.mu[k] * lambda[rn], t1, t2);
      lambda[r1] = t1;
      lambda[r2] = t2;
      change = std::max(change, std::max(std::abs(t1 - old1), std::abs(t2 - old2)));
    }
    for (int s = 0; s < p.n_scalar; ++s) {
      const int r = 3 * nc + s;
      const double w = p.b[r] + p.G.col(r).dot(lambda);
      const double old = lambda[r];
      lambda[r] = std::clamp(old - w / (p.G(r, r) + kPivotRegularization), p.lo[s], p.hi[s]);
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
