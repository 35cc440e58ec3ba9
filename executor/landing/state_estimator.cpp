#include "executor/landing/state_estimator.hpp"

#include <cmath>

#include "models/error.hpp"

namespace aakd {

StateEstimator::StateEstimator(const Model& model, StateEstimatorSettings settings)
    : model_(model), settings_(settings), points_(model.foot_contacts()), data_(model) {
  const int n_points = static_cast<int>(points_.size()), nx = 6 + 3 * n_points;
  q_ = neutral_configuration(model);
  v_ = VecXd::Zero(model.nv);
  q_local_ = q_;
  v_local_ = v_;
  rel_W_.assign(points_.size(), Vec3d::Zero());
  rel_velocity_W_.assign(points_.size(), Vec3d::Zero());
  measured_.assign(points_.size(), false);
  rejected_ticks_.assign(points_.size(), 0);
  x_ = VecXd::Zero(nx);
  P_ = MatXd::Identity(nx, nx);
  F_ = MatXd::Identity(nx, nx);
  Q_ = MatXd::Zero(nx, nx);
  FP_ = MatXd::Zero(nx, nx);
  P_sym_ = MatXd::Zero(nx, nx);
  // Kinematics of every point, and its no-slip velocity and height when it is in stance.
  const int m_max = (3 + 3 + 1) * n_points;
  H_ = MatXd::Zero(m_max, nx);
  HP_ = MatXd::Zero(m_max, nx);
  Kt_ = MatXd::Zero(m_max, nx);
  S_ = MatXd::Zero(m_max, m_max);
  R_ = MatXd::Zero(m_max, m_max);
  z_ = VecXd::Zero(m_max);
  y_ = VecXd::Zero(m_max);
}

void StateEstimator::leg_kinematics(const SensorReadings& r) {
  const int n = model_.n_joints;
  AAKD_DEMAND(r.q_joint.size() == n && r.qd_joint.size() == n, "StateEstimator: joint readings of the wrong size");
  q_local_.head<3>().setZero();
  q_local_.segment<4>(3) = r.imu.quat_WB.normalized();
  q_local_.tail(n) = r.q_joint;
  v_local_.head<3>() = r.imu.omega_B;
  v_local_.segment<3>(3).setZero();
  v_local_.tail(n) = r.qd_joint;
  forward_kinematics(model_, data_, q_local_, v_local_);
  for (size_t i = 0; i < points_.size(); ++i) {
    const ContactPoint& c = model_.contacts[points_[i]];
    rel_W_[i] = point_position(data_, c.body, c.p_B);
    rel_velocity_W_[i] = point_velocity(data_, c.body, c.p_B);
  }
}

void StateEstimator::reset(const SensorReadings& r, const Vec3d& p_WB_guess, const Vec3d& v_WB_guess) {
  leg_kinematics(r);
  x_.head<3>() = p_WB_guess;
  x_.segment<3>(3) = v_WB_guess;
  P_.setZero();
  P_.diagonal().head<3>().setConstant(std::pow(settings_.initial_position_std_m, 2));
  P_.diagonal().segment<3>(3).setConstant(std::pow(settings_.initial_velocity_std_mps, 2));
  for (size_t i = 0; i < points_.size(); ++i) {
    x_.segment<3>(6 + 3 * i) = p_WB_guess + rel_W_[i];
    // A point starts as uncertain as the base (they move together until a contact pins it).
    P_.block<3, 3>(6 + 3 * i, 6 + 3 * i).diagonal().setConstant(std::pow(settings_.initial_position_std_m, 2));
  }
  rejected_ticks_.assign(points_.size(), 0);
  rejected_total_ = 0;
  write_outputs(r);
}

void StateEstimator::update(const SensorReadings& r, const std::vector<bool>& contact, double dt) {
  const int n_points = static_cast<int>(points_.size());
  AAKD_DEMAND(static_cast<int>(contact.size()) == n_points, "StateEstimator: contact flags of the wrong size");
  leg_kinematics(r);
  const Mat3d R_WB = base_rotation<double>(q_local_);

  // Predict.
  const Vec3d a_W = R_WB * r.imu.accel_B + model_.gravity;
  x_.head<3>() += x_.segment<3>(3) * dt + 0.5 * dt * dt * a_W;
  x_.segment<3>(3) += a_W * dt;
  F_.block<3, 3>(0, 3) = Mat3d::Identity() * dt;
  Q_.setZero();
  Q_.diagonal().head<3>().setConstant(std::pow(settings_.position_noise_m_sqrt_s, 2) * dt);
  Q_.diagonal().segment<3>(3).setConstant(std::pow(settings_.acceleration_noise_mps2_sqrt_s, 2) * dt);
  for (int i = 0; i < n_points; ++i) {
    const double s = contact[i] ? settings_.stance_point_noise_m_sqrt_s : settings_.swing_point_noise_m_sqrt_s;
    Q_.diagonal().segment<3>(6 + 3 * i).setConstant(s * s * dt);
  }
  FP_.noalias() = F_ * P_;
  P_ = Q_;
  P_.noalias() += FP_ * F_.transpose();

  // Measurements: the no-slip rows of the points in contact whose velocity innovation passes the gate.
  const Mat3d R_velocity = Mat3d::Identity() * std::pow(settings_.stance_velocity_noise_mps, 2);
  const Mat3d S_velocity_inverse = (P_.block<3, 3>(3, 3) + R_velocity).inverse();
  int stance = 0;
  for (int i = 0; i < n_points; ++i) {
    measured_[i] = false;
    if (!contact[i]) {
      rejected_ticks_[i] = 0;
      continue;
    }
    const Vec3d y = -rel_velocity_W_[i] - x_.segment<3>(3);
    const bool passes = y.dot(S_velocity_inverse * y) <= settings_.velocity_gate_chi2;
    if (passes || rejected_ticks_[i] >= settings_.max_rejected_ticks) {
      measured_[i] = true;
      rejected_ticks_[i] = 0;
      ++stance;
    } else {
      // The point is moving: free it at once, so that its kinematics row does not drag the base along with it.
      P_.block<3, 3>(6 + 3 * i, 6 + 3 * i).diagonal().array() += std::pow(settings_.swing_point_noise_m_sqrt_s, 2) * dt;
      ++rejected_ticks_[i];
      ++rejected_total_;
    }
  }
  // The measurement's rows vary with the points that pass the gate: they fill the top of buffers sized for all of
  // them, so that the tick allocates nothing.
  const int m = 3 * n_points + 3 * stance + stance;
  auto H = H_.topRows(m);
  auto z = z_.head(m);
  auto R = R_.topLeftCorner(m, m);
  H.setZero();
  R.setZero();
  int row = 0;
  for (int i = 0; i < n_points; ++i) {  // p_i − p = R p_i,B
    H.block<3, 3>(row, 0) = -Mat3d::Identity();
    H.block<3, 3>(row, 6 + 3 * i) = Mat3d::Identity();
    z.segment<3>(row) = rel_W_[i];
    R.diagonal().segment<3>(row).setConstant(std::pow(settings_.kinematics_noise_m, 2));
    row += 3;
  }
  for (int i = 0; i < n_points; ++i) {
    if (!measured_[i]) continue;
    H.block<3, 3>(row, 3) = Mat3d::Identity();  // v = −(point velocity with the base at rest)
    z.segment<3>(row) = -rel_velocity_W_[i];
    R.block<3, 3>(row, row) = R_velocity;
    row += 3;
    H(row, 6 + 3 * i + 2) = 1;  // the point is on the surface under it (piecewise flat: no slope term)
    z[row] = settings_.terrain.height_at(x_[6 + 3 * i], x_[6 + 3 * i + 1]);
    R(row, row) = std::pow(settings_.height_noise_m, 2);
    row += 1;
  }
  auto y = y_.head(m);
  y = z;
  y.noalias() -= H * x_;
  auto HP = HP_.topRows(m);
  HP.noalias() = H * P_;  // (P Hᵀ)ᵀ: P is symmetric
  auto S = S_.topLeftCorner(m, m);
  S = R;
  S.noalias() += HP * H.transpose();
  // K = P Hᵀ S⁻¹, as Kᵀ = S⁻¹ H P, factored in place in S's buffer.
  Eigen::LLT<Eigen::Ref<MatXd>> llt(S);
  auto Kt = Kt_.topRows(m);
  Kt = HP;
  llt.solveInPlace(Kt);
  x_.noalias() += Kt.transpose() * y;
  P_.noalias() -= Kt.transpose() * HP;  // (I − K H) P
  P_sym_ = P_.transpose();
  P_ = 0.5 * (P_ + P_sym_);
  write_outputs(r);
}

void StateEstimator::write_outputs(const SensorReadings& r) {
  const int n = model_.n_joints;
  q_.head<3>() = x_.head<3>();
  q_.segment<4>(3) = q_local_.segment<4>(3);
  q_.tail(n) = r.q_joint;
  const Mat3d R_WB = base_rotation<double>(q_);
  v_.head<3>() = r.imu.omega_B;
  v_.segment<3>(3) = R_WB.transpose() * x_.segment<3>(3);
  v_.tail(n) = r.qd_joint;
}

}  // namespace aakd
