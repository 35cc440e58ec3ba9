#pragma once
/// M = Lᵀ L for the joint-space inertia matrix of a floating-base tree, L block lower triangular with the tree's
/// sparsity (Featherstone's LTL factorisation, "Rigid Body Dynamics Algorithms" §6.5, with the base as a dense
/// block). Eliminating the joints from the leaves towards the root creates no fill-in: L(k, i) ≠ 0 for joint dofs
/// k, i only when i = k or i is an ancestor of k. What is left on the base is its 6 × 6 articulated inertia, factored
/// densely. Factorisation and solves then cost Σ depth² and Σ depth (humanoid, nv 22: about 500 and 140
/// multiply-adds, against nv³/6 ≈ 1800 and nv² ≈ 480 dense), and L⁻ᵀ of a vector on one branch stays on that branch
/// and the base.
///
/// A joint's joint ancestors are stored as runs of consecutive dofs (a chain numbered in order is one run), so the
/// inner loops are contiguous instead of chasing parent pointers.
#include <span>
#include <vector>

#include <Eigen/Cholesky>

#include "models/model.hpp"

namespace aakd {

struct TreeCholesky {
  static constexpr int kBase = 6;  ///< base dofs: rows and columns 0 … 5, every other dof descends from them
  /// Per dof: the dof it hangs from (joint j: the joint of its parent body, or the last base dof); parent[k] < k.
  std::vector<int> parent;
  struct Run {
    int first, end;  ///< dofs first … end − 1
  };
  std::vector<Run> runs;          ///< the joint ancestors of every dof, as ascending runs
  std::vector<int> runs_begin;    ///< dim nv + 1: dof k's runs are runs[runs_begin[k] … runs_begin[k + 1])
  /// nv × nv. Column k ≥ kBase holds row k of L in the upper triangle: its joint ancestors and rows 0 … 5.
  MatXd U;
  VecXd inverse_diagonal;         ///< joint dofs: 1 / L(k, k)
  Eigen::LLT<Mat6d> base;         ///< the base's block after the joints are eliminated, S = L_S L_Sᵀ (L_bb = L_Sᵀ)
  /// L_S⁻¹: the base's part of every solve is then a 6 × 6 product instead of a chain of six divisions.
  Mat6d base_inverse;

  std::span<const Run> joint_ancestors(int k) const {
    return {runs.data() + runs_begin[k], runs.data() + runs_begin[k + 1]};
  }
};

/// The dof tree of a model, with the factor sized nv × nv.
TreeCholesky tree_cholesky(const Model& model);
/// Factors M (symmetric; its upper triangle on the tree pattern is read). False when M is not positive definite.
bool factorize(TreeCholesky& f, const MatXd& M);
/// x ← L⁻ᵀ x (solves Lᵀ y = x), x of dim nv.
void solve_Lt(const TreeCholesky& f, double* x);
/// The same for x nonzero only on dof `leaf`, its ancestors and the base (a row of a point Jacobian, a unit vector):
/// the result lives there too, and only that path is visited. leaf < kBase: x lives on the base alone.
void solve_Lt_path(const TreeCholesky& f, double* x, int leaf);
/// The same on three such columns x, x + stride, x + 2 stride with one leaf (a contact's normal and tangent rows):
/// one walk over the path for the three.
void solve_Lt_path3(const TreeCholesky& f, double* x, int stride, int leaf);
/// x ← L⁻¹ x (solves L y = x).
void solve_L(const TreeCholesky& f, double* x);

}  // namespace aakd
