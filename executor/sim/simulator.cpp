#include "executor/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "models/error.hpp"

namespace aakd {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
/// Largest speed (rad/s) at which a stop pushes a joint back out of its limit.
constexpr double kMaxStopCorrectionSpeed_radps = 2.0;
/// The envelope the motors follow: the gearbox's torque, friction applied separately as a constraint row.
constexpr EnvelopeOptions kEnvelopeOptions{.friction = false};
/// Base dofs: their rows of Y = L⁻ᵀJᵀ are dense (every row moves the floating base).
constexpr int kBaseDofs = TreeCholesky::kBase;

/// Target normal velocity of a contact or stop row with signed gap `gap` (> 0: apart, < 0: penetrating).
/// Apart: the gap may close within the step but not more (speculative contact, no tunnelling at any speed).
/// Penetrating beyond the slop: a separating bias removes `rate` of the excess per step, capped at `max_speed`.
double gap_target_velocity(double gap, double dt, double slop, double rate, double max_speed) {
  if (gap >= 0) return -gap / dt;
  const double excess = -gap - slop;
  return excess > 0 ? std::min(rate * excess / dt, max_speed) : 0.0;
}

}  // namespace

Simulator::Simulator(const Model& model, const ActuatorSet& actuators, SimConfig config)
    : model_(model),
      config_(std::move(config)),
      actuators_(actuators, kEnvelopeOptions),
      data_(model),
      com_data_(model),
      factor_(tree_cholesky(model)) {
  AAKD_DEMAND(config_.time_step_s > 0, "time step must be > 0");
  const int n = model_.n_joints;
  coulomb_Nm_ = VecXd::Zero(n);
  viscous_Nms_ = VecXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    const std::string& name = model_.joint_names[j];
    const auto it = std::find_if(actuators.joints.begin(), actuators.joints.end(),
                                 [&](const JointActuator& a) { return a.joint == name; });
    if (it == actuators.joints.end()) {
      throw InputError(actuators.source.string() + ": no actuator for joint '" + name + "' of robot " + model_.name);
    }
    const size_t index = actuators_.index_of(name);
    actuator_index_.push_back(index);
    // Module-output friction seen through the belt: torque × belt, speed ÷ belt.
    const double belt = actuators_.belt_ratio(index);
    const FrictionParams& f = actuators_.module(index).friction;
    coulomb_Nm_[j] = belt * f.coulomb_Nm;
    viscous_Nms_[j] = belt * belt * f.viscous_Nms;
  }
  for (int c = 0; c < static_cast<int>(model_.contacts.size()); ++c) {
    if (model_.contacts[c].role == ContactRole::Foot || config_.contact.collision_points) contact_points_.push_back(c);
  }
  const int nc = static_cast<int>(model_.contacts.size());
  memo_lo_.resize(n);
  memo_hi_.resize(n);
  // A row's column of Y lives on its leaf's path to the base: the base, the joint ancestors' runs, the leaf; runs
  // that touch are merged (a chain numbered in order is one segment with the base).
  dof_support_.resize(model_.nv);
  for (int k = 0; k < model_.nv; ++k) {
    std::vector<ConstraintProblem::Segment>& support = dof_support_[k];
    support.push_back({0, kBaseDofs});
    const auto append = [&](int first, int end) {
      if (support.back().end == first) {
        support.back().end = end;
      } else {
        support.push_back({first, end});
      }
    };
    if (k < kBaseDofs) continue;
    for (const TreeCholesky::Run& run : factor_.joint_ancestors(k)) append(run.first, run.end);
    append(k, k + 1);
  }
  tau_ = VecXd::Zero(model_.nv);
  v_free_ = VecXd::Zero(model_.nv);
  v_next_ = VecXd::Zero(model_.nv);
  dv_ = VecXd::Zero(model_.nv);
  J_point_ = Mat3X<double>::Zero(3, model_.nv);
  warm_contact_.assign(nc, Vec3d::Zero());
  warm_friction_ = VecXd::Zero(n);
  warm_lower_ = VecXd::Zero(n);
  warm_upper_ = VecXd::Zero(n);
  qd_actuator_.assign(actuators_.size(), 0.0);
  tau_actuator_order_.assign(actuators_.size(), 0.0);
  report_.tau_request = report_.tau_min = report_.tau_max = report_.tau_motor = VecXd::Zero(n);
  report_.tau_friction = report_.tau_actuator = report_.tau_stop = VecXd::Zero(n);
  report_.vdot = VecXd::Zero(model_.nv);
  report_.contact_p_W.assign(nc, Vec3d::Zero());
  report_.contact_f_W.assign(nc, Vec3d::Zero());
  report_.contact_normal_force_N.assign(nc, 0.0);
  report_.contact_distance_m.assign(nc, kInfinity);
  reset(neutral_configuration(model_), VecXd::Zero(model_.nv));
}

