#include "executor/landing/wbic.hpp"

#include <limits>
#include <string>

#include "models/error.hpp"

namespace aakd {

namespace {

constexpr int kMaxTasks = 4;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

}  // namespace

Vec3d orientation_error_W(const Mat3d& R_WB_des, const Mat3d& R_WB) {
  return so3_log<double>(R_WB_des * R_WB.transpose());
}

void Wbic::QpWorkspace::resize(int variables, int inequalities) {
  H.resize(variables, variables);
  g.resize(variables);
  A_eq.resize(kFloatingBase, variables);
  b_eq.resize(kFloatingBase);
  C.resize(inequalities, variables);
  l.resize(inequalities);
  u.resize(inequalities);
}

Wbic::Wbic(const Model& model, WbicSettings settings)
    : model_(model),
      settings_(settings),
      data_(model),
      llt_(model.nv),
      M_inv_(model.nv, model.nv),
      N_(model.nv, model.nv),
      N_next_(model.nv, model.nv),
      N_step_(model.nv, model.nv),
      I_nv_(MatXd::Identity(model.nv, model.nv)),
      dq_(model.nv),
      qd_cmd_(model.nv),
      qdd_(model.nv),
      tau_(model.nv),
      qp_(kFloatingBase + 3 * static_cast<int>(model.foot_contacts().size()), kFloatingBase,
          kFrictionRowsPerContact * static_cast<int>(model.foot_contacts().size()) + model.n_joints),
      max_contacts_(static_cast<int>(model.foot_contacts().size())) {
  // A projection's S is as large as its task or the contacts' stacked rows (the posture task: one row per joint).
  const int largest_projection = std::max(3 * max_contacts_, model.n_joints);
  if (largest_projection > kMaxProjectionRows) {
    throw InputError("WBIC: a task or contact set of " + std::to_string(largest_projection) + " rows, at most " +
                     std::to_string(kMaxProjectionRows) + " (kMaxProjectionRows)");
  }
  if (model.nv > kMaxVelocities) {
    throw InputError("WBIC: a model of " + std::to_string(model.nv) + " velocity coordinates, at most " +
                     std::to_string(kMaxVelocities) + " (kMaxVelocities)");
  }
  out_.tau_ff.resize(model.n_joints);
  out_.q_joint_cmd.resize(model.n_joints);
  out_.qd_joint_cmd.resize(model.n_joints);
  out_.qdd_cmd.resize(model.nv);
  out_.qdd.resize(model.nv);
  out_.f_W.resize(3, max_contacts_);
  tasks_.resize(kMaxTasks);
  projections_.resize(2 * (1 + kMaxTasks));  // the contacts and every task, kinematic and acceleration stage
  J_point_.resize(3, model.nv);
  torque_rows_.reserve(static_cast<std::size_t>(model.n_joints));
  tau_uncorrected_.resize(model.n_joints);
}

void Wbic::pinv_psd(Projection& p) {
  p.eig.compute(p.S);
  const auto& lambda = p.eig.eigenvalues();
  const auto& V = p.eig.eigenvectors();
  const double largest = lambda.size() > 0 ? lambda.maxCoeff() : 0.0;
  const double threshold = settings_.pinv_relative_threshold * std::max(largest, 1e-300);
  // S⁺ = V diag(1/λ_i, or 0 below the threshold) Vᵀ.
  p.V_scaled = V;
  for (int i = 0; i < lambda.size(); ++i) p.V_scaled.col(i) *= lambda[i] > threshold ? 1.0 / lambda[i] : 0.0;
  p.S_pinv.noalias() = p.V_scaled * V.transpose();
}

void Wbic::descend_null_space(const Projection& p) {
  N_step_ = I_nv_;
  N_step_.noalias() -= p.Jbar * p.Jpre;
  N_next_.noalias() = N_ * N_step_;
  N_.swap(N_next_);
}

void Wbic::build_tasks(const VecXd& q, const VecXd& v, const WbicCommand& cmd) {
  const int nv = model_.nv, n = model_.n_joints;
  const WbicGains& k = settings_.gains;
  task_count_ = 0;
  auto next = [&](int m) -> Task& {
    Task& t = tasks_[task_count_++];
    t.J.setZero(m, nv);
    t.Jdot_v.setZero(m);
    t.error.setZero(m);
    t.xd_des.setZero(m);
    t.xdd_cmd.setZero(m);
    t.in_position_stage = true;
    return t;
  };
  const Mat3d R_WB = base_rotation<double>(q);

  if (cmd.track_orientation) {
    Task& t = next(3);
    t.J.leftCols<3>() = R_WB;  // ω_W = R_WB ω_B; J̇v = R_WB [ω_B]× ω_B = 0
    t.error = orientation_error_W(cmd.R_WB_des, R_WB);
    t.xd_des = cmd.omega_W_des;
    const Vec3d omega_W = R_WB * v.head<3>();
    t.xdd_cmd = cmd.omegadot_W_des + k.kp_orientation * t.error + k.kd_orientation * (cmd.omega_W_des - omega_W);
  }
  const Mat3d I_CM = data_.I_G.topLeftCorner<3, 3>();
  if (cmd.track_com) {
    Task& t = next(3);
    t.J = data_.J_com;
    t.Jdot_v = data_.dA_G_v.tail<3>() / model_.total_mass();
    t.error = cmd.com_W_des - data_.com;
    t.xd_des = cmd.comdot_W_des;
    const Vec3d comdot_W = data_.J_com * v;
    t.xdd_cmd = cmd.comddot_W_des + k.kp_com * t.error + k.kd_com * (cmd.comdot_W_des - comdot_W);
  }
  if (cmd.track_centroidal) {
    Task& t = next(3);
    const Eigen::LLT<Mat3d> I_llt(I_CM);
    t.J = data_.A_G.topRows<3>();
    I_llt.solveInPlace(t.J);
    t.Jdot_v = I_llt.solve(data_.dA_G_v.head<3>());
    t.xd_des = cmd.centroidal_omega_W_des;
    const Vec3d omega_average_W = t.J * v;
    t.xdd_cmd = cmd.centroidal_omegadot_W_des + k.kd_centroidal * (cmd.centroidal_omega_W_des - omega_average_W);
    t.in_position_stage = false;
  }
  if (cmd.track_posture) {
    Task& t = next(n);
    t.J.rightCols(n).setIdentity();
    t.error = cmd.q_joint_des - q.tail(n);
    if (cmd.qd_joint_des.size() == n) t.xd_des = cmd.qd_joint_des;
    t.xdd_cmd = k.kp_posture * t.error + k.kd_posture * (t.xd_des - v.tail(n));
    if (cmd.qdd_joint_des.size() == n) t.xdd_cmd += cmd.qdd_joint_des;
  }
}

void Wbic::kinematic_stage(const VecXd& q, const VecXd& v) {
  (void)v;
  const int nv = model_.nv, n = model_.n_joints;
  // Contact null space N_c = I − J_c⁺ J_c, with J_c⁺ = J_cᵀ (J_c J_cᵀ)⁺.
  N_ = I_nv_;
  if (J_c_.rows() > 0) {
    Projection& c = next_projection();
    c.S.noalias() = J_c_ * J_c_.transpose();
    pinv_psd(c);
    c.Jbar.noalias() = J_c_.transpose() * c.S_pinv;
    N_.noalias() -= c.Jbar * J_c_;
  }
  dq_.setZero(nv);
  qd_cmd_.setZero(nv);
  for (int i = 0; i < task_count_; ++i) {
    const Task& t = tasks_[i];
    Projection& p = next_projection();
    p.Jpre.noalias() = t.J * N_;
    p.S.noalias() = p.Jpre * p.Jpre.transpose();
    pinv_psd(p);
    p.Jbar.noalias() = p.Jpre.transpose() * p.S_pinv;  // Jpre⁺
    if (t.in_position_stage) {
      p.rhs = t.error;
      p.rhs.noalias() -= t.J * dq_;
      dq_.noalias() += p.Jbar * p.rhs;
    }
    p.rhs = t.xd_des;
    p.rhs.noalias() -= t.J * qd_cmd_;
    qd_cmd_.noalias() += p.Jbar * p.rhs;
    if (i + 1 == task_count_) break;  // no task below the last one needs its null space
    descend_null_space(p);
  }
  out_.q_joint_cmd = q.tail(n) + dq_.tail(n);
  out_.qd_joint_cmd = qd_cmd_.tail(n);
}

void Wbic::acceleration_stage(const VecXd& v) {
  (void)v;
  const int nv = model_.nv;
  // Contact "task zero": q̈ = J̄_c (−J̇_c v), N = I − J̄_c J_c.
  qdd_.setZero(nv);
  N_ = I_nv_;
  if (J_c_.rows() > 0) {
    Projection& c = next_projection();
    c.MinvJt.noalias() = M_inv_ * J_c_.transpose();  // M⁻¹Jᵀ once: both S and J̄ use it
    c.S.noalias() = J_c_ * c.MinvJt;
    pinv_psd(c);
    c.Jbar.noalias() = c.MinvJt * c.S_pinv;
    qdd_.noalias() -= c.Jbar * Jc_dot_v_;
    N_.noalias() -= c.Jbar * J_c_;
  }
  for (int i = 0; i < task_count_; ++i) {
    const Task& t = tasks_[i];
    Projection& p = next_projection();
    p.Jpre.noalias() = t.J * N_;
    p.MinvJt.noalias() = M_inv_ * p.Jpre.transpose();
    p.S.noalias() = p.Jpre * p.MinvJt;
    pinv_psd(p);
    p.Jbar.noalias() = p.MinvJt * p.S_pinv;
    p.rhs = t.xdd_cmd - t.Jdot_v;
    p.rhs.noalias() -= t.J * qdd_;
    qdd_.noalias() += p.Jbar * p.rhs;
    if (i + 1 == task_count_) break;
    descend_null_space(p);
  }
  out_.qdd_cmd = qdd_;
}

void Wbic::solve_qp(const WbicCommand& cmd) {
  const int nc = static_cast<int>(cmd.contacts.size()), n = model_.n_joints;
  // Joints a contact force acts on (non-zero column of J_c): only their torques can the QP's δ_f move.
  torque_rows_.clear();
  const bool bounded = nc > 0 && cmd.tau_min.size() == n && cmd.tau_max.size() == n;
  for (int j = 0; bounded && j < n; ++j) {
    if (J_c_.col(kFloatingBase + j).cwiseAbs().maxCoeff() > 0) torque_rows_.push_back(j);
  }
  out_.torque_bounded = !torque_rows_.empty() && solve_qp_rows(cmd, true);
  if (!out_.torque_bounded) solve_qp_rows(cmd, false);
}

bool Wbic::solve_qp_rows(const WbicCommand& cmd, bool with_torque_rows) {
  const int nc = static_cast<int>(cmd.contacts.size());
  const int m_tau = with_torque_rows ? static_cast<int>(torque_rows_.size()) : 0;
  const int nz = kFloatingBase + 3 * nc, m_in = kFrictionRowsPerContact * nc + m_tau;
  QpWorkspace& p = qp_problem_;
  p.resize(nz, m_in);
  p.H.setZero();
  p.H.diagonal().head<kFloatingBase>().setConstant(settings_.weight_floating_base);
  p.H.diagonal().tail(3 * nc).setConstant(settings_.weight_reaction_force);
  p.g.setZero();
  // Floating-base rows: M_fb,fb δ_fb − (J_cᵀ)_fb δ_f = −(M q̈_cmd + h − J_cᵀ f_des)_fb.
  RowsVector& f_des = f_des_;
  f_des.resize(3 * nc);
  for (int c = 0; c < nc; ++c) f_des.segment<3>(3 * c) = cmd.f_des_W.col(c);
  Vec6d residual = data_.M.topRows<kFloatingBase>() * out_.qdd_cmd + data_.nle.head<kFloatingBase>();
  p.A_eq.leftCols<kFloatingBase>() = data_.M.topLeftCorner<kFloatingBase, kFloatingBase>();
  if (nc > 0) {
    residual.noalias() -= J_c_.leftCols<kFloatingBase>().transpose() * f_des;
    p.A_eq.rightCols(3 * nc) = -J_c_.leftCols<kFloatingBase>().transpose();
  }
  p.b_eq = -residual;
  const double mu = settings_.friction_coefficient;
  p.C.setZero();
  for (int c = 0; c < nc; ++c) {
    const int r = kFrictionRowsPerContact * c, z = kFloatingBase + 3 * c;
    const Vec3d f = cmd.f_des_W.col(c);
    // Rows on f = f_des + δ: f_z ∈ [0, f_max]; f_x − μ f_z ≤ 0; f_x + μ f_z ≥ 0; the same in y.
    p.C(r, z + 2) = 1;
    p.l[r] = -f.z();
    p.u[r] = settings_.max_normal_force_N - f.z();
    for (int axis = 0; axis < 2; ++axis) {
      const int minus = r + 1 + 2 * axis, plus = minus + 1;
      p.C(minus, z + axis) = 1;
      p.C(minus, z + 2) = -mu;
      p.l[minus] = -kInfinity;
      p.u[minus] = -(f[axis] - mu * f.z());
      p.C(plus, z + axis) = 1;
      p.C(plus, z + 2) = mu;
      p.l[plus] = -(f[axis] + mu * f.z());
      p.u[plus] = kInfinity;
    }
  }
  if (m_tau > 0) {
    // τ_j = τ0_j + M_{j,fb} δ_fb − (J_cᵀ)_j δ_f, with τ0 the torques of the uncorrected command.
    VecXd& tau0 = tau_uncorrected_;
    tau0.noalias() = data_.M.bottomRows(model_.n_joints) * out_.qdd_cmd;
    tau0 += data_.nle.tail(model_.n_joints);
    tau0.noalias() -= J_c_.rightCols(model_.n_joints).transpose() * f_des;
    for (int r = 0; r < m_tau; ++r) {
      const int j = torque_rows_[static_cast<std::size_t>(r)], row = kFrictionRowsPerContact * nc + r;
      p.C.row(row).head<kFloatingBase>() = data_.M.row(kFloatingBase + j).head<kFloatingBase>();
      p.C.row(row).tail(3 * nc) = -J_c_.col(kFloatingBase + j).transpose();
      p.l[row] = cmd.tau_min[j] - tau0[j];
      p.u[row] = cmd.tau_max[j] - tau0[j];
    }
  }
  const DenseQpResult& result = qp_.solve(p.view());
  out_.qp_status = result.status;
  out_.qdd = out_.qdd_cmd;
  out_.f_W = cmd.f_des_W;
  if (!result.solved()) return false;
  const auto z = result.x();
  out_.qdd.head<kFloatingBase>() += z.head<kFloatingBase>();
  for (int c = 0; c < nc; ++c) out_.f_W.col(c) += z.segment<3>(kFloatingBase + 3 * c);
  return true;
}

const WbicOutput& Wbic::compute(const VecXd& q, const VecXd& v, const WbicCommand& cmd) {
  const int nv = model_.nv, n = model_.n_joints;
  const int nc = static_cast<int>(cmd.contacts.size());
  AAKD_DEMAND(q.size() == model_.nq && v.size() == nv, "Wbic::compute: state sizes disagree with the model");
  if (cmd.f_des_W.cols() != nc) {
    throw InputError("WBIC command: f_des_W has " + std::to_string(cmd.f_des_W.cols()) + " columns for " +
                     std::to_string(nc) + " contacts");
  }
  if (cmd.track_posture && cmd.q_joint_des.size() != n) {
    throw InputError("WBIC command: q_joint_des has " + std::to_string(cmd.q_joint_des.size()) +
                     " entries, expected " + std::to_string(n));
  }
  for (int c : cmd.contacts) {
    if (c < 0 || c >= static_cast<int>(model_.contacts.size())) {
      throw InputError("WBIC command: contact index " + std::to_string(c) + " is not a model contact");
    }
  }
  if (nc > max_contacts_) {
    throw InputError("WBIC command: " + std::to_string(nc) + " contacts, at most " + std::to_string(max_contacts_) +
                     " (the model's foot contacts)");
  }

  // Model terms at the estimate.
  crba(model_, data_, q);
  aakd::nonlinear_effects(model_, data_, q, v);
  centroidal_dynamics(model_, data_, q, v);
  forward_kinematics(model_, data_, q, v);
  llt_.compute(data_.M);
  M_inv_ = I_nv_;
  llt_.solveInPlace(M_inv_);
  projection_count_ = 0;

  J_c_.resize(3 * nc, nv);
  Jc_dot_v_.resize(3 * nc);
  for (int i = 0; i < nc; ++i) {
    const ContactPoint& c = model_.contacts[cmd.contacts[i]];
    point_jacobian(model_, data_, c.body, c.p_B, J_point_);
    J_c_.middleRows<3>(3 * i) = J_point_;
    Jc_dot_v_.segment<3>(3 * i) = point_acceleration_bias(data_, c.body, c.p_B);
  }

  build_tasks(q, v, cmd);
  kinematic_stage(q, v);
  acceleration_stage(v);
  solve_qp(cmd);

  // Full inverse dynamics: τ = (M q̈ + h − J_cᵀ f)_joints.
  VecXd& tau = tau_;
  tau = data_.nle;
  tau.noalias() += data_.M * out_.qdd;
  for (int i = 0; i < nc; ++i) tau.noalias() -= J_c_.middleRows<3>(3 * i).transpose() * out_.f_W.col(i);
  out_.tau_ff = tau.tail(n);
  return out_;
}

}  // namespace aakd
