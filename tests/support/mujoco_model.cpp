#include "tests/support/mujoco_model.hpp"

#include <mujoco/mujoco.h>
#include <unistd.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <regex>

#include "models/configuration.hpp"
#include "models/error.hpp"
#include "models/io.hpp"

namespace aakd::testing {

namespace {

using RowMajorMatXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Size of the buffer MuJoCo writes its load error into.
constexpr int kErrorBufferSize = 1024;
/// Name of the free joint added between the world and the base link.
constexpr const char* kFloatingJointName = "aakd_floating_base";

/// Compiler options: keep our inertias as they are (the loader already checked them, and MuJoCo must not "fix"
/// them or the comparison is void), drop visuals (MuJoCo would turn them into geoms), never derive inertia from
/// geometry, and keep fixed links as bodies so that contact links are addressable by name.
constexpr const char* kMujocoCompilerElement =
    "<mujoco><compiler angle=\"radian\" balanceinertia=\"false\" discardvisual=\"true\" fusestatic=\"false\" "
    "inertiafromgeom=\"false\"/></mujoco>";

std::string number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

/// URDF roll-pitch-yaw of a rotation R = Rz(yaw) Ry(pitch) Rx(roll).
Vec3d rpy_of(const Mat3d& R) {
  return Vec3d(std::atan2(R(2, 1), R(2, 2)), std::atan2(-R(2, 0), std::hypot(R(2, 1), R(2, 2))),
               std::atan2(R(1, 0), R(0, 0)));
}

/// The <inertial> element of `link` in principal axes. MuJoCo diagonalises a full inertia with an iterative
/// Jacobi solver (mju_eig3) that stops at about 4e-8 relative error on the torso's inertia, which shows as 2e-10
/// relative in the mass matrix; Eigen's QR iteration converges to rounding, so MuJoCo gets the diagonal form.
std::string principal_inertial(const urdf::Inertial& in) {
  Mat3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Eigen::SelfAdjointEigenSolver<Mat3d> eig(I);
  Mat3d V = eig.eigenvectors();  // inertial-frame axes of the principal frame
  if (V.determinant() < 0) V.col(2) = -V.col(2);
  double x, y, z, w;
  in.origin.rotation.getQuaternion(x, y, z, w);
  const Mat3d R_link_principal = Eigen::Quaterniond(w, x, y, z).toRotationMatrix() * V;
  const Vec3d rpy = rpy_of(R_link_principal);
  const Vec3d& m = eig.eigenvalues();
  const urdf::Vector3& p = in.origin.position;
  return "<inertial><origin xyz=\"" + number(p.x) + " " + number(p.y) + " " + number(p.z) + "\" rpy=\"" +
         number(rpy[0]) + " " + number(rpy[1]) + " " + number(rpy[2]) + "\"/><mass value=\"" + number(in.mass) +
         "\"/><inertia ixx=\"" + number(m[0]) + "\" iyy=\"" + number(m[1]) + "\" izz=\"" + number(m[2]) +
         "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>";
}

/// Replaces every link's <inertial> element by its principal-axes form.
std::string with_principal_inertias(const std::string& text, const std::string& file) {
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(text);
  if (!urdf) throw InputError(where(file) + "urdfdom rejected the file");
  static const std::regex link_or_inertial(
      R"(<link\s[^>]*name\s*=\s*["']([^"']+)["']|<inertial>[\s\S]*?</inertial>)");
  std::string out;
  std::string link;
  std::size_t copied = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), link_or_inertial); it != std::sregex_iterator();
       ++it) {
    if ((*it)[1].matched) {
      link = (*it)[1].str();
      continue;
    }
    const urdf::LinkConstSharedPtr l = urdf->getLink(link);
    AAKD_DEMAND(l && l->inertial, "no inertial parsed for link '" + link + "'");
    out += text.substr(copied, it->position() - copied) + principal_inertial(*l->inertial);
    copied = it->position() + it->length();
  }
  return out + text.substr(copied);
}

