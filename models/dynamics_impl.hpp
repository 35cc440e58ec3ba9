#pragma once
// Implementation of models/dynamics.hpp (templates). Include dynamics.hpp, not this file.
#include "models/error.hpp"

namespace aakd {

namespace detail {

/// skew(r) M for a 3×3 M: one cross product per column (cheaper than a dense product).
template <class S, class Derived>
Mat3<S> skew_times(const Vec3<S>& r, const Eigen::MatrixBase<Derived>& M) {
  Mat3<S> out;
  for (int k = 0; k < 3; ++k) out.col(k) = r.cross(Vec3<S>(M.col(k)));
  return out;
}

/// Eᵀ A E for 3×3 blocks, evaluated through one temporary (Eigen would otherwise call its generic product twice).
template <class S, class Derived>
Mat3<S> rotate_block(const Mat3<S>& E, const Eigen::MatrixBase<Derived>& A) {
  const Mat3<S> AE = A.lazyProduct(E);
  return E.transpose().lazyProduct(AE);
}

/// out += Xᵀ I X for a symmetric 6×6 articulated inertia I and X = (E, r), blockwise: with J11 = Eᵀ I11 E,
/// J12 = Eᵀ I12 E, J22 = Eᵀ I22 E and K12 = J12 + r× J22, Xᵀ I X = [J11 + r× J12ᵀ − K12 r×, K12; K12ᵀ, J22].
/// Symmetry saves a quarter of the work of the general congruence.
template <class S>
void add_congruence_symmetric(Mat6<S>& out, const Transform<S>& X, const Mat6<S>& I) {
  const Mat3<S>& E = X.E;
  const Mat3<S> J11 = rotate_block<S>(E, I.template topLeftCorner<3, 3>());
  const Mat3<S> J12 = rotate_block<S>(E, I.template topRightCorner<3, 3>());
  const Mat3<S> J22 = rotate_block<S>(E, I.template bottomRightCorner<3, 3>());
  const Mat3<S> K12 = J12 + skew_times<S>(X.r, J22);
  // K12 r× = −(r× K12ᵀ)ᵀ, since (r×)ᵀ = −r×.
  const Mat3<S> top_left = J11 + skew_times<S>(X.r, J12.transpose()) + skew_times<S>(X.r, K12.transpose()).transpose();
  out.template topLeftCorner<3, 3>() += top_left;
  out.template topRightCorner<3, 3>() += K12;
  out.template bottomLeftCorner<3, 3>() += K12.transpose();
  out.template bottomRightCorner<3, 3>() += J22;
}

/// out += the 6×6 matrix of a spatial inertia (no dense temporary).
template <class S>
void add_inertia(Mat6<S>& out, const Inertia<S>& I) {
  const Mat3<S> hx = skew<S>(I.h);
  out.template topLeftCorner<3, 3>() += I.I_O;
  out.template topRightCorner<3, 3>() += hx;
  out.template bottomLeftCorner<3, 3>() -= hx;
  out.template bottomRightCorner<3, 3>().diagonal().array() += I.mass;
}

/// Joint motion subspace column [axis; 0] scaled by s.
template <class S>
Vec6<S> revolute_motion(const Vec3d& axis, const S& s) {
  Vec6<S> m;
  m << axis.x() * s, axis.y() * s, axis.z() * s, S(0), S(0), S(0);
  return m;
}

/// Sᵀ f for a revolute joint: the axial moment.
template <class S>
S axial(const Vec3d& axis, const Vec6<S>& f) {
  return axis.x() * f[0] + axis.y() * f[1] + axis.z() * f[2];
}

/// body_X_parent of body i at joint angle q_i: XJ(q) · X_tree.
template <class S>
Transform<S> joint_transform(const Model& model, int i, const S& q_i) {
  Transform<S> X;
  const Transform<double>& T = model.X_tree[i];
  X.E = rotation_about<S>(model.axis[i], q_i).transpose() * T.E.template cast<S>();
  X.r = T.r.template cast<S>();
  return X;
}

/// Force at the base (base coordinates) → world-aligned frame at point c (world coordinates).
template <class S>
Vec6<S> base_force_to_point(const Transform<S>& base_X_world, const Vec6<S>& f_B, const Vec3<S>& c_W) {
  const Vec6<S> f_W = base_X_world.apply_transpose(f_B);
  return spatial<S>(Vec3<S>(ang(f_W)) - c_W.cross(Vec3<S>(lin(f_W))), Vec3<S>(lin(f_W)));
}

template <class S>
void check_sizes(const Model& model, const VecX<S>& q, const VecX<S>* v, const VecX<S>* a) {
  AAKD_DEMAND(q.size() == model.nq, "configuration has dim " + std::to_string(q.size()) + ", model.nq is " +
                                        std::to_string(model.nq));
  if (v) AAKD_DEMAND(v->size() == model.nv, "velocity has wrong dim " + std::to_string(v->size()));
  if (a) AAKD_DEMAND(a->size() == model.nv, "acceleration/torque has wrong dim " + std::to_string(a->size()));
}

/// RNEA with acceleration `a` (dim nv), or zero acceleration when `a` is null (no zero vector to allocate).
template <class S>
void rnea_impl(const Model& model, Data<S>& data, const VecX<S>& q, const VecX<S>& v, const VecX<S>* a,
               bool with_gravity) {
  check_sizes(model, q, &v, a);
  forward_kinematics(model, data, q, v);
  const int nb = model.n_bodies;
  Vec6<S> a0 = a ? Vec6<S>(a->template head<6>()) : Vec6<S>::Zero();
  if (with_gravity) {
    const Vec3<S> g_B = data.X_world[0].E * model.gravity.template cast<S>();
    a0.template tail<3>() -= g_B;
  }
  data.a[0] = a0;
  data.f[0] = data.I_body[0] * a0 + cross_force<S>(data.v[0], data.I_body[0] * data.v[0]);
  for (int i = 1; i < nb; ++i) {
    const int p = model.parent[i];
    const S qdd = a ? (*a)[Model::v_index(i - 1)] : S(0);
    const S qd = v[Model::v_index(i - 1)];
    data.a[i] = data.X_up[i].apply(data.a[p]) + revolute_motion<S>(model.axis[i], qdd) +
                cross_motion<S>(data.v[i], revolute_motion<S>(model.axis[i], qd));
    data.f[i] = data.I_body[i] * data.a[i] + cross_force<S>(data.v[i], data.I_body[i] * data.v[i]);
    const S N = S(model.drive[i - 1].gear_ratio);
    data.a_rotor[i] = data.X_rotor[i].apply(data.a[p]) + revolute_motion<S>(model.axis[i], N * qdd) +
                      cross_motion<S>(data.v_rotor[i], revolute_motion<S>(model.axis[i], N * qd));
    data.f_rotor[i] = data.I_rotor[i] * data.a_rotor[i] +
                      cross_force<S>(data.v_rotor[i], data.I_rotor[i] * data.v_rotor[i]);
  }
  for (int i = nb - 1; i >= 1; --i) {
    const int p = model.parent[i];
    const S N = S(model.drive[i - 1].gear_ratio);
    data.tau[Model::v_index(i - 1)] = axial(model.axis[i], data.f[i]) + N * axial(model.axis[i], data.f_rotor[i]);
    data.f[p] += data.X_up[i].apply_transpose(data.f[i]) + data.X_rotor[i].apply_transpose(data.f_rotor[i]);
  }
  data.tau.template head<6>() = data.f[0];
}

/// Composite inertias (bodies + rotors) of every subtree, in body coordinates.
template <class S>
void composite_inertias(const Model& model, Data<S>& data) {
  const int nb = model.n_bodies;
  for (int i = 0; i < nb; ++i) data.I_composite[i] = data.I_body[i];
  for (int i = nb - 1; i >= 1; --i) {
    const int p = model.parent[i];
    data.I_composite[p] += data.I_composite[i].transformed_to_parent(data.X_up[i]);
    data.I_composite[p] += data.I_rotor_parent[i];
  }
}

/// data.M from the placements (X_up) by the composite-rigid-body recursion.
template <class S>
void mass_matrix_from_placements(const Model& model, Data<S>& data) {
  composite_inertias(model, data);
  MatX<S>& M = data.M;
  M.template topLeftCorner<6, 6>() = data.I_composite[0].matrix();
  for (int i = 1; i < model.n_bodies; ++i) {
    const int col = Model::v_index(i - 1);
    const S N = S(model.drive[i - 1].gear_ratio);
    const Vec6<S> F = data.I_composite[i] * revolute_motion<S>(model.axis[i], S(1));
    const Vec6<S> F_rotor = data.I_rotor[i] * revolute_motion<S>(model.axis[i], N);
    M(col, col) = axial(model.axis[i], F) + N * axial(model.axis[i], F_rotor);
    Vec6<S> F_up = data.X_up[i].apply_transpose(F) + data.X_rotor[i].apply_transpose(F_rotor);
    int k = model.parent[i];
    for (; k > 0; k = model.parent[k]) {
      const int row = Model::v_index(k - 1);
      M(row, col) = axial(model.axis[k], F_up);
      M(col, row) = M(row, col);
      F_up = data.X_up[k].apply_transpose(F_up);
    }
    M.template block<6, 1>(0, col) = F_up;
    M.template block<1, 6>(col, 0) = F_up.transpose();
  }
}

/// Body velocities (data.v) and data.nle = C(q, v) v + g(q) by the RNEA recursions with q̈ = 0, from the placements.
/// The rotors enter through their rotational inertia alone (models/model.hpp: no mass of their own, centred on the
/// axis), so only their angular velocity, acceleration and moment are formed.
template <class S>
void velocities_and_nonlinear_effects(const Model& model, Data<S>& data, const VecX<S>& v) {
  const int nb = model.n_bodies;
  data.v[0] = v.template head<6>();
  Vec6<S> a0 = Vec6<S>::Zero();
  a0.template tail<3>() = -(data.X_world[0].E * model.gravity.template cast<S>());
  data.a[0] = a0;
  data.f[0] = data.I_body[0] * a0 + cross_force<S>(data.v[0], data.I_body[0] * data.v[0]);
  for (int i = 1; i < nb; ++i) {
    const int p = model.parent[i];
    const Inertia<S>& I_rotor = data.I_rotor[i];
    AAKD_DEMAND(I_rotor.mass == S(0) && I_rotor.h.isZero(), "a rotor with mass or an offset centre");
    const Vec3<S> s_qd = model.axis[i].template cast<S>() * v[Model::v_index(i - 1)];
    const Vec3<S> s_qd_rotor = S(model.drive[i - 1].gear_ratio) * s_qd;
    Vec6<S>& v_i = data.v[i];
    v_i = data.X_up[i].apply(data.v[p]);
    v_i.template head<3>() += s_qd;
    // a_i = X_up a_p + v_i ×m (S q̇), the joint's velocity-product term (q̈ = 0).
    Vec6<S>& a_i = data.a[i];
    a_i = data.X_up[i].apply(data.a[p]);
    a_i.template head<3>() += Vec3<S>(ang(v_i)).cross(s_qd);
    a_i.template tail<3>() += Vec3<S>(lin(v_i)).cross(s_qd);
    data.f[i] = data.I_body[i] * a_i + cross_force<S>(v_i, data.I_body[i] * v_i);
    const Mat3<S>& E_rotor = data.X_rotor[i].E;
    const Vec3<S> w_rotor = E_rotor * ang(data.v[p]) + s_qd_rotor;
    const Vec3<S> alpha_rotor = E_rotor * ang(data.a[p]) + w_rotor.cross(s_qd_rotor);
    const Mat3<S>& J_rotor = I_rotor.I_O;
    data.f_rotor[i].template head<3>() = J_rotor * alpha_rotor + w_rotor.cross(Vec3<S>(J_rotor * w_rotor));
  }
  for (int i = nb - 1; i >= 1; --i) {
    const int p = model.parent[i];
    const S N = S(model.drive[i - 1].gear_ratio);
    const Vec3<S> n_rotor = data.f_rotor[i].template head<3>();
    data.nle[Model::v_index(i - 1)] =
        axial(model.axis[i], data.f[i]) + N * model.axis[i].template cast<S>().dot(n_rotor);
    data.f[p] += data.X_up[i].apply_transpose(data.f[i]);
    data.f[p].template head<3>() += data.X_rotor[i].E.transpose() * n_rotor;
  }
  data.nle.template head<6>() = data.f[0];
}

}  // namespace detail

template <class S>
Data<S>::Data(const Model& model) {
  const int nb = model.n_bodies;
  X_up.assign(nb, Transform<S>());
  X_world.assign(nb, Transform<S>());
  X_rotor.resize(nb);
  I_body.resize(nb);
  I_rotor.resize(nb);
  for (int i = 0; i < nb; ++i) {
    X_rotor[i] = model.X_tree[i].template cast<S>();
    I_body[i] = model.inertia[i].template cast<S>();
    I_rotor[i] = model.rotor_inertia[i].template cast<S>();
  }
  I_rotor_parent.resize(nb);
  for (int i = 0; i < nb; ++i) I_rotor_parent[i] = I_rotor[i].transformed_to_parent(X_rotor[i]);
  const Vec6<S> zero6 = Vec6<S>::Zero();
  v.assign(nb, zero6);
  a_bias.assign(nb, zero6);
  v_rotor.assign(nb, zero6);
  a.assign(nb, zero6);
  f.assign(nb, zero6);
  a_rotor.assign(nb, zero6);
  f_rotor.assign(nb, zero6);
  I_composite.resize(nb);
  IA.assign(nb, Mat6<S>::Zero());
  pA.assign(nb, zero6);
  U.assign(nb, zero6);
  U_rotor.assign(nb, zero6);
  U_total.assign(nb, zero6);
  c.assign(nb, zero6);
  c_rotor.assign(nb, zero6);
  d.assign(nb, S(0));
  u.assign(nb, S(0));
  tau = VecX<S>::Zero(model.nv);
  nle = VecX<S>::Zero(model.nv);
  M = MatX<S>::Zero(model.nv, model.nv);
  ddq = VecX<S>::Zero(model.nv);
  com = Vec3<S>::Zero();
  J_com = Mat3X<S>::Zero(3, model.nv);
  A_G = Mat6X<S>::Zero(6, model.nv);
  I_G = Mat6<S>::Zero();
  h_G = Vec6<S>::Zero();
  dA_G_v = Vec6<S>::Zero();
}

template <class S>
void forward_kinematics(const Model& model, Data<S>& data, const VecX<S>& q) {
  detail::check_sizes<S>(model, q, nullptr, nullptr);
  Transform<S>& X0 = data.X_up[0];
  X0.E = base_rotation<S>(q).transpose();
  X0.r = q.template head<3>();
  data.X_world[0] = X0;
  for (int i = 1; i < model.n_bodies; ++i) {
    data.X_up[i] = detail::joint_transform<S>(model, i, q[Model::q_index(i - 1)]);
    data.X_world[i] = data.X_up[i] * data.X_world[model.parent[i]];
  }
}

template <class S>
void forward_kinematics(const Model& model, Data<S>& data, const VecX<S>& q, const VecX<S>& v) {
  detail::check_sizes<S>(model, q, &v, nullptr);
  forward_kinematics(model, data, q);
  data.v[0] = v.template head<6>();
  data.a_bias[0].setZero();
  for (int i = 1; i < model.n_bodies; ++i) {
    const int p = model.parent[i];
    const S qd = v[Model::v_index(i - 1)];
    const Vec6<S> vJ = detail::revolute_motion<S>(model.axis[i], qd);
    data.v[i] = data.X_up[i].apply(data.v[p]) + vJ;
    data.c[i] = cross_motion<S>(data.v[i], vJ);
    data.a_bias[i] = data.X_up[i].apply(data.a_bias[p]) + data.c[i];
    const Vec6<S> vJ_rotor = detail::revolute_motion<S>(model.axis[i], S(model.drive[i - 1].gear_ratio) * qd);
    data.v_rotor[i] = data.X_rotor[i].apply(data.v[p]) + vJ_rotor;
    data.c_rotor[i] = cross_motion<S>(data.v_rotor[i], vJ_rotor);
  }
}

template <class S>
Mat3<S> body_rotation(const Data<S>& data, int body) {
  return data.X_world[body].E.transpose();
}

template <class S>
Vec3<S> point_position(const Data<S>& data, int body, const Vec3<S>& p_B) {
  const Transform<S>& X = data.X_world[body];
  return X.r + X.E.transpose() * p_B;
}

template <class S>
void frame_jacobian(const Model& model, const Data<S>& data, int body, const Vec3<S>& p_B, Mat6X<S>& J) {
  J.setZero(6, model.nv);
  const Vec3<S> p_W = point_position(data, body, p_B);
  for (int i = body; i > 0; i = model.parent[i]) {
    const Vec3<S> axis_W = data.X_world[i].E.transpose() * model.axis[i].template cast<S>();
    const int col = Model::v_index(i - 1);
    J.template block<3, 1>(0, col) = axis_W;
    J.template block<3, 1>(3, col) = axis_W.cross(Vec3<S>(p_W - data.X_world[i].r));
  }
  const Mat3<S> R_WB = data.X_world[0].E.transpose();
  J.template block<3, 3>(0, 0) = R_WB;
  J.template block<3, 3>(3, 0) = -skew<S>(Vec3<S>(p_W - data.X_world[0].r)) * R_WB;
  J.template block<3, 3>(3, 3) = R_WB;
}

template <class S>
void point_jacobian(const Model& model, const Data<S>& data, int body, const Vec3<S>& p_B, Mat3X<S>& J) {
  J.setZero(3, model.nv);
  const Vec3<S> p_W = point_position(data, body, p_B);
  for (int i = body; i > 0; i = model.parent[i]) {
    const Vec3<S> axis_W = data.X_world[i].E.transpose() * model.axis[i].template cast<S>();
    J.col(Model::v_index(i - 1)) = axis_W.cross(Vec3<S>(p_W - data.X_world[i].r));
  }
  const Mat3<S> R_WB = data.X_world[0].E.transpose();
  J.template block<3, 3>(0, 0) = -skew<S>(Vec3<S>(p_W - data.X_world[0].r)) * R_WB;
  J.template block<3, 3>(0, 3) = R_WB;
}

template <class S>
Vec3<S> point_velocity(const Data<S>& data, int body, const Vec3<S>& p_B) {
  const Vec6<S>& v = data.v[body];
  const Vec3<S> v_B = Vec3<S>(lin(v)) + Vec3<S>(ang(v)).cross(p_B);
  return data.X_world[body].E.transpose() * v_B;
}

template <class S>
Vec3<S> point_acceleration_bias(const Data<S>& data, int body, const Vec3<S>& p_B) {
  const Vec6<S>& v = data.v[body];
  const Vec6<S>& a = data.a_bias[body];
  const Vec3<S> w = ang(v);
  const Vec3<S> v_point = Vec3<S>(lin(v)) + w.cross(p_B);
  const Vec3<S> a_point = Vec3<S>(lin(a)) + Vec3<S>(ang(a)).cross(p_B) + w.cross(v_point);
  return data.X_world[body].E.transpose() * a_point;
}

template <class S>
const VecX<S>& rnea(const Model& model, Data<S>& data, const VecX<S>& q, const VecX<S>& v, const VecX<S>& a) {
  detail::rnea_impl(model, data, q, v, &a, true);
  return data.tau;
}

template <class S>
const VecX<S>& rnea_no_gravity(const Model& model, Data<S>& data, const VecX<S>& q, const VecX<S>& v,
                               const VecX<S>& a) {
  detail::rnea_impl(model, data, q, v, &a, false);
  return data.tau;
}

template <class S>
const VecX<S>& nonlinear_effects(const Model& model, Data<S>& data, const VecX<S>& q, const VecX<S>& v) {
  detail::rnea_impl<S>(model, data, q, v, nullptr, true);
  data.nle = data.tau;
  return data.nle;
}

template <class S>
const MatX<S>& crba(const Model& model, Data<S>& data, const VecX<S>& q) {
  forward_kinematics(model, data, q);
  detail::mass_matrix_from_placements(model, data);
  return data.M;
}

// flatten: the spatial-algebra helpers are inlined into the three recursions (GCC otherwise leaves spatial(),
// apply_transpose() and the cross products as calls; measured: the pass about 10 % faster).
template <class S>
[[gnu::flatten]] void crba_and_nonlinear_effects(const Model& model, Data<S>& data, const VecX<S>& q,
                                                 const VecX<S>& v) {
  detail::check_sizes<S>(model, q, &v, nullptr);
  forward_kinematics(model, data, q);
  detail::mass_matrix_from_placements(model, data);
  detail::velocities_and_nonlinear_effects(model, data, v);
}

template <class S>
const VecX<S>& aba(const Model& model, Data<S>& data, const VecX<S>& q, const VecX<S>& v, const VecX<S>& tau) {
  detail::check_sizes(model, q, &v, &tau);
  forward_kinematics(model, data, q, v);
  const int nb = model.n_bodies;
  for (int i = 0; i < nb; ++i) {
    data.IA[i] = data.I_body[i].matrix();
    data.pA[i] = cross_force<S>(data.v[i], data.I_body[i] * data.v[i]);
  }
  for (int i = nb - 1; i >= 1; --i) {
    const int p = model.parent[i];
    const S N = S(model.drive[i - 1].gear_ratio);
    const Vec3d& axis = model.axis[i];
    const Inertia<S>& I_rotor = data.I_rotor[i];
    const Vec6<S> p_rotor = cross_force<S>(data.v_rotor[i], I_rotor * data.v_rotor[i]);
    data.U[i] = data.IA[i].template leftCols<3>() * axis.template cast<S>();
    data.U_rotor[i] = I_rotor * detail::revolute_motion<S>(axis, N);
    data.d[i] = detail::axial(axis, data.U[i]) + N * detail::axial(axis, data.U_rotor[i]);
    data.u[i] = tau[Model::v_index(i - 1)] - detail::axial(axis, data.pA[i]) - N * detail::axial(axis, p_rotor) -
                data.U[i].dot(data.c[i]) - data.U_rotor[i].dot(data.c_rotor[i]);
    data.U_total[i] = data.X_up[i].apply_transpose(data.U[i]) + data.X_rotor[i].apply_transpose(data.U_rotor[i]);
    // IA[p] += X_upᵀ IA X_up + X_rotorᵀ I_rotor X_rotor − U_total U_totalᵀ / d (the rotor is a rigid inertia: its
    // transform is the cheap Inertia one).
    detail::add_congruence_symmetric(data.IA[p], data.X_up[i], data.IA[i]);
    detail::add_inertia(data.IA[p], I_rotor.transformed_to_parent(data.X_rotor[i]));
    data.IA[p].noalias() -= data.U_total[i] * (data.U_total[i].transpose() / data.d[i]);
    data.pA[p] += data.X_up[i].apply_transpose(Vec6<S>(data.pA[i] + data.IA[i] * data.c[i])) +
                  data.X_rotor[i].apply_transpose(Vec6<S>(p_rotor + I_rotor * data.c_rotor[i])) +
                  data.U_total[i] * (data.u[i] / data.d[i]);
  }
  // Gravity as a fictitious base acceleration: a0' = a0 − a_g (body coordinates).
  Vec6<S> minus_g = Vec6<S>::Zero();
  minus_g.template tail<3>() = -(data.X_world[0].E * model.gravity.template cast<S>());
  const Vec6<S> rhs = Vec6<S>(tau.template head<6>()) - data.pA[0] - data.IA[0] * minus_g;
  const Vec6<S> a_base = data.IA[0].ldlt().solve(rhs);
  data.ddq.template head<6>() = a_base;
  data.a[0] = a_base + minus_g;
  for (int i = 1; i < nb; ++i) {
    const int p = model.parent[i];
    const S qdd = (data.u[i] - data.U_total[i].dot(data.a[p])) / data.d[i];
    data.ddq[Model::v_index(i - 1)] = qdd;
    data.a[i] = data.X_up[i].apply(data.a[p]) + detail::revolute_motion<S>(model.axis[i], qdd) + data.c[i];
  }
  return data.ddq;
}

template <class S>
const Vec3<S>& center_of_mass(const Model& model, Data<S>& data, const VecX<S>& q) {
  forward_kinematics(model, data, q);
  Vec3<S> first_moment = Vec3<S>::Zero();
  S mass = S(0);
  for (int i = 0; i < model.n_bodies; ++i) {
    const Inertia<S>& I = data.I_body[i];
    first_moment += I.mass * point_position(data, i, I.com());
    mass += I.mass;
  }
  data.com = first_moment / mass;
  return data.com;
}

template <class S>
void centroidal_momentum_matrix(const Model& model, Data<S>& data, const VecX<S>& q) {
  forward_kinematics(model, data, q);
  detail::composite_inertias(model, data);
  const Inertia<S>& I0 = data.I_composite[0];
  const Transform<S>& X0 = data.X_world[0];
  data.com = point_position(data, 0, I0.com());
  // Base columns: X*_{G←B} I_C.
  const Mat6<S> I0m = I0.matrix();
  for (int k = 0; k < 6; ++k) {
    data.A_G.col(k) = detail::base_force_to_point<S>(X0, Vec6<S>(I0m.col(k)), data.com);
  }
  for (int i = 1; i < model.n_bodies; ++i) {
    const S N = S(model.drive[i - 1].gear_ratio);
    const Vec6<S> F = data.I_composite[i] * detail::revolute_motion<S>(model.axis[i], S(1));
    const Vec6<S> F_rotor = data.I_rotor[i] * detail::revolute_motion<S>(model.axis[i], N);
    const int p = model.parent[i];
    // Both to world coordinates (rotor_X_world = X_rotor · parent_X_world), then to G.
    const Vec6<S> F_W = data.X_world[i].apply_transpose(F) +
                        data.X_world[p].apply_transpose(data.X_rotor[i].apply_transpose(F_rotor));
    data.A_G.col(Model::v_index(i - 1)) =
        spatial<S>(Vec3<S>(ang(F_W)) - data.com.cross(Vec3<S>(lin(F_W))), Vec3<S>(lin(F_W)));
  }
  // I_G: the composite inertia seen from G (world-aligned axes at the CoM). B_X_G: E = R_BW, r = p_WB − com.
  Transform<S> B_X_G;
  B_X_G.E = X0.E;
  B_X_G.r = X0.r - data.com;
  data.I_G = I0.transformed_to_parent(B_X_G).matrix();
  data.J_com = data.A_G.template bottomRows<3>() / I0.mass;
}

template <class S>
void centroidal_dynamics(const Model& model, Data<S>& data, const VecX<S>& q, const VecX<S>& v) {
  detail::rnea_impl<S>(model, data, q, v, nullptr, false);
  const Vec6<S> f_base = data.tau.template head<6>();
  centroidal_momentum_matrix(model, data, q);
  data.h_G = data.A_G * v;
  data.dA_G_v = detail::base_force_to_point<S>(data.X_world[0], f_base, data.com);
}

extern template struct Data<double>;
extern template void forward_kinematics(const Model&, Data<double>&, const VecXd&);
extern template void forward_kinematics(const Model&, Data<double>&, const VecXd&, const VecXd&);
extern template const VecXd& rnea(const Model&, Data<double>&, const VecXd&, const VecXd&, const VecXd&);
extern template const MatXd& crba(const Model&, Data<double>&, const VecXd&);
extern template void crba_and_nonlinear_effects(const Model&, Data<double>&, const VecXd&, const VecXd&);
extern template const VecXd& aba(const Model&, Data<double>&, const VecXd&, const VecXd&, const VecXd&);
extern template void centroidal_momentum_matrix(const Model&, Data<double>&, const VecXd&);
extern template void centroidal_dynamics(const Model&, Data<double>&, const VecXd&, const VecXd&);

}  // namespace aakd