void Simulator::reset(const VecXd& q, const VecXd& v, double time_s) {
  AAKD_DEMAND(q.size() == model_.nq && v.size() == model_.nv, "reset: state has the wrong dimension");
  q_ = q;
  normalize_configuration(model_, q_);
  v_ = v;
  time_ = time_s;
  bus_voltage_ = actuators_.battery().open_circuit_voltage_V;
  report_.bus_voltage_V = bus_voltage_;
  for (Vec3d& w : warm_contact_) w.setZero();
  warm_friction_.setZero();
  warm_lower_.setZero();
  warm_upper_.setZero();
}

double Simulator::MotorTorqueMemo::operator()(const MotorParams& motor, double current) {
  if (current != i_q) {
    i_q = current;
    torque_Nm = motor_torque(motor, current, 0);
  }
  return torque_Nm;
}

// module_torque_limits without field weakening or friction (kEnvelopeOptions), seen through the belt, with the motor
// torque memoised: the same arithmetic on the same numbers, so the same bounds to the bit (tests/sim compares them).
TorqueInterval Simulator::envelope(int j, double qd) {
  const size_t a = actuator_index_[j];
  const MotorModule& module = actuators_.module(a);
  const double belt = actuators_.belt_ratio(a);
  const double omega_out = qd * belt;
  const CurrentInterval iq = admissible_q_current(module.motor, 0, omega_out * module.gearbox.ratio, bus_voltage_,
                                                  kEnvelopeOptions.voltage_model);
  TorqueInterval out;
  out.controllable = !iq.empty();
  double lo = 0, hi = 0;
  if (out.controllable) {
    const GearboxParams& g = module.gearbox;
    lo = gearbox_output_torque(memo_lo_[j](module.motor, iq.lo), omega_out, g.ratio, g.efficiency);
    hi = gearbox_output_torque(memo_hi_[j](module.motor, iq.hi), omega_out, g.ratio, g.efficiency);
  }
  const double limit = module.gearbox.max_torque_Nm;
  out.min = std::clamp(lo, -limit, limit) * belt;
  out.max = std::clamp(hi, -limit, limit) * belt;
  return out;
}

void Simulator::apply_actuators(std::span<const JointCommand> commands) {
  const int n = model_.n_joints;
  AAKD_DEMAND(static_cast<int>(commands.size()) == n, "step: expected one command per joint");
  const ActuatorSettings& settings = config_.actuators;
  tau_.setZero();
  for (int j = 0; j < n; ++j) {
    const double q = q_[Model::q_index(j)];
    const double qd = v_[Model::v_index(j)];
    const double request = driver_torque(commands[j], q, qd);
    double lo = -kInfinity, hi = kInfinity;
    if (settings.torque_speed_limits) {
      const TorqueInterval limits = envelope(j, qd);
      lo = limits.min;
      hi = limits.max;
    }
    const double motor = std::clamp(request, lo, hi);
    const double viscous = settings.joint_friction ? -viscous_Nms_[j] * qd : 0.0;
    report_.tau_request[j] = request;
    report_.tau_min[j] = lo;
    report_.tau_max[j] = hi;
    report_.tau_motor[j] = motor;
    report_.tau_friction[j] = viscous;  // the Coulomb part is added from the solver's impulse
    tau_[Model::v_index(j)] = motor + viscous;
  }
}