/// The URDF text with the MuJoCo element, a world link and a floating joint to `base_link` inserted after <robot>.
std::string mujoco_urdf_text(const std::string& text, const std::string& file, const std::string& base_link) {
  if (text.find("<mujoco") != std::string::npos) {
    throw InputError(where(file) + "already has a <mujoco> element; expected a plain URDF");
  }
  const std::size_t robot = text.find("<robot");
  const std::size_t robot_end = robot == std::string::npos ? robot : text.find('>', robot);
  if (robot_end == std::string::npos) throw InputError(where(file) + "no <robot> element");
  const std::string insert = std::string("\n  ") + kMujocoCompilerElement + "\n  <link name=\"world\"/>\n" +
                             "  <joint name=\"" + kFloatingJointName + "\" type=\"floating\">\n" +
                             "    <parent link=\"world\"/>\n    <child link=\"" + base_link + "\"/>\n  </joint>\n";
  std::string out = with_principal_inertias(text, file);
  out.insert(out.find('>', out.find("<robot")) + 1, insert);
  return out;
}

}  // namespace

Model without_rotors(const Model& model) {
  Model out = model;
  for (JointDrive& d : out.drive) {
    d.gear_ratio = 1;
    d.rotor_inertia_spin = 0;
    d.rotor_inertia_transverse = 0;
  }
  for (Inertia<double>& I : out.rotor_inertia) I = Inertia<double>();
  return out;
}

MujocoModel::MujocoModel(const Model& model, const std::filesystem::path& urdf)
    : m_(nullptr, mj_deleteModel), d_(nullptr, mj_deleteData), nv_(model.nv), n_joints_(model.n_joints) {
  const std::string text = mujoco_urdf_text(read_text_file(urdf), urdf.string(), model.body_names[0]);
  // MuJoCo reads files only; the copy lives in the temp folder for the duration of the load.
  const std::filesystem::path copy = std::filesystem::temp_directory_path() /
                                     ("aakd_mujoco_" + std::to_string(::getpid()) + "_" +
                                      std::to_string(reinterpret_cast<std::uintptr_t>(this)) + ".urdf");
  write_file_atomically(copy, text);
  std::array<char, kErrorBufferSize> error{};
  m_.reset(mj_loadXML(copy.c_str(), nullptr, error.data(), kErrorBufferSize));
  std::filesystem::remove(copy);
  if (!m_) throw InputError(where(urdf.string()) + "MuJoCo 2.2.2 rejected the file: " + error.data());
  m_->opt.disableflags |= mjDSBL_CONSTRAINT | mjDSBL_PASSIVE;
  d_.reset(mj_makeData(m_.get()));
  full_M_.assign(static_cast<std::size_t>(nv_) * nv_, 0.0);

  const int free_joint = mj_name2id(m_.get(), mjOBJ_JOINT, kFloatingJointName);
  AAKD_DEMAND(free_joint >= 0 && m_->jnt_type[free_joint] == mjJNT_FREE, "MuJoCo lost the floating joint");
  base_qpos_ = m_->jnt_qposadr[free_joint];
  base_dof_ = m_->jnt_dofadr[free_joint];
  base_body_ = m_->jnt_bodyid[free_joint];
  AAKD_DEMAND(base_body_ == body_id(model.body_names[0]), "MuJoCo's free joint is not on the base link");
  if (m_->nv != model.nv || m_->nq != model.nq) {
    throw InputError(where(urdf.string()) + "MuJoCo has nq=" + std::to_string(m_->nq) + " nv=" +
                     std::to_string(m_->nv) + ", expected nq=" + std::to_string(model.nq) +
                     " nv=" + std::to_string(model.nv));
  }
  for (int j = 0; j < model.n_joints; ++j) {
    const int id = mj_name2id(m_.get(), mjOBJ_JOINT, model.joint_names[j].c_str());
    if (id < 0 || m_->jnt_type[id] != mjJNT_HINGE) {
      throw InputError(where(urdf.string()) + "joint '" + model.joint_names[j] + "': expected a MuJoCo hinge");
    }
    joint_qpos_.push_back(m_->jnt_qposadr[id]);
    joint_dof_.push_back(m_->jnt_dofadr[id]);
  }
}

int MujocoModel::body_id(const std::string& link) const {
  const int id = mj_name2id(m_.get(), mjOBJ_BODY, link.c_str());
  if (id < 0) throw InputError("MuJoCo model: no body named '" + link + "'");
  return id;
}

void MujocoModel::set_configuration(const VecXd& q) {
  for (int k = 0; k < 7; ++k) d_->qpos[base_qpos_ + k] = q[k];
  for (int j = 0; j < n_joints_; ++j) d_->qpos[joint_qpos_[j]] = q[Model::q_index(j)];
}

