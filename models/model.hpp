#pragma once
/// The robot model: a const description built from files (URDF + actuator YAML), Pinocchio-style.
///
/// Layout: body 0 is the floating base; body i (1..n) is moved by actuated revolute joint i−1, whose parent body
/// parent[i] < i (topological order). Fixed URDF joints are merged into their parent body; their links stay as frames.
///
/// Configuration q (dim nq = 7 + n): [p_WB (3, world), quat_WB (4, w x y z), joint angles (n)].
/// Tangent v (dim nv = 6 + n):       [ω_B (3), v_B (3) — base spatial velocity in base coordinates, joint rates (n)].
/// Joint j has q index 7 + j and v index 6 + j.
///
/// Rotors (the Cheetah model): the rotor of joint j is a body fixed to the joint's parent, spinning at gear_ratio·q̇_j
/// about the joint axis. Its inertia is axisymmetric about that axis and its mass is already counted in the parent
/// link, so it contributes rotational inertia only and its placement in the parent is constant.
#include <string>
#include <vector>

#include "models/spatial.hpp"

namespace aakd {

struct JointLimits {
  double lower = 0;      ///< rad
  double upper = 0;      ///< rad
  double velocity = 0;   ///< rad/s, from the URDF <limit>
  double effort = 0;     ///< N·m, from the URDF <limit>
};

/// What drives a joint: module, total gear ratio and rotor, from the actuator YAML.
struct JointDrive {
  std::string module;               ///< actuator module name, e.g. "U10"
  double gear_ratio = 1;            ///< rotor turns per joint turn (module ratio × belt ratio)
  double rotor_inertia_spin = 0;    ///< kg·m², rotor about its spin axis (rotor side)
  double rotor_inertia_transverse = 0;  ///< kg·m², rotor about a perpendicular axis through its centre
};

/// A named point fixed on a body (contacts, sensors, link origins of merged fixed links).
struct Frame {
  std::string name;
  int body = 0;                                  ///< body index
  Transform<double> X_body;                      ///< frame_X_body (placement of the frame in the body)
};

enum class ContactRole { Foot, Collision };

/// A point that can touch the ground. Foot contacts (toe, heel) carry forces in the planner and controllers;
/// collision points (knees, hands, head, torso corners) exist so that a fall is detected.
struct ContactPoint {
  std::string name;
  int body = 0;
  Vec3d p_B = Vec3d::Zero();   ///< position on the body, body coordinates (m)
  ContactRole role = ContactRole::Foot;
  std::string foot;            ///< for Foot contacts: the foot (link) it belongs to, e.g. "left_foot"
};

struct Model {
  std::string name;               ///< URDF robot name
  std::string source;             ///< the files it was built from
  std::string hash;               ///< hex digest of the URDF and actuator file contents (identifies the robot)

  int n_joints = 0;               ///< actuated joints n
  int n_bodies = 0;               ///< n + 1
  int nq = 7;                     ///< 7 + n
  int nv = 6;                     ///< 6 + n

  std::vector<std::string> body_names;        ///< dim n_bodies (URDF link names)
  std::vector<std::string> joint_names;       ///< dim n
  std::vector<int> parent;                    ///< dim n_bodies; parent[0] = −1
  std::vector<Transform<double>> X_tree;      ///< dim n_bodies; joint frame X parent body, at q = 0 (entry 0 unused)
  std::vector<Vec3d> axis;                    ///< dim n_bodies; unit joint axis in the joint frame (entry 0 unused)
  std::vector<Inertia<double>> inertia;       ///< dim n_bodies; link inertia in body coordinates
  std::vector<Inertia<double>> rotor_inertia; ///< dim n_bodies; rotor inertia in the joint frame (entry 0 zero)
  std::vector<JointLimits> limits;            ///< dim n
  std::vector<JointDrive> drive;              ///< dim n
  std::vector<Frame> frames;                  ///< every URDF link, by name
  std::vector<ContactPoint> contacts;         ///< foot contacts first, in file order, then collision points
  Vec3d gravity{0, 0, -9.81};                 ///< m/s², world frame

  double total_mass() const;
  int joint_index(const std::string& joint_name) const;   ///< −1 when absent
  int body_index(const std::string& body_name) const;     ///< −1 when absent
  int frame_index(const std::string& frame_name) const;   ///< −1 when absent
  int contact_index(const std::string& contact_name) const;  ///< −1 when absent
  /// Indices (into contacts) of the foot contacts, in order.
  std::vector<int> foot_contacts() const;
  /// Body index moved by joint j.
  static int body_of_joint(int j) { return j + 1; }
  static int q_index(int j) { return 7 + j; }
  static int v_index(int j) { return 6 + j; }
};

/// Body-frame quantities of the base in q (views, no copies).
template <class Derived>
auto base_position(const Eigen::MatrixBase<Derived>& q) { return q.template head<3>(); }
template <class Derived>
auto base_quaternion(const Eigen::MatrixBase<Derived>& q) { return q.template segment<4>(3); }

}  // namespace aakd
