#include "tests/support/front_flip_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "models/configuration.hpp"
#include "models/dynamics.hpp"

namespace aakd::test {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr double kRotationStart_s = 0.42;  ///< the base starts pitching forward during the extension
constexpr double kRotationEnd_s = 1.2;     ///< and finishes the turn after touchdown
constexpr double kLandingAdvance_m = 0.35; ///< the feet land this far ahead of where they took off
constexpr double kDrivetrainEfficiency = 0.9;
constexpr double kFrictionUsed = 0.7;     ///< largest |f_t| / f_n the generator lets the feet push with
constexpr double kFineStep_s = 0.001;      ///< grid the motion is built, smoothed and differentiated on
constexpr int kSmoothingHalfWidth = 20;    ///< fine steps (20 ms) of each of the three box-filter passes
// Posture scale: 0 standing straight, 1 deep crouch; the tuck goes past 1.
constexpr double kCrouch = 1.0, kLiftoffBend = 0.1, kTuck = 1.1, kTouchdownBend = 0.3, kLandingBend = 0.75, kFinalBend = 0.45;

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10 - 15 * s + 6 * s * s);  // quintic: zero velocity and acceleration at both ends
}
double blend(double t, double t0, double t1, double a, double b) {
  return a + (b - a) * smoothstep((t - t0) / (t1 - t0));
}

/// Leg bend over time (every piece starts and ends at rest, so joint rates are continuous).
double leg_bend(double t) {
  if (t < kFlipTakeoff_s) return blend(t, 0.05, kFlipTakeoff_s, 0, kCrouch);
  if (t < kFlipLiftoff_s) return blend(t, kFlipTakeoff_s, kFlipLiftoff_s, kCrouch, kLiftoffBend);
  const double flight_mid = 0.5 * (kFlipLiftoff_s + kFlipTouchdown_s);
  if (t < flight_mid) return blend(t, kFlipLiftoff_s, flight_mid, kLiftoffBend, kTuck);
  if (t < kFlipTouchdown_s) return blend(t, flight_mid, kFlipTouchdown_s, kTuck, kTouchdownBend);
  const double absorbed = kFlipTouchdown_s + 0.15;
  if (t < absorbed) return blend(t, kFlipTouchdown_s, absorbed, kTouchdownBend, kLandingBend);
  return blend(t, absorbed, kFlipEnd_s, kLandingBend, kFinalBend);
}

/// Shoulder pitch (rad, + swings the arm back): back in the crouch, thrown forward and up at takeoff.
double arm_swing(double t) {
  if (t < kFlipTakeoff_s) return blend(t, 0.05, kFlipTakeoff_s, 0, 0.8);
  if (t < kFlipTouchdown_s) return blend(t, kFlipTakeoff_s, kFlipLiftoff_s + 0.1, 0.8, -2.2);
  return blend(t, kFlipTouchdown_s, kFlipEnd_s, -2.2, -0.6);
}

void set_joint(const Model& model, VecXd& q, const std::string& joint, double angle) {
  const int j = model.joint_index(joint);
  if (j < 0) return;
  q[Model::q_index(j)] = std::clamp(angle, model.limits[j].lower, model.limits[j].upper);
}

/// Configuration with the base at the origin: joints and base pitch at time t.
VecXd posture(const Model& model, double t, double pitch_scale) {
  VecXd q = neutral_configuration(model);
  const double pitch = kTwoPi * pitch_scale * smoothstep((t - kRotationStart_s) / (kRotationEnd_s - kRotationStart_s));
  q.segment<4>(3) << std::cos(pitch / 2), 0, std::sin(pitch / 2), 0;  // about +y: a front flip
  const double bend = leg_bend(t);
  for (const char* side : {"left", "right"}) {
    const std::string s = side;
    set_joint(model, q, s + "_hip_pitch", -0.9 * bend);
    set_joint(model, q, s + "_knee", 1.8 * bend);
    set_joint(model, q, s + "_ankle", -0.9 * bend);
    set_joint(model, q, s + "_shoulder_pitch", arm_swing(t));
    set_joint(model, q, s + "_shoulder_abad", 0.15);
    set_joint(model, q, s + "_elbow", -0.4 - 0.4 * bend);
  }
  return q;
}

/// Mean world position of the foot contacts for q.
Vec3d mean_foot_position(const Model& model, Data<double>& data, const VecXd& q, const std::vector<int>& feet) {
  forward_kinematics(model, data, q);
  Vec3d sum = Vec3d::Zero();
  for (int c : feet) sum += point_position(data, model.contacts[c].body, model.contacts[c].p_B);
  return sum / static_cast<double>(feet.size());
}

