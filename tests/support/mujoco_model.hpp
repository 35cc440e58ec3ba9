#pragma once
/// MuJoCo 2.2.2 as an independent oracle (tests and benchmarks only): one of our URDFs loaded into MuJoCo with a
/// floating base, and every quantity mapped into our coordinates.
///
/// Coordinates. Ours (models/model.hpp): q = [p_WB, quat_WB (w x y z), joints], v = [ω_B, v_B (base coordinates),
/// q̇]. MuJoCo's free joint: qpos = [p_WB, quat_WB (w x y z)], qvel = [ṗ_WB (world), ω_B (base coordinates)], and
/// qacc is the time derivative of qvel. Hinge joints are matched by name (MuJoCo may order them differently).
/// With T the velocity map (qvel = T v):
///   qvel = T v,   qacc = T a + c   (c = [R_WB (ω_B × v_B); 0]: the derivative of R_WB),
///   M = Tᵀ M_mj T,   τ = Tᵀ τ_mj,   J = J_mj T.
///
/// MuJoCo's side has no rotors and no armature: compare it with `without_rotors(model)`. Constraints (contacts,
/// limits) and passive forces are disabled in the loaded model, so qfrc_inverse = M_mj qacc + qfrc_bias exactly.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "models/model.hpp"
#include "models/spatial.hpp"

struct mjModel_;
struct mjData_;

namespace aakd::testing {

/// A copy of `model` with rotors switched off: gear ratio 1 and zero rotor inertia on every joint.
Model without_rotors(const Model& model);

class MujocoModel {
 public:
  /// Writes a MuJoCo-loadable copy of `urdf` (a temp file: a `world` link, a floating joint to `model`'s base link,
  /// and a <mujoco><compiler/></mujoco> element), loads it with mj_loadXML and maps its joints onto `model`'s.
  /// Throws InputError when MuJoCo rejects the file or a joint of `model` has no hinge of the same name.
  MujocoModel(const Model& model, const std::filesystem::path& urdf);
  MujocoModel(const MujocoModel&) = delete;
  MujocoModel& operator=(const MujocoModel&) = delete;

  // ---- state, in our coordinates ----

  /// Writes qpos and qvel from our q (dim nq) and v (dim nv).
  void set_state(const VecXd& q, const VecXd& v);
  /// Our q read back from qpos (dim nq).
  VecXd configuration() const;
  /// Our v read back from qvel (dim nv).
  VecXd velocity() const;
  /// The velocity map T at q: qvel = T v (dim nv × nv).
  MatXd velocity_map(const VecXd& q) const;

  // ---- quantities at a state, in our coordinates (each runs the MuJoCo pipeline it needs) ----

  /// Joint-space mass matrix Tᵀ M_mj T (mj_fullM of qM after mj_forward).
  MatXd mass_matrix(const VecXd& q);
  /// C(q, v) v + g(q) from qfrc_bias: Tᵀ (qfrc_bias + M_mj c).
  VecXd bias_forces(const VecXd& q, const VecXd& v);
  /// Inverse dynamics Tᵀ qfrc_inverse with qacc = T a + c (mj_inverse).
  VecXd inverse_dynamics(const VecXd& q, const VecXd& v, const VecXd& a);
  /// Forward dynamics: our a from qacc (mj_forward), with τ applied as qfrc_applied = T⁻ᵀ τ.
  VecXd forward_dynamics(const VecXd& q, const VecXd& v, const VecXd& tau);
  /// Centre of mass (world): subtree_com of the base body.
  Vec3d center_of_mass(const VecXd& q);
  /// CoM Jacobian (world): ṗ_com = J v (mj_jacSubtreeCom of the base body, dim 3 × nv).
  Mat3X<double> com_jacobian(const VecXd& q);
  /// Centroidal momentum [k_G; p] (world axes, angular about the CoM): subtree_angmom and subtree mass ×
  /// subtree_linvel of the base body (mj_subtreeVel).
  Vec6d centroidal_momentum(const VecXd& q, const VecXd& v);
  /// World position of the origin of the body named `link` (a URDF link; fixed links are bodies too).
  Vec3d link_position(const VecXd& q, const std::string& link);
  /// Jacobian of the frame at the origin of `link`: [ω_W; ṗ_W] = J v (mj_jac, dim 6 × nv).
  Mat6X<double> link_jacobian(const VecXd& q, const std::string& link);

  /// The centroidal momentum matrix A_G (our columns, dim 6 × nv) at the current qpos, from the free joint's rows
  /// of MuJoCo's mass matrix (generalized momentum of the free joint = [L_W; K_O,B]: linear momentum in world and
  /// angular momentum about the base origin in base coordinates), moved to the CoM: k_G = R_WB K_O,B − (c − p) × L.
  /// Runs mj_kinematics, mj_comPos, mj_crb and mj_fullM into preallocated buffers (what the benchmark times).
  void centroidal_momentum_matrix(Mat6X<double>& A_G);

  // ---- time stepping ----

  /// Advances the current state by `steps` steps of MuJoCo's RK4 integrator with time step dt_s.
  void step_rk4(double dt_s, int steps);

  // ---- raw access (benchmarks) ----

  mjModel_* mj_model() const { return m_.get(); }
  mjData_* mj_data() const { return d_.get(); }
  /// MuJoCo body id of a URDF link; throws InputError when absent.
  int body_id(const std::string& link) const;

 private:
  void set_configuration(const VecXd& q);
  /// qacc = T a + c at the current qpos/qvel.
  void set_acceleration(const VecXd& a);

  std::unique_ptr<mjModel_, void (*)(mjModel_*)> m_;
  std::unique_ptr<mjData_, void (*)(mjData_*)> d_;
  int nv_ = 0;
  int n_joints_ = 0;
  int base_qpos_ = 0;               ///< qpos address of the free joint
  int base_dof_ = 0;                ///< dof address of the free joint
  int base_body_ = 0;               ///< MuJoCo body id of our body 0
  std::vector<int> joint_qpos_;     ///< our joint j → MuJoCo qpos address
  std::vector<int> joint_dof_;      ///< our joint j → MuJoCo dof address
  std::vector<double> full_M_;      ///< nv × nv row-major buffer for mj_fullM
};

}  // namespace aakd::testing