void MujocoModel::set_state(const VecXd& q, const VecXd& v) {
  set_configuration(q);
  Eigen::Map<VecXd>(d_->qvel, nv_) = velocity_map(q) * v;
}

VecXd MujocoModel::configuration() const {
  VecXd q(7 + n_joints_);
  for (int k = 0; k < 7; ++k) q[k] = d_->qpos[base_qpos_ + k];
  for (int j = 0; j < n_joints_; ++j) q[Model::q_index(j)] = d_->qpos[joint_qpos_[j]];
  return q;
}

VecXd MujocoModel::velocity() const {
  const VecXd q = configuration();
  const Mat3d R_WB = base_rotation<double>(q);
  VecXd v(nv_);
  const Eigen::Map<const Vec3d> pdot_W(d_->qvel + base_dof_);
  const Eigen::Map<const Vec3d> w_B(d_->qvel + base_dof_ + 3);
  v.head<3>() = w_B;
  v.segment<3>(3) = R_WB.transpose() * pdot_W;
  for (int j = 0; j < n_joints_; ++j) v[Model::v_index(j)] = d_->qvel[joint_dof_[j]];
  return v;
}

MatXd MujocoModel::velocity_map(const VecXd& q) const {
  MatXd T = MatXd::Zero(nv_, nv_);
  T.block<3, 3>(base_dof_, 3) = base_rotation<double>(q);          // ṗ_W = R_WB v_B
  T.block<3, 3>(base_dof_ + 3, 0) = Mat3d::Identity();             // ω_B is shared
  for (int j = 0; j < n_joints_; ++j) T(joint_dof_[j], Model::v_index(j)) = 1;
  return T;
}

void MujocoModel::set_acceleration(const VecXd& a) {
  const VecXd q = configuration();
  const VecXd v = velocity();
  VecXd qacc = velocity_map(q) * a;
  qacc.segment<3>(base_dof_) += base_rotation<double>(q) * v.head<3>().cross(v.segment<3>(3));
  Eigen::Map<VecXd>(d_->qacc, nv_) = qacc;
}

MatXd MujocoModel::mass_matrix(const VecXd& q) {
  set_state(q, VecXd::Zero(nv_));
  mj_forward(m_.get(), d_.get());
  RowMajorMatXd M_mj(nv_, nv_);
  mj_fullM(m_.get(), M_mj.data(), d_->qM);
  const MatXd T = velocity_map(q);
  return T.transpose() * M_mj * T;
}

VecXd MujocoModel::bias_forces(const VecXd& q, const VecXd& v) {
  set_state(q, v);
  mj_forward(m_.get(), d_.get());
  RowMajorMatXd M_mj(nv_, nv_);
  mj_fullM(m_.get(), M_mj.data(), d_->qM);
  VecXd c = VecXd::Zero(nv_);
  c.segment<3>(base_dof_) = base_rotation<double>(q) * v.head<3>().cross(v.segment<3>(3));
  return velocity_map(q).transpose() * (Eigen::Map<const VecXd>(d_->qfrc_bias, nv_) + M_mj * c);
}

VecXd MujocoModel::inverse_dynamics(const VecXd& q, const VecXd& v, const VecXd& a) {
  set_state(q, v);
  set_acceleration(a);
  mj_inverse(m_.get(), d_.get());
  return velocity_map(q).transpose() * Eigen::Map<const VecXd>(d_->qfrc_inverse, nv_);
}

VecXd MujocoModel::forward_dynamics(const VecXd& q, const VecXd& v, const VecXd& tau) {
  set_state(q, v);
  const MatXd T = velocity_map(q);
  Eigen::Map<VecXd>(d_->qfrc_applied, nv_) = T.transpose().partialPivLu().solve(tau);
  mj_forward(m_.get(), d_.get());
  VecXd qacc = Eigen::Map<const VecXd>(d_->qacc, nv_);
  qacc.segment<3>(base_dof_) -= base_rotation<double>(q) * v.head<3>().cross(v.segment<3>(3));
  Eigen::Map<VecXd>(d_->qfrc_applied, nv_).setZero();
  return T.partialPivLu().solve(qacc);
}

Vec3d MujocoModel::center_of_mass(const VecXd& q) {
  set_state(q, VecXd::Zero(nv_));
  mj_forward(m_.get(), d_.get());
  return Eigen::Map<const Vec3d>(d_->subtree_com + 3 * base_body_);
}