/// Three passes of a centred box filter (about a Gaussian of σ ≈ 20 ms) over columns [first, first + count).
void smooth_columns(SampleMatrix& m, int first, int count) {
  const int n = static_cast<int>(m.rows());
  for (int pass = 0; pass < 3; ++pass) {
    const SampleMatrix in = m.middleCols(first, count);
    for (int i = 0; i < n; ++i) {
      Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(count);
      for (int d = -kSmoothingHalfWidth; d <= kSmoothingHalfWidth; ++d) sum += in.row(std::clamp(i + d, 0, n - 1));
      m.block(i, first, 1, count) = sum / (2 * kSmoothingHalfWidth + 1);
    }
  }
}

bool in_stance(double t) { return t < kFlipLiftoff_s || t >= kFlipTouchdown_s; }

}  // namespace

Trajectory make_front_flip(const Model& model, const JointActuatorModel& actuators, const FrontFlipOptions& options) {
  TrajectoryMetadata meta = metadata_for(model, options.kind);
  meta.phase_names = {"crouch", "takeoff", "flight", "landing"};
  meta.producer = "tests/support/front_flip_trajectory.cpp (scripted, not solved)";
  meta.created_utc = "2026-01-01T00:00:00Z";
  meta.extra_channels = {{"bus/voltage", "V", "battery bus voltage (battery model, P = sum(qd*tau)/eta)"}};
  if (options.kind == TrajectoryKind::Plan) {
    meta.motion_spec_yaml = "format: aakd-motion/1\nname: front_flip\nrobot: mit_humanoid.urdf\n"
                            "terrain:\n  ground_height: 0.0\n  friction: 0.8\n";
    meta.solver_status = "synthetic test trajectory (no solve)";
  } else {
    meta.notes["end"] = "synthetic execution log";
  }
  const std::vector<int> feet = model.foot_contacts();
  std::vector<std::string> contact_names;
  for (int c : feet) contact_names.push_back(model.contacts[c].name);
  meta.contact_names = contact_names;

  ChannelSet ch;
  ch.v = ch.tau = ch.contact_active = ch.contact_p_W = ch.contact_f_W = ch.com_p_W = ch.com_v_W = ch.h_G = true;
  ch.extra = true;
  const int n = static_cast<int>(std::lround(kFlipEnd_s / options.dt_s)) + 1;
  Trajectory traj = make_trajectory(meta, n, ch);
  Data<double> data(model);
  const double pitch_scale = 1 + options.pitch_error_rad / kTwoPi;

  // Base placement: feet planted in stance (base placed from the foot kinematics), ballistic in flight.
  auto stance_base = [&](double t) {
    const VecXd q = posture(model, t, pitch_scale);
    const Vec3d anchor(t < kFlipLiftoff_s ? 0.0 : kLandingAdvance_m, 0, 0);
    return Vec3d(anchor - mean_foot_position(model, data, q, feet));
  };
  const double h = 1e-4;  // s, step of the liftoff velocity difference
  const Vec3d p_lo = stance_base(kFlipLiftoff_s - h);
  const Vec3d v_lo = (p_lo - stance_base(kFlipLiftoff_s - 2 * h)) / h;
  const Vec3d p_td = stance_base(kFlipTouchdown_s);
  const double flight = kFlipTouchdown_s - kFlipLiftoff_s;
  auto ballistic = [&](double s) { return Vec3d(p_lo + v_lo * s + 0.5 * model.gravity * s * s); };
  const Vec3d miss = p_td - ballistic(flight);  // removed linearly: the flight acceleration stays exactly g

  // The motion on a fine grid, smoothed (the scripted profiles have velocity kinks at liftoff and touchdown that
  // would make impulsive torques), then differentiated, then sampled at dt_s.
  const int n_fine = static_cast<int>(std::lround(kFlipEnd_s / kFineStep_s)) + 1;
  SampleMatrix q_fine(n_fine, model.nq);
  for (int i = 0; i < n_fine; ++i) {
    const double tp = std::clamp(i * kFineStep_s - options.time_lag_s, 0.0, kFlipEnd_s);  // profile time
    VecXd q = posture(model, tp, pitch_scale);
    const double s = tp - kFlipLiftoff_s;
    q.head<3>() = in_stance(tp) ? stance_base(tp) : Vec3d(ballistic(s) + miss * (s / flight));
    q_fine.row(i) = q.transpose();
  }
  smooth_columns(q_fine, 0, 3);                       // base position
  smooth_columns(q_fine, 7, model.n_joints);          // joints (the quaternion profile is smooth already)
  SampleMatrix v_fine(n_fine, model.nv), vdot_fine(n_fine, model.nv);
  std::vector<Vec3d> com_fine(n_fine);
  for (int i = 0; i < n_fine; ++i) {
    const int a = std::max(i - 1, 0), b = std::min(i + 1, n_fine - 1);
    const VecXd qa = q_fine.row(a).transpose(), qb = q_fine.row(b).transpose();
    v_fine.row(i) = (difference(model, qa, qb) / ((b - a) * kFineStep_s)).transpose();
    com_fine[i] = center_of_mass(model, data, VecXd(q_fine.row(i).transpose()));
  }
  for (int i = 0; i < n_fine; ++i) {
    const int a = std::max(i - 1, 0), b = std::min(i + 1, n_fine - 1);
    vdot_fine.row(i) = (v_fine.row(b) - v_fine.row(a)) / ((b - a) * kFineStep_s);
  }

  const double mass = model.total_mass();
  Mat3X<double> J(3, model.nv);
  std::vector<double> qd(actuators.size()), tau_act(actuators.size());
  for (int k = 0; k < n; ++k) {
    const int i = std::min(static_cast<int>(std::lround(k * options.dt_s / kFineStep_s)), n_fine - 1);
    traj.time[k] = k * options.dt_s;
    const double tp = std::clamp(traj.time[k] - options.time_lag_s, 0.0, kFlipEnd_s);
    traj.phase[k] = tp < kFlipTakeoff_s ? 0 : tp < kFlipLiftoff_s ? 1 : tp < kFlipTouchdown_s ? 2 : 3;
    traj.q.row(k) = q_fine.row(i);
    traj.v.row(k) = v_fine.row(i);
    const VecXd q = q_fine.row(i).transpose(), v = v_fine.row(i).transpose(), vdot = vdot_fine.row(i).transpose();
    const bool stance = in_stance(tp);
    const int a = std::max(i - 1, 0), b = std::min(i + 1, n_fine - 1);
    const Vec3d a_com = i > 0 && i < n_fine - 1
                            ? Vec3d((com_fine[b] - 2 * com_fine[i] + com_fine[a]) / (kFineStep_s * kFineStep_s))
                            : Vec3d::Zero();

    // Ground force from the CoM acceleration, shared by the four foot contacts, never pulling.
    Vec3d f_total = stance ? Vec3d(mass * (a_com - model.gravity)) : Vec3d::Zero();
    f_total.z() = std::max(f_total.z(), 0.0);
    const double tangential = f_total.head<2>().norm();  // kept inside the cone, as a plan would
    if (tangential > kFrictionUsed * f_total.z()) f_total.head<2>() *= kFrictionUsed * f_total.z() / tangential;
    const Vec3d f_c = f_total / static_cast<double>(feet.size());

    forward_kinematics(model, data, q);
    VecXd contact_tau = VecXd::Zero(model.nv);
    for (size_t c = 0; c < feet.size(); ++c) {
      const ContactPoint& cp = model.contacts[feet[c]];
      traj.contact_p_W.block<1, 3>(k, 3 * c) = point_position(data, cp.body, cp.p_B).transpose();
      traj.contact_f_W.block<1, 3>(k, 3 * c) = f_c.transpose();
      traj.contact_active(k, c) = stance ? 1 : 0;
      point_jacobian(model, data, cp.body, cp.p_B, J);
      contact_tau += J.transpose() * f_c;
    }
    const VecXd tau = rnea(model, data, q, v, vdot) - contact_tau;
    traj.tau.row(k) = tau.tail(model.n_joints).transpose();

    centroidal_dynamics(model, data, q, v);
    traj.com_p_W.row(k) = data.com.transpose();
    traj.com_v_W.row(k) = (data.J_com * v).transpose();
    traj.h_G.row(k) = data.h_G.transpose();

    for (int j = 0; j < model.n_joints; ++j) {
      const size_t drive = actuators.index_of(model.joint_names[j]);
      qd[drive] = v[Model::v_index(j)];
      tau_act[drive] = tau[Model::v_index(j)];
    }
    traj.extra(k, 0) = actuators.bus_voltage(qd, tau_act, kDrivetrainEfficiency).voltage_V;
  }
  return traj;
}

}  // namespace aakd::test
