#pragma once
/// Rigid-body kinematics and dynamics with rotors: free functions over a const Model and a preallocated Data.
/// Templated on the scalar (double, ceres::Jet). Conventions: models/model.hpp and docs/conventions.md.
///
///   Data<double> data(model);
///   forward_kinematics(model, data, q, v);      // placements, velocities, bias accelerations
///   rnea(model, data, q, v, a);                 // data.tau (dim nv), gravity included
///   crba(model, data, q);                       // data.M (dim nv × nv), rotors included
///   crba_and_nonlinear_effects(model, data, q, v);  // data.M and data.nle from one kinematics pass
///   aba(model, data, q, v, tau);                // data.ddq (dim nv)
///   centroidal_momentum_matrix(model, data, q); // data.A_G (6 × nv), data.I_G, data.com, data.J_com
#include <vector>

#include "models/configuration.hpp"
#include "models/model.hpp"
#include "models/spatial.hpp"

namespace aakd {

template <class S>
struct Data {
  explicit Data(const Model& model);

  // Kinematics (forward_kinematics).
  std::vector<Transform<S>> X_up;      ///< body_X_parent at q; X_up[0] = base_X_world
  std::vector<Transform<S>> X_world;   ///< body_X_world: E = R_BW (= R_WBᵀ), r = p_WB
  std::vector<Vec6<S>> v;              ///< body spatial velocity, body coordinates
  std::vector<Vec6<S>> a_bias;         ///< body spatial acceleration with q̈ = 0, body coordinates (no gravity)
  std::vector<Vec6<S>> v_rotor;        ///< rotor spatial velocity, rotor coordinates
  std::vector<Transform<S>> X_rotor;   ///< rotor_X_parent (constant; cast of Model::X_tree)

  // Workspaces.
  std::vector<Vec6<S>> a, f, a_rotor, f_rotor;
  std::vector<Inertia<S>> I_body, I_rotor;  ///< model inertias cast to S
  std::vector<Inertia<S>> I_rotor_parent;   ///< rotor inertia in its parent's coordinates (constant)
  std::vector<Inertia<S>> I_composite;
  std::vector<Mat6<S>> IA;
  std::vector<Vec6<S>> pA, U, U_rotor, U_total, c, c_rotor;
  std::vector<S> d, u;

  // Outputs.
  VecX<S> tau;            ///< rnea, dim nv
  VecX<S> nle;            ///< nonlinear_effects: C(q, v) v + g(q), dim nv
  MatX<S> M;              ///< crba, dim nv × nv, symmetric (both triangles filled)
  VecX<S> ddq;            ///< aba, dim nv
  Vec3<S> com;            ///< centre of mass, world (m)
  Mat3X<S> J_com;         ///< CoM Jacobian, world, dim 3 × nv
  Mat6X<S> A_G;           ///< centroidal momentum matrix, frame G (at the CoM, world-aligned), dim 6 × nv
  Mat6<S> I_G;            ///< centroidal composite rigid-body inertia (locked robot, rotors included)
  Vec6<S> h_G;            ///< centroidal momentum [k_G; p], dim 6
  Vec6<S> dA_G_v;         ///< centroidal bias Ȧ_G v, dim 6
};

// ---- kinematics ----

/// Placements of every body (data.X_up, data.X_world).
template <class S>
void forward_kinematics(const Model& model, Data<S>& data, const VecX<S>& q);
/// Placements, velocities and bias accelerations (q̈ = 0) of every body and rotor.
template <class S>
void forward_kinematics(const Model& model, Data<S>& data, const VecX<S>& q, const VecX<S>& v);

/// World position of a point p_B fixed on `body` (after forward_kinematics).
template <class S>
Vec3<S> point_position(const Data<S>& data, int body, const Vec3<S>& p_B);
/// World rotation R_WB of `body` (after forward_kinematics).
template <class S>
Mat3<S> body_rotation(const Data<S>& data, int body);

/// Jacobian of a point fixed on `body`: world-frame linear velocity = J v. J is 3 × nv (overwritten).
template <class S>
void point_jacobian(const Model& model, const Data<S>& data, int body, const Vec3<S>& p_B, Mat3X<S>& J);
/// Jacobian of a frame fixed on `body` at p_B: [ω_W; v_W of the point] = J v. J is 6 × nv (overwritten).
template <class S>
void frame_jacobian(const Model& model, const Data<S>& data, int body, const Vec3<S>& p_B, Mat6X<S>& J);
/// World-frame linear velocity of the point (after forward_kinematics with v).
template <class S>
Vec3<S> point_velocity(const Data<S>& data, int body, const Vec3<S>& p_B);
/// J̇ v of the point: its classical world-frame acceleration when q̈ = 0 (after forward_kinematics with v).
template <class S>
Vec3<S> point_acceleration_bias(const Data<S>& data, int body, const Vec3<S>& p_B);

// ---- dynamics ----

/// Inverse dynamics τ = M(q) a + C(q, v) v + g(q), rotors included. Writes data.tau (dim nv); the first 6 entries are
/// the wrench the base would need (zero for a free-floating robot with consistent a).
template <class S>
const VecX<S>& rnea(const Model& model, Data<S>& data, const VecX<S>& q, const VecX<S>& v, const VecX<S>& a);
/// Same with gravity switched off (for momentum derivatives).
template <class S>
const VecX<S>& rnea_no_gravity(const Model& model, Data<S>& data, const VecX<S>& q, const VecX<S>& v,
                               const VecX<S>& a);
/// C(q, v) v + g(q). Writes data.nle.
template <class S>
const VecX<S>& nonlinear_effects(const Model& model, Data<S>& data, const VecX<S>& q, const VecX<S>& v);
/// Joint-space mass matrix M(q) with rotors (composite rigid body algorithm). Writes data.M.
template <class S>
const MatX<S>& crba(const Model& model, Data<S>& data, const VecX<S>& q);
/// crba and nonlinear_effects in one pass: the placements at q once, the composite inertias, and the body velocities
/// inside the RNEA recursion. Writes data.M and data.nle (equal to theirs up to rounding) and leaves the placements
/// and body velocities of forward_kinematics(q, v) in data (not the bias accelerations or the rotors' terms).
template <class S>
void crba_and_nonlinear_effects(const Model& model, Data<S>& data, const VecX<S>& q, const VecX<S>& v);
/// Forward dynamics with rotors (articulated body algorithm): q̈ from τ (dim nv; the first 6 entries are a wrench on
/// the base, usually zero). Writes data.ddq.
template <class S>
const VecX<S>& aba(const Model& model, Data<S>& data, const VecX<S>& q, const VecX<S>& v, const VecX<S>& tau);

// ---- centre of mass and centroidal quantities ----

/// Centre of mass (world). Writes data.com. Calls forward_kinematics.
template <class S>
const Vec3<S>& center_of_mass(const Model& model, Data<S>& data, const VecX<S>& q);
/// A_G, I_G, com and J_com at q. Calls crba's composite pass (no full mass matrix).
template <class S>
void centroidal_momentum_matrix(const Model& model, Data<S>& data, const VecX<S>& q);
/// h_G = A_G v and the bias Ȧ_G v (data.h_G, data.dA_G_v); also fills what centroidal_momentum_matrix fills.
template <class S>
void centroidal_dynamics(const Model& model, Data<S>& data, const VecX<S>& q, const VecX<S>& v);

}  // namespace aakd

#include "models/dynamics_impl.hpp"
