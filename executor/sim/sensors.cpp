#include "executor/sim/sensors.hpp"

#include <algorithm>
#include <cmath>

#include "executor/sim/simulator.hpp"

namespace aakd {

namespace {

int latency_steps(const SensorNoise& n, double dt) { return static_cast<int>(std::lround(n.latency_s / dt)); }

/// q ⊗ exp(δθ) for a quaternion stored (w, x, y, z) and a small body-frame rotation vector δθ.
Eigen::Vector4d perturb_quaternion(const Eigen::Vector4d& quat, const Vec3d& dtheta) {
  const Eigen::Quaterniond q(quat[0], quat[1], quat[2], quat[3]);
  const double angle = dtheta.norm();
  const Eigen::Quaterniond dq =
      angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, dtheta / angle)) : Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond r = (q * dq).normalized();
  return Eigen::Vector4d(r.w(), r.x(), r.y(), r.z());
}

}  // namespace

SensorModel::SensorModel(const Model& model, const SensorSettings& settings, double time_step_s, unsigned seed)
    : model_(model), settings_(settings), foot_contacts_(model.foot_contacts()), rng_(seed) {
  lat_encoder_q_ = latency_steps(settings.encoder_position, time_step_s);
  lat_encoder_qd_ = latency_steps(settings.encoder_velocity, time_step_s);
  lat_orientation_ = latency_steps(settings.imu_orientation, time_step_s);
  lat_gyro_ = latency_steps(settings.imu_gyro, time_step_s);
  lat_accel_ = latency_steps(settings.imu_accel, time_step_s);
  lat_contact_ = latency_steps(settings.contact_switch, time_step_s);
  const int longest = std::max({lat_encoder_q_, lat_encoder_qd_, lat_orientation_, lat_gyro_, lat_accel_, lat_contact_});
  history_.resize(longest + 1);
  for (Truth& t : history_) {
    t.q_joint = VecXd::Zero(model.n_joints);
    t.qd_joint = VecXd::Zero(model.n_joints);
    t.foot_contact.assign(foot_contacts_.size(), false);
  }
}

void SensorModel::record(const Simulator& sim) {
  Truth& t = history_[recorded_ % static_cast<long long>(history_.size())];
  const VecXd& q = sim.q();
  const VecXd& v = sim.v();
  const int n = model_.n_joints;
  t.time_s = sim.time();
  t.q_joint = q.tail(n);
  t.qd_joint = v.tail(n);
  t.imu.quat_WB = q.segment<4>(3);
  const Vec3d omega_B = v.head<3>();
  t.imu.omega_B = omega_B;
  // Classical acceleration of the base origin in base coordinates: v̇_B + ω × v_B; minus gravity, in B.
  const Vec3d vdot_B = sim.report().vdot.segment<3>(3);
  const Mat3d R_WB = base_rotation<double>(q);
  t.imu.accel_B = vdot_B + omega_B.cross(Vec3d(v.segment<3>(3))) - R_WB.transpose() * model_.gravity;
  for (std::size_t k = 0; k < foot_contacts_.size(); ++k) {
    t.foot_contact[k] = sim.report().contact_normal_force_N[foot_contacts_[k]] > settings_.contact_force_threshold_N;
  }
  t.bus_voltage_V = sim.bus_voltage();
  ++recorded_;
}

const SensorModel::Truth& SensorModel::delayed(int latency) const {
  AAKD_DEMAND(recorded_ > 0, "SensorModel::read before any record");
  // Before `latency` steps have passed, the oldest recording stands in (the sensor's first sample).
  const long long index = std::max(0LL, recorded_ - 1 - latency);
  return history_[index % static_cast<long long>(history_.size())];
}

double SensorModel::noise(const SensorNoise& n) { return n.noise_std > 0 ? n.noise_std * unit_normal_(rng_) : 0.0; }

void SensorModel::read(SensorReadings& out) {
  const int n = model_.n_joints;
  const Truth& now = delayed(0);
  out.time_s = now.time_s;
  out.bus_voltage_V = now.bus_voltage_V;
  const Truth& enc_q = delayed(lat_encoder_q_);
  const Truth& enc_qd = delayed(lat_encoder_qd_);
  out.q_joint.resize(n);
  out.qd_joint.resize(n);
  for (int j = 0; j < n; ++j) {
    out.q_joint[j] = enc_q.q_joint[j] + settings_.encoder_position.bias + noise(settings_.encoder_position);
    out.qd_joint[j] = enc_qd.qd_joint[j] + settings_.encoder_velocity.bias + noise(settings_.encoder_velocity);
  }
  const SensorNoise& on = settings_.imu_orientation;
  const Vec3d dtheta = Vec3d(on.bias, 0, 0) + Vec3d(noise(on), noise(on), noise(on));
  out.imu.quat_WB = perturb_quaternion(delayed(lat_orientation_).imu.quat_WB, dtheta);
  const SensorNoise& gn = settings_.imu_gyro;
  const SensorNoise& an = settings_.imu_accel;
  const Vec3d& omega = delayed(lat_gyro_).imu.omega_B;
  const Vec3d& accel = delayed(lat_accel_).imu.accel_B;
  for (int i = 0; i < 3; ++i) {
    out.imu.omega_B[i] = omega[i] + gn.bias + noise(gn);
    out.imu.accel_B[i] = accel[i] + an.bias + noise(an);
  }
  out.foot_contact = delayed(lat_contact_).foot_contact;
}

}  // namespace aakd