void Simulator::build_constraints() {
  const double dt = config_.time_step_s;
  const ContactSettings& cs = config_.contact;
  const ActuatorSettings& as = config_.actuators;
  const int n = model_.n_joints;
  const double gravity_step = model_.gravity.norm() * dt * dt;  // how far gravity alone moves a point in a step

  // Contacts: every checked point whose gap could close within this step.
  row_contact_.clear();
  row_frame_.clear();
  report_.max_penetration_m = 0;
  for (int c : contact_points_) {
    const ContactPoint& point = model_.contacts[c];
    const Vec3d p_W = point_position(data_, point.body, point.p_B);
    const TerrainDistance d = config_.terrain.signed_distance(p_W);
    report_.contact_p_W[c] = p_W;
    report_.contact_distance_m[c] = d.distance;
    report_.contact_f_W[c].setZero();
    report_.contact_normal_force_N[c] = 0;
    report_.max_penetration_m = std::max(report_.max_penetration_m, -d.distance);
    const double approach = -d.normal_W.dot(point_velocity(data_, point.body, point.p_B));
    if (d.distance > cs.activation_margin_m + dt * std::max(0.0, approach) + gravity_step) {
      warm_contact_[c].setZero();
      continue;
    }
    Mat3d frame;
    Vec3d t1, t2;
    tangent_basis(d.normal_W, t1, t2);
    frame << d.normal_W, t1, t2;
    row_contact_.push_back(c);
    row_frame_.push_back(frame);
  }
  // Joint rows: stops near a limit, Coulomb friction on every joint.
  row_joint_.clear();
  for (int j = 0; j < n && as.position_limits; ++j) {
    const double q = q_[Model::q_index(j)];
    const double qd = v_[Model::v_index(j)];
    const JointLimits& limit = model_.limits[j];
    if (q - limit.lower < as.stop_margin_rad + dt * std::max(0.0, -qd)) {
      row_joint_.emplace_back(j, JointRow::LowerStop);
    } else {
      warm_lower_[j] = 0;
    }
    if (limit.upper - q < as.stop_margin_rad + dt * std::max(0.0, qd)) {
      row_joint_.emplace_back(j, JointRow::UpperStop);
    } else {
      warm_upper_[j] = 0;
    }
  }
  for (int j = 0; j < n && as.joint_friction; ++j) {
    if (coulomb_Nm_[j] > 0) row_joint_.emplace_back(j, JointRow::Friction);
  }

  const int nc = static_cast<int>(row_contact_.size());
  const int ns = static_cast<int>(row_joint_.size());
  const int nv = model_.nv;
  problem_.resize(nc, ns, nv);
  const int m = problem_.rows();
  if (target_.size() != m) {
    target_.resize(m);
    lambda_.resize(m);
    row_leaf_.resize(m);
    problem_.support.resize(m);
  }
  MatXd& Jt = problem_.Y;  // Jᵀ for now, column by column
  for (int k = 0; k < nc; ++k) {
    const int c = row_contact_[k];
    const ContactPoint& point = model_.contacts[c];
    point_jacobian(model_, data_, point.body, point.p_B, J_point_);
    const int leaf = point.body > 0 ? Model::v_index(point.body - 1) : kBaseDofs - 1;
    for (int r = 3 * k; r < 3 * k + 3; ++r) {
      row_leaf_[r] = leaf;
      problem_.support[r] = dof_support_[leaf];
    }
    // Rows n, t1, t2 of frameᵀ J, on the rows' support only (the solver reads nothing else).
    for (const ConstraintProblem::Segment& seg : dof_support_[leaf]) {
      for (int i = seg.first; i < seg.end; ++i) {
        Jt.block<1, 3>(i, 3 * k) = J_point_.col(i).transpose() * row_frame_[k];
      }
    }
    const double gap = report_.contact_distance_m[c];
    double target = gap_target_velocity(gap, dt, cs.slop_m, cs.correction_rate, cs.max_correction_speed_mps);
    if (cs.restitution > 0 && gap <= 0) {
      const double approach = -row_frame_[k].col(0).dot(point_velocity(data_, point.body, point.p_B));
      if (approach > cs.restitution_threshold_mps) target = std::max(target, cs.restitution * approach);
    }
    target_.segment<3>(3 * k) << target, 0, 0;
    problem_.mu[k] = config_.terrain.friction;
    lambda_.segment<3>(3 * k) = warm_contact_[c];
  }
  for (int s = 0; s < ns; ++s) {
    const auto [j, kind] = row_joint_[s];
    const int r = 3 * nc + s;
    const int dof = Model::v_index(j);
    const double sign = kind == JointRow::UpperStop ? -1.0 : 1.0;
    row_leaf_[r] = dof;
    problem_.support[r] = dof_support_[dof];
    for (const ConstraintProblem::Segment& seg : dof_support_[dof]) {
      Jt.col(r).segment(seg.first, seg.end - seg.first).setZero();
    }
    Jt(dof, r) = sign;
    const double q = q_[Model::q_index(j)];
    const JointLimits& limit = model_.limits[j];
    switch (kind) {
      case JointRow::Friction:
        target_[r] = 0;
        problem_.lo[s] = -coulomb_Nm_[j] * dt;
        problem_.hi[s] = coulomb_Nm_[j] * dt;
        lambda_[r] = warm_friction_[j];
        break;
      case JointRow::LowerStop:
        target_[r] = gap_target_velocity(q - limit.lower, dt, 0, cs.correction_rate, kMaxStopCorrectionSpeed_radps);
        problem_.lo[s] = 0;
        problem_.hi[s] = kInfinity;
        lambda_[r] = warm_lower_[j];
        break;
      case JointRow::UpperStop:
        target_[r] = gap_target_velocity(limit.upper - q, dt, 0, cs.correction_rate, kMaxStopCorrectionSpeed_radps);
        problem_.lo[s] = 0;
        problem_.hi[s] = kInfinity;
        lambda_[r] = warm_upper_[j];
        break;
    }
  }
  report_.active_contacts = nc;
  report_.constraint_rows = m;
}