Mat3X<double> MujocoModel::com_jacobian(const VecXd& q) {
  set_state(q, VecXd::Zero(nv_));
  mj_kinematics(m_.get(), d_.get());
  mj_comPos(m_.get(), d_.get());
  RowMajorMatXd jacp(3, nv_);
  mj_jacSubtreeCom(m_.get(), d_.get(), jacp.data(), base_body_);
  return jacp * velocity_map(q);
}

Vec6d MujocoModel::centroidal_momentum(const VecXd& q, const VecXd& v) {
  set_state(q, v);
  mj_forward(m_.get(), d_.get());
  mj_subtreeVel(m_.get(), d_.get());
  Vec6d h;
  h.head<3>() = Eigen::Map<const Vec3d>(d_->subtree_angmom + 3 * base_body_);
  h.tail<3>() = m_->body_subtreemass[base_body_] * Eigen::Map<const Vec3d>(d_->subtree_linvel + 3 * base_body_);
  return h;
}

Vec3d MujocoModel::link_position(const VecXd& q, const std::string& link) {
  const int body = body_id(link);
  set_state(q, VecXd::Zero(nv_));
  mj_kinematics(m_.get(), d_.get());
  return Eigen::Map<const Vec3d>(d_->xpos + 3 * body);
}

Mat6X<double> MujocoModel::link_jacobian(const VecXd& q, const std::string& link) {
  const int body = body_id(link);
  set_state(q, VecXd::Zero(nv_));
  mj_kinematics(m_.get(), d_.get());
  mj_comPos(m_.get(), d_.get());  // mj_jac reads cdof and subtree_com
  RowMajorMatXd jacp(3, nv_), jacr(3, nv_);
  mj_jac(m_.get(), d_.get(), jacp.data(), jacr.data(), d_->xpos + 3 * body, body);
  Mat6X<double> J_mj(6, nv_);
  J_mj << jacr, jacp;
  return J_mj * velocity_map(q);
}

void MujocoModel::centroidal_momentum_matrix(Mat6X<double>& A_G) {
  mj_kinematics(m_.get(), d_.get());
  mj_comPos(m_.get(), d_.get());
  mj_crb(m_.get(), d_.get());
  mj_fullM(m_.get(), full_M_.data(), d_->qM);
  const Eigen::Map<const RowMajorMatXd> M(full_M_.data(), nv_, nv_);
  const auto L_rows = M.middleRows<3>(base_dof_);       // linear momentum, world
  const auto K_rows = M.middleRows<3>(base_dof_ + 3);   // angular momentum about the base origin, base coordinates
  const Eigen::Map<const Mat3d> R_BW(d_->xmat + 9 * base_body_);  // row-major xmat read column-major: R_WBᵀ
  const Eigen::Map<const Vec3d> p_WB(d_->xpos + 3 * base_body_);
  const Eigen::Map<const Vec3d> com(d_->subtree_com + 3 * base_body_);
  const Mat3d offset = skew<double>(Vec3d(com - p_WB));
  auto mujoco_column = [&](int col, int mj_col) {
    A_G.block<3, 1>(3, col) = L_rows.col(mj_col);
    A_G.block<3, 1>(0, col) = R_BW.transpose() * K_rows.col(mj_col) - offset * L_rows.col(mj_col);
  };
  // Our base columns: ω_B is MuJoCo's angular dofs; v_B maps through ṗ_W = R_WB v_B.
  for (int k = 0; k < 3; ++k) mujoco_column(k, base_dof_ + 3 + k);
  Eigen::Matrix<double, 6, 3> A_pdot;
  for (int k = 0; k < 3; ++k) {
    mujoco_column(3 + k, base_dof_ + k);
    A_pdot.col(k) = A_G.col(3 + k);
  }
  A_G.middleCols<3>(3) = A_pdot * R_BW.transpose();
  for (int j = 0; j < n_joints_; ++j) mujoco_column(Model::v_index(j), joint_dof_[j]);
}

void MujocoModel::step_rk4(double dt_s, int steps) {
  m_->opt.timestep = dt_s;
  m_->opt.integrator = mjINT_RK4;
  for (int k = 0; k < steps; ++k) mj_step(m_.get(), d_.get());
}

}  // namespace aakd::testing
