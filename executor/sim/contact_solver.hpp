#pragma once
/// The velocity-level constraint problem of one time step and its projected Gauss–Seidel solver.
///
/// Unknowns are impulses λ (N·s for contacts, N·m·s for joint rows). With the Delassus matrix G = J M⁻¹ Jᵀ and
/// b = J v_free − v_target (the constraint velocities the step would reach without impulses, minus the wanted ones),
/// the post-step constraint velocities are w = G λ + b. Rows come in two kinds, contacts first:
///  - contact blocks of 3 rows (normal n, tangents t1, t2): 0 ≤ λ_n ⊥ w_n ≥ 0, and the tangential impulse lies in the
///    true Coulomb disk ‖λ_t‖ ≤ μ λ_n, opposing the sliding velocity when it is on the boundary;
///  - scalar rows with box bounds lo ≤ λ ≤ hi (joint friction ±f·dt, joint stops [0, ∞)): w = 0 inside the box,
///    w ≥ 0 at lo, w ≤ 0 at hi.
/// PGS visits one contact (normal, then the 2 × 2 tangential block projected on the disk) or one scalar row at a time
/// and always stays feasible; redundant rows (toe + heel of one foot) only share the load, they do not break it.
#include "models/spatial.hpp"

namespace aakd {

struct ConstraintProblem {
  int n_contacts = 0;   ///< contact blocks: rows 3k (normal), 3k+1, 3k+2 (tangents)
  int n_scalar = 0;     ///< scalar rows after the contact blocks
  MatXd G;              ///< Delassus matrix, rows() × rows(), symmetric positive semi-definite
  VecXd b;              ///< dim rows(): free constraint velocity minus the target velocity
  VecXd mu;             ///< dim n_contacts: Coulomb coefficient of each contact
  VecXd lo, hi;         ///< dim n_scalar: impulse bounds of each scalar row

  int rows() const { return 3 * n_contacts + n_scalar; }
  /// Sizes the arrays for the given counts (keeps the allocation when the sizes do not change).
  void resize(int contacts, int scalars);
};

struct PgsSettings {
  int max_iterations = 200;     ///< sweeps
  double tolerance = 1e-7;      ///< stop when the largest impulse change in a sweep is below this
};

struct PgsResult {
  int iterations = 0;
  double last_change = 0;   ///< largest impulse change in the last sweep
  bool converged = false;
};

/// Solves for λ (dim problem.rows()). `lambda` is the warm start on entry (projected to be feasible first) and the
/// solution on exit.
PgsResult solve_pgs(const ConstraintProblem& problem, const PgsSettings& settings, VecXd& lambda);

/// Two unit tangents completing the unit normal n into a right-handed frame (n, t1, t2).
void tangent_basis(const Vec3d& n, Vec3d& t1, Vec3d& t2);

}  // namespace aakd