void Simulator::factor_delassus() {
  MatXd& Y = problem_.Y;
  // b = J v_free − target, then Y = L⁻ᵀJᵀ column by column: a column lives on its leaf's path (the contact's body's
  // joint and its ancestors, or a joint row's ±e_leaf) and the base, and L⁻ᵀ keeps it there.
  const int m = problem_.rows();
  const int nc3 = 3 * problem_.n_contacts;
  for (int r = 0; r < m; ++r) problem_.b[r] = segment_dot(&Y(0, r), v_free_.data(), problem_.support[r]) - target_[r];
  // A contact's three rows share their leaf: one walk over the path for the three.
  for (int r = 0; r < nc3; r += 3) solve_Lt_path3(factor_, &Y(0, r), static_cast<int>(Y.rows()), row_leaf_[r]);
  for (int r = nc3; r < m; ++r) solve_Lt_path(factor_, &Y(0, r), row_leaf_[r]);
}

void Simulator::step(std::span<const JointCommand> commands) {
  const double dt = config_.time_step_s;
  apply_actuators(commands);

  // Dynamics: M, C v + g and the kinematics at (q, v) in one pass; M = LᵀL; v_free = v + dt M⁻¹(τ − C v − g).
  crba_and_nonlinear_effects(model_, data_, q_, v_);
  AAKD_DEMAND(factorize(factor_, data_.M), "mass matrix is not positive definite");
  // In place, so that the step allocates nothing while the number of constraint rows stays the same.
  tau_ -= data_.nle;
  if (!com_force_W_.isZero()) {  // generalized force J_comᵀ f
    centroidal_momentum_matrix(model_, com_data_, q_);
    tau_.noalias() += com_data_.J_com.transpose() * com_force_W_;
  }
  solve_Lt(factor_, tau_.data());
  solve_L(factor_, tau_.data());
  v_free_ = v_ + dt * tau_;

  build_constraints();
  const int m = problem_.rows();
  v_next_ = v_free_;
  if (m > 0) {
    factor_delassus();
    report_.solver = solve_pgs(problem_, PgsSettings{config_.contact.max_iterations, config_.contact.tolerance_Ns},
                               lambda_, pgs_);
    // M⁻¹Jᵀλ = L⁻¹(Yλ).
    dv_ = pgs_.y_lambda;
    solve_L(factor_, dv_.data());
    v_next_ += dv_;
  } else {
    report_.solver = PgsResult{0, 0, true};
  }

  // Forces for the report, warm starts for the next step.
  const int nc = problem_.n_contacts;
  for (int k = 0; k < nc; ++k) {
    const int c = row_contact_[k];
    const Vec3d impulse = lambda_.segment<3>(3 * k);
    warm_contact_[c] = impulse;
    report_.contact_f_W[c] = row_frame_[k] * impulse / dt;
    report_.contact_normal_force_N[c] = impulse[0] / dt;
  }
  report_.tau_stop.setZero();
  for (int s = 0; s < problem_.n_scalar; ++s) {
    const auto [j, kind] = row_joint_[s];
    const double impulse = lambda_[3 * nc + s];
    switch (kind) {
      case JointRow::Friction:
        warm_friction_[j] = impulse;
        report_.tau_friction[j] += impulse / dt;
        break;
      case JointRow::LowerStop:
        warm_lower_[j] = impulse;
        report_.tau_stop[j] += impulse / dt;
        break;
      case JointRow::UpperStop:
        warm_upper_[j] = impulse;
        report_.tau_stop[j] -= impulse / dt;
        break;
    }
  }
  report_.tau_actuator = report_.tau_motor + report_.tau_friction;
  report_.vdot = (v_next_ - v_) / dt;
  report_.bus_voltage_V = bus_voltage_;

  q_ = integrate<double>(model_, q_, v_next_ * dt);
  normalize_configuration(model_, q_);
  v_ = v_next_;
  time_ += dt;
  update_battery();
}

void Simulator::update_battery() {
  for (int j = 0; j < model_.n_joints; ++j) {
    qd_actuator_[actuator_index_[j]] = v_[Model::v_index(j)];
    tau_actuator_order_[actuator_index_[j]] = report_.tau_motor[j];
  }
  const ActuatorSettings& as = config_.actuators;
  report_.bus_power_W = bus_power(qd_actuator_, tau_actuator_order_, as.motor_efficiency, as.regen);
  const BusVoltage bus = aakd::bus_voltage(actuators_.battery(), report_.bus_power_W);
  report_.bus_state = bus.state;
  bus_voltage_ = as.battery_droop ? bus.voltage_V : actuators_.battery().open_circuit_voltage_V;
}

double Simulator::kinetic_energy() {
  crba(model_, data_, q_);
  return 0.5 * v_.dot(data_.M * v_);
}

}  // namespace aakd
