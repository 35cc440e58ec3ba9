#pragma once
/// Inverse dynamics of a motion with known contact forces: what the planner's refinement and the validator both use.
#include <vector>

#include "models/dynamics.hpp"

namespace aakd {

/// Σ_i J_iᵀ f_i (dim nv) at the placements in `data` (forward_kinematics already run) for world-frame forces f_i at
/// model.contacts[contacts[i]] (forces_W: dim 3 · contacts.size()).
VecXd contact_generalized_forces(const Model& model, const Data<double>& data, const std::vector<int>& contacts,
                                 const VecXd& forces_W);

/// τ = RNEA(q, v, v̇) − Σ_i J_iᵀ f_i (dim nv) with f_i the world-frame force at model.contacts[contacts[i]]
/// (forces_W: dim 3 · contacts.size()). The joint rows are the torques that realise the motion; the base rows (moment,
/// force in base coordinates) are what the contact forces leave unexplained. Overwrites `data`.
VecXd inverse_dynamics_with_contacts(const Model& model, Data<double>& data, const VecXd& q, const VecXd& v,
                                     const VecXd& vdot, const std::vector<int>& contacts, const VecXd& forces_W);

}  // namespace aakd
