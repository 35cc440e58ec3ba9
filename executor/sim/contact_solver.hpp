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
///
/// G is given factored, G = YᵀY (the simulator's Y = L⁻ᵀJᵀ with M = LᵀL), and never formed: PGS keeps u = Yλ, so a
/// row's velocity is w_r = b_r + Y_rᵀu and an impulse change moves u by Y_r Δλ_r, both over the few entries where
/// column Y_r can be nonzero (its support: for a tree, the base and the row's branch). Forming G would cost
/// ½ rows² × support multiply-adds, a sweep costs 2 rows × support, and the warm-started solver mostly needs one.
#include <span>
#include <vector>

#include "models/spatial.hpp"

namespace aakd {

struct ConstraintProblem {
  struct Segment {
    int first, end;  ///< rows first … end − 1 of a column of Y
  };
  int n_contacts = 0;   ///< contact blocks: rows 3k (normal), 3k+1, 3k+2 (tangents)
  int n_scalar = 0;     ///< scalar rows after the contact blocks
  MatXd Y;              ///< any height × rows(): G = YᵀY, the Delassus matrix (symmetric positive semi-definite)
  /// Per row, the segments of its column of Y outside which the column is zero; the solver reads a column only
  /// there, so the rest need not even be written (views into storage the caller keeps alive). Empty: every column is
  /// dense.
  std::vector<std::span<const Segment>> support;
  VecXd b;              ///< dim rows(): free constraint velocity minus the target velocity
  VecXd mu;             ///< dim n_contacts: Coulomb coefficient of each contact
  VecXd lo, hi;         ///< dim n_scalar: impulse bounds of each scalar row

  int rows() const { return 3 * n_contacts + n_scalar; }
  /// Sizes the arrays for the given counts, Y with `height` rows (keeps the allocation when the sizes do not
  /// change); the support is left as it was.
  void resize(int contacts, int scalars, int height);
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

/// The solver's arrays, kept between calls so that a solve allocates nothing while the sizes stay the same.
struct PgsWorkspace {
  VecXd y_lambda;          ///< Yλ (height of Y): on exit, for the caller's velocity update M⁻¹Jᵀλ = L⁻¹(Yλ)
  VecXd diagonal;          ///< dim rows: G_rr
  VecXd tangent_coupling;  ///< dim n_contacts: G(t1, t2) of each contact
};

/// Solves for λ (dim problem.rows()). `lambda` is the warm start on entry (projected to be feasible first) and the
/// solution on exit; work.y_lambda is then Yλ.
PgsResult solve_pgs(const ConstraintProblem& problem, const PgsSettings& settings, VecXd& lambda,
                    PgsWorkspace& work);

/// yᵀx over the segments (of y's rows) outside which y is zero. Inline: it is the solver's inner loop.
inline double segment_dot(const double* __restrict y, const double* __restrict x,
                          std::span<const ConstraintProblem::Segment> segments) {
  // Four partial sums: one running sum is a chain of dependent additions, latency-bound on these short segments.
  constexpr int kLanes = 4;
  double lane[kLanes] = {0, 0, 0, 0};
  for (const ConstraintProblem::Segment& s : segments) {
    int i = s.first;
    for (; i + kLanes <= s.end; i += kLanes) {
      for (int l = 0; l < kLanes; ++l) lane[l] += y[i + l] * x[i + l];
    }
    for (; i < s.end; ++i) lane[0] += y[i] * x[i];
  }
  return (lane[0] + lane[1]) + (lane[2] + lane[3]);
}

/// Two unit tangents completing the unit normal n into a right-handed frame (n, t1, t2).
void tangent_basis(const Vec3d& n, Vec3d& t1, Vec3d& t2);

}  // namespace aakd
