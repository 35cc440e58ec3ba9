#include "models/contact_dynamics.hpp"

#include "models/error.hpp"

namespace aakd {

VecXd inverse_dynamics_with_contacts(const Model& model, Data<double>& data, const VecXd& q, const VecXd& v,
                                     const VecXd& vdot, const std::vector<int>& contacts, const VecXd& forces_W) {
  AAKD_DEMAND(forces_W.size() == 3 * static_cast<Eigen::Index>(contacts.size()),
              "inverse_dynamics_with_contacts: one 3-vector of force per contact");
  forward_kinematics(model, data, q);
  VecXd contact_term = VecXd::Zero(model.nv);  // Σ J_iᵀ f_i
  Mat3X<double> J(3, model.nv);
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Vec3d f_W = forces_W.segment<3>(3 * static_cast<Eigen::Index>(i));
    if (f_W.isZero(0)) continue;
    const ContactPoint& c = model.contacts[contacts[i]];
    point_jacobian(model, data, c.body, c.p_B, J);
    contact_term.noalias() += J.transpose() * f_W;
  }
  return rnea(model, data, q, v, vdot) - contact_term;
}

}  // namespace aakd
