#pragma once
/// The floating base's subtrees (legs, arms) as models of their own, for second derivatives branch by branch.
///
/// A sum over bodies (the CoM, the momenta, the joint torques of a branch) depends on a body's branch and on the
/// base only: a joint of one leg and a joint of an arm interact through the base alone, so the Hessian of such a sum
/// is the sum of each branch's Hessian over [base, that branch]. Evaluating each branch on its own model (4–6 bodies
/// instead of 17) with only its inputs as autodiff directions is what makes the planner's exact Hessians cheap.
#include <vector>

#include "models/model.hpp"

namespace aakd {

struct ModelBranch {
  /// The base and one subtree of it, in the full model's body order (nq = 7 + n_b, nv = 6 + n_b). The base carries
  /// the full model's base inertia in the first branch and none in the others, so sums over the branches' bodies
  /// count every body once. Frames and contacts are left out (use the full model's, mapped by `body_of`).
  Model model;
  std::vector<int> joints;  ///< full-model index of each branch joint (dim model.n_joints)
  std::vector<int> bodies;  ///< full-model index of each branch body; bodies[0] = 0, the base

  /// The branch's body index of full-model body b, or −1 when b is not in the branch.
  int body_of(int b) const;
  /// [6 base entries, the branch joints' entries] of a full tangent-layout vector (dim full nv → model.nv).
  VecXd restrict_tangent(const VecXd& x) const;
  /// [p_WB, quat_WB, the branch joints' angles] of a full configuration (dim full nq → model.nq).
  VecXd restrict_configuration(const VecXd& q) const;
  /// Full tangent index of branch tangent index i (base entries map to themselves).
  int full_tangent_index(int i) const { return i < 6 ? i : 6 + joints[static_cast<std::size_t>(i - 6)]; }
};

/// One branch per child of the base, in the order of the children.
std::vector<ModelBranch> model_branches(const Model& model);

}  // namespace aakd
