#include "models/contact_dynamics.hpp"

#include "models/error.hpp"

namespace aakd {

VecXd contact_generalized_forces(const Model& model, const Data<double>& data, const std::vector<int>& contacts,
                                 const VecXd& forces_W) {
  AAKD_DEMAND(forces_W.size() == 3 * static_cast<Eigen::Index>(contacts.size()),
              "contact_generalized_forces: one 3-vector of force per contact");
  VecXd out = VecXd::Zero(model.nv);
  Mat3X<double> J(3, model.nv);
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Vec3d f_W = forces_W.segment<3>(3 * static_cast<Eigen::Index>(i));
    if (f_W.isZero(0)) continue;
    const ContactPoint& c = model.contacts[contacts[i]];
    point_jacobian(model, data, c.body, c.p_B, J);
    out.noalias() += J.transpose() * f_W;
  }
  return out;
}

VecXd inverse_dynamics_with_contacts(const Model& model, Data<double>& data, const VecXd& q, const VecXd& v,
                                     const VecXd& vdot, const std::vector<int>& contacts, const VecXd& forces_W) {
  forward_kinematics(model, data, q);
  const VecXd contact_term = contact_generalized_forces(model, data, contacts, forces_W);
  return rnea(model, data, q, v, vdot) - contact_term;
}

}  // namespace aakd
