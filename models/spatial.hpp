#pragma once
/// Spatial algebra (Featherstone), templated on the scalar so that autodiff types (ceres::Jet) run through it.
///
/// Conventions (docs/conventions.md):
///  - Spatial motion and force vectors are 6-vectors [angular; linear].
///  - Transform<S> X = B_X_A maps motion coordinates in frame A to frame B. It is stored as (E, r): E = B_R_A rotates
///    A coordinates into B coordinates, and r is the origin of B expressed in A.
///  - Quaternions are (w, x, y, z) and rotate body coordinates into world coordinates (R_WB).
#include <Eigen/Dense>

namespace aakd {

template <class S> using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S> using Vec6 = Eigen::Matrix<S, 6, 1>;
template <class S> using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S> using Mat6 = Eigen::Matrix<S, 6, 6>;
template <class S> using VecX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <class S> using MatX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <class S> using Mat3X = Eigen::Matrix<S, 3, Eigen::Dynamic>;
template <class S> using Mat6X = Eigen::Matrix<S, 6, Eigen::Dynamic>;
using Vec3d = Vec3<double>;
using Vec6d = Vec6<double>;
using Mat3d = Mat3<double>;
using Mat6d = Mat6<double>;
using VecXd = VecX<double>;
using MatXd = MatX<double>;

/// Skew matrix: skew(a) b = a × b.
template <class S>
Mat3<S> skew(const Vec3<S>& a) {
  Mat3<S> m;
  m << S(0), -a.z(), a.y(), a.z(), S(0), -a.x(), -a.y(), a.x(), S(0);
  return m;
}

template <class S>
auto ang(Vec6<S>& v) { return v.template head<3>(); }
template <class S>
auto lin(Vec6<S>& v) { return v.template tail<3>(); }
template <class S>
auto ang(const Vec6<S>& v) { return v.template head<3>(); }
template <class S>
auto lin(const Vec6<S>& v) { return v.template tail<3>(); }

template <class S>
Vec6<S> spatial(const Vec3<S>& angular, const Vec3<S>& linear) {
  Vec6<S> v;
  v << angular, linear;
  return v;
}

/// Motion cross product v ×m m (derivative of a motion vector m moving with velocity v).
template <class S>
Vec6<S> cross_motion(const Vec6<S>& v, const Vec6<S>& m) {
  const Vec3<S> w = ang(v), vl = lin(v);
  return spatial<S>(w.cross(Vec3<S>(ang(m))), w.cross(Vec3<S>(lin(m))) + vl.cross(Vec3<S>(ang(m))));
}

/// Force cross product v ×f f.
template <class S>
Vec6<S> cross_force(const Vec6<S>& v, const Vec6<S>& f) {
  const Vec3<S> w = ang(v), vl = lin(v);
  return spatial<S>(w.cross(Vec3<S>(ang(f))) + vl.cross(Vec3<S>(lin(f))), w.cross(Vec3<S>(lin(f))));
}

/// Plücker transform B_X_A stored as (E = B_R_A, r = origin of B in A coordinates).
template <class S>
struct Transform {
  Mat3<S> E = Mat3<S>::Identity();
  Vec3<S> r = Vec3<S>::Zero();

  static Transform identity() { return {}; }

  /// Motion A → B.
  Vec6<S> apply(const Vec6<S>& m) const {
    const Vec3<S> w = ang(m);
    return spatial<S>(E * w, E * (Vec3<S>(lin(m)) - r.cross(w)));
  }
  /// Motion B → A (inverse transform).
  Vec6<S> apply_inverse(const Vec6<S>& m) const {
    const Vec3<S> w = E.transpose() * ang(m);
    return spatial<S>(w, E.transpose() * lin(m) + r.cross(w));
  }
  /// Force B → A: X^T f (the dual of apply).
  Vec6<S> apply_transpose(const Vec6<S>& f) const {
    const Vec3<S> fl = E.transpose() * lin(f);
    return spatial<S>(E.transpose() * ang(f) + r.cross(fl), fl);
  }
  /// Force A → B: X^* f = X^{-T} f.
  Vec6<S> apply_force(const Vec6<S>& f) const {
    const Vec3<S> fl = lin(f);
    return spatial<S>(E * (Vec3<S>(ang(f)) - r.cross(fl)), E * fl);
  }
  /// Composition: (C_X_B) * (B_X_A) = C_X_A.
  Transform operator*(const Transform& B_X_A) const {
    Transform C_X_A;
    C_X_A.E = E * B_X_A.E;
    C_X_A.r = B_X_A.r + B_X_A.E.transpose() * r;
    return C_X_A;
  }
  Transform inverse() const {
    Transform A_X_B;
    A_X_B.E = E.transpose();
    A_X_B.r = -(E * r);
    return A_X_B;
  }
  /// Dense 6×6 motion transform.
  Mat6<S> matrix() const {
    Mat6<S> X = Mat6<S>::Zero();
    X.template topLeftCorner<3, 3>() = E;
    X.template bottomRightCorner<3, 3>() = E;
    X.template bottomLeftCorner<3, 3>() = -E * skew<S>(r);
    return X;
  }
  template <class T>
  Transform<T> cast() const {
    Transform<T> out;
    out.E = E.template cast<T>();
    out.r = r.template cast<T>();
    return out;
  }
};

/// Rotation matrix about a unit axis by angle q (active: rotates vectors).
template <class S>
Mat3<S> rotation_about(const Vec3<double>& axis, const S& q) {
  using std::cos;
  using std::sin;
  const S c = cos(q), s = sin(q), t = S(1) - c;
  const double x = axis.x(), y = axis.y(), z = axis.z();
  Mat3<S> R;
  R << t * x * x + c, t * x * y - s * z, t * x * z + s * y, t * x * y + s * z, t * y * y + c, t * y * z - s * x,
      t * x * z - s * y, t * y * z + s * x, t * z * z + c;
  return R;
}

/// Spatial inertia stored compactly: mass, first moment h = m c, rotational inertia about the frame origin.
template <class S>
struct Inertia {
  S mass = S(0);
  Vec3<S> h = Vec3<S>::Zero();
  Mat3<S> I_O = Mat3<S>::Zero();

