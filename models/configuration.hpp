#pragma once
/// The configuration manifold: q = [p_WB, quat_WB (w x y z), joints] (dim nq), tangent v = [ω_B, v_B, q̇] (dim nv).
/// The base lives on R³ × SO(3) with body-frame increments: integrate moves p_WB by R_WB·δp and R_WB by exp(δω).
/// This is singularity-free in every orientation (flips pass pitch ±90°).
#include <random>

#include "models/model.hpp"
#include "models/spatial.hpp"

namespace aakd {

/// Rotation matrix R_WB of a unit quaternion stored (w, x, y, z).
template <class S>
Mat3<S> quaternion_to_rotation(const S& w, const S& x, const S& y, const S& z) {
  Mat3<S> R;
  R << S(1) - S(2) * (y * y + z * z), S(2) * (x * y - w * z), S(2) * (x * z + w * y),  //
      S(2) * (x * y + w * z), S(1) - S(2) * (x * x + z * z), S(2) * (y * z - w * x),   //
      S(2) * (x * z - w * y), S(2) * (y * z + w * x), S(1) - S(2) * (x * x + y * y);
  return R;
}

template <class S>
Mat3<S> base_rotation(const VecX<S>& q) {
  return quaternion_to_rotation<S>(q[3], q[4], q[5], q[6]);
}

/// Unit quaternion (w, x, y, z) of a rotation matrix (w ≥ 0).
Eigen::Vector4d rotation_to_quaternion(const Mat3d& R);

/// The neutral configuration: base at the origin with identity orientation, every joint at zero. (dim model.nq)
VecXd neutral_configuration(const Model& model);

/// q ⊕ v: the configuration reached from q by the tangent increment v (dim model.nv). Result dim model.nq.
template <class S>
VecX<S> integrate(const Model& model, const VecX<S>& q, const VecX<S>& v) {
  VecX<S> out(model.nq);
  const Mat3<S> R_WB = base_rotation<S>(q);
  const Vec3<S> dw = v.template head<3>();
  const Vec3<S> dp = v.template segment<3>(3);
  out.template head<3>() = q.template head<3>() + R_WB * dp;
  // Quaternion product q ⊗ exp(dw) keeps autodiff smooth and the sign continuous.
  using std::cos;
  using std::sin;
  using std::sqrt;
  const S theta2 = dw.squaredNorm();
  S c, s_over;
  if (theta2 < S(1e-12)) {
    c = S(1) - theta2 / S(8);
    s_over = S(0.5) - theta2 / S(48);
  } else {
    const S theta = sqrt(theta2);
    c = cos(theta / S(2));
    s_over = sin(theta / S(2)) / theta;
  }
  const S w1 = q[3], x1 = q[4], y1 = q[5], z1 = q[6];
  const S w2 = c, x2 = s_over * dw[0], y2 = s_over * dw[1], z2 = s_over * dw[2];
  out[3] = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2;
  out[4] = w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2;
  out[5] = w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2;
  out[6] = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2;
  out.tail(model.n_joints) = q.tail(model.n_joints) + v.tail(model.n_joints);
  return out;
}

/// q1 ⊖ q0: the tangent increment v with integrate(q0, v) = q1. (dim model.nv)
template <class S>
VecX<S> difference(const Model& model, const VecX<S>& q0, const VecX<S>& q1) {
  VecX<S> v(model.nv);
  const Mat3<S> R0 = base_rotation<S>(q0);
  const Mat3<S> R1 = base_rotation<S>(q1);
  v.template head<3>() = so3_log<S>(Mat3<S>(R0.transpose() * R1));
  v.template segment<3>(3) = R0.transpose() * (q1.template head<3>() - q0.template head<3>());
  v.tail(model.n_joints) = q1.tail(model.n_joints) - q0.tail(model.n_joints);
  return v;
}

/// Renormalises the base quaternion (after an external update), keeping w ≥ 0 is not required.
void normalize_configuration(const Model& model, VecXd& q);

/// A random configuration: base position in a 1 m cube, uniformly random orientation, joints uniform within limits.
VecXd random_configuration(const Model& model, std::mt19937& rng);

}  // namespace aakd