  /// From mass, CoM position and rotational inertia about the CoM (all in the body frame).
  static Inertia from_com(const S& m, const Vec3<S>& com, const Mat3<S>& I_com) {
    Inertia out;
    out.mass = m;
    out.h = m * com;
    const Mat3<S> cx = skew<S>(com);
    out.I_O = I_com - m * cx * cx;
    return out;
  }

  Vec6<S> operator*(const Vec6<S>& v) const {
    const Vec3<S> w = ang(v), vl = lin(v);
    return spatial<S>(I_O * w + h.cross(vl), mass * vl - h.cross(w));
  }
  Inertia& operator+=(const Inertia& o) {
    mass += o.mass;
    h += o.h;
    I_O += o.I_O;
    return *this;
  }
  /// Expresses an inertia given in frame B in frame A: X^T I X, with X = B_X_A.
  Inertia transformed_to_parent(const Transform<S>& B_X_A) const {
    Inertia out;
    const Vec3<S> Eth = B_X_A.E.transpose() * h;
    out.mass = mass;
    out.h = Eth + mass * B_X_A.r;
    const Mat3<S> rx = skew<S>(B_X_A.r);
    out.I_O = B_X_A.E.transpose() * I_O * B_X_A.E - rx * skew<S>(Eth) - skew<S>(out.h) * rx;
    return out;
  }
  Vec3<S> com() const { return mass > S(0) ? Vec3<S>(h / mass) : Vec3<S>::Zero(); }
  Mat3<S> I_com() const {
    const Vec3<S> c = com();
    const Mat3<S> cx = skew<S>(c);
    return I_O + mass * cx * cx;
  }
  Mat6<S> matrix() const {
    Mat6<S> M;
    M.template topLeftCorner<3, 3>() = I_O;
    M.template topRightCorner<3, 3>() = skew<S>(h);
    M.template bottomLeftCorner<3, 3>() = -skew<S>(h);
    M.template bottomRightCorner<3, 3>() = mass * Mat3<S>::Identity();
    return M;
  }
  template <class T>
  Inertia<T> cast() const {
    Inertia<T> out;
    out.mass = T(mass);
    out.h = h.template cast<T>();
    out.I_O = I_O.template cast<T>();
    return out;
  }
};

/// Dense transform of a 6×6 inertia matrix: X^T I X.
template <class S>
Mat6<S> congruence(const Transform<S>& X, const Mat6<S>& I) {
  const Mat6<S> Xm = X.matrix();
  return Xm.transpose() * I * Xm;
}

// ---- SO(3) helpers (quaternions (w, x, y, z), rotation vectors) ----

/// Exponential map: rotation vector → rotation matrix (exact, smooth at zero for autodiff).
template <class S>
Mat3<S> so3_exp(const Vec3<S>& w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const S theta2 = w.squaredNorm();
  S a, b;  // R = I + a [w]x + b [w]x^2
  if (theta2 < S(1e-12)) {
    a = S(1) - theta2 / S(6);
    b = S(0.5) - theta2 / S(24);
  } else {
    const S theta = sqrt(theta2);
    a = sin(theta) / theta;
    b = (S(1) - cos(theta)) / theta2;
  }
  const Mat3<S> W = skew<S>(w);
  return Mat3<S>::Identity() + a * W + b * W * W;
}

/// Logarithm map: rotation matrix → rotation vector in (−π, π].
template <class S>
Vec3<S> so3_log(const Mat3<S>& R) {
  using std::acos;
  using std::atan2;
  using std::sqrt;
  const Vec3<S> axis_sin(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));  // 2 sin(θ) n
  const S cos_theta = (R.trace() - S(1)) / S(2);
  const S sin2_theta = axis_sin.squaredNorm() / S(4);
  // Small angles: θ n = axis_sin/2 · θ/sin θ with θ/sin θ ≈ 1 + sin²θ/6; no sqrt, so autodiff stays finite at zero.
  if (sin2_theta < S(1e-12) && cos_theta > S(0)) return axis_sin / S(2) * (S(1) + sin2_theta / S(6));
  const S sin_theta = sqrt(sin2_theta);
  const S theta = atan2(sin_theta, cos_theta);
  if (sin_theta < S(1e-6)) {
    // Near π: the axis from the symmetric part, sign from the skew part.
    const Mat3<S> B = (R + Mat3<S>::Identity()) / S(2);
    int k = 0;
    if (B(1, 1) > B(k, k)) k = 1;
    if (B(2, 2) > B(k, k)) k = 2;
    Vec3<S> n = B.col(k) / sqrt(B(k, k));
    if (axis_sin.dot(n) < S(0)) n = -n;
    return theta * n;
  }
  return theta / (S(2) * sin_theta) * axis_sin;
}

}  // namespace aakd
