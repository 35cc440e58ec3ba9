#include "validate/torque_validation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "models/actuators.hpp"
#include "models/configuration.hpp"
#include "models/contact_dynamics.hpp"
#include "models/dynamics.hpp"
#include "models/error.hpp"
#include "models/model.hpp"

namespace aakd {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Model contact index of each trajectory contact (check_robot has vetted the names).
std::vector<int> model_contacts(const Model& model, const Trajectory& traj, const std::string& context) {
  std::vector<int> index;
  for (const std::string& name : traj.metadata.contact_names) {
    const int c = model.contact_index(name);
    if (c < 0) throw InputError(context + ": contact '" + name + "' is not a contact of model '" + model.name + "'");
    index.push_back(c);
  }
  return index;
}

/// Fills exact_tau, approx_tau and the consistency diagnostics from inverse dynamics.
void inverse_dynamics_torques(const Model& model, const Trajectory& traj, const std::vector<int>& contacts,
                              TorqueValidation& r) {
  const int N = traj.samples(), n = model.n_joints;
  r.exact_tau.resize(N, n);
  r.approx_tau.resize(N, n);
  r.max_base_residual_force_N = r.max_base_residual_moment_Nm = 0;
  r.max_contact_position_error_m = 0;
  Data<double> data(model);
  VecXd q(model.nq), v(model.nv), a(model.nv), forces(3 * static_cast<Eigen::Index>(contacts.size()));
  for (int k = 0; k < N; ++k) {
    q = traj.q.row(k).transpose();
    v = traj.v.row(k).transpose();
    a = traj.vdot.row(k).transpose();
    forces = traj.contact_f_W.row(k).head(forces.size()).transpose();
    forward_kinematics(model, data, q);
    if (traj.contact_p_W.rows() == N) {
      for (size_t i = 0; i < contacts.size(); ++i) {
        const ContactPoint& cp = model.contacts[contacts[i]];
        const Vec3d p_file = traj.contact_p_W.row(k).segment<3>(3 * i).transpose();
        r.max_contact_position_error_m =
            std::max(r.max_contact_position_error_m, (point_position(data, cp.body, cp.p_B) - p_file).norm());
      }
    }
    const VecXd contact_term = contact_generalized_forces(model, data, contacts, forces);  // Σ J_c,iᵀ f_i
    const VecXd tau = rnea(model, data, q, v, a) - contact_term;
    r.exact_tau.row(k) = tau.tail(n).transpose();
    r.approx_tau.row(k) = -contact_term.tail(n).transpose();
    // Base rows are [moment; force] in base coordinates.
    const Vec6d base = tau.head<6>();
    r.max_base_residual_moment_Nm = std::max(r.max_base_residual_moment_Nm, base.head<3>().norm());
    r.max_base_residual_force_N = std::max(r.max_base_residual_force_N, base.tail<3>().norm());
  }
  if (traj.contact_p_W.rows() != N) r.max_contact_position_error_m = kNaN;
}

/// The plan's torques evaluated again at each interval's midpoint (TorqueValidation::max_discretization_gap_Nm).
void discretization_gap(const Model& model, const Trajectory& traj, const std::vector<int>& contacts,
                        TorqueValidation& r) {
  r.max_discretization_gap_Nm = 0;
  Data<double> data(model);
  for (int k = 1; k < traj.samples(); ++k) {
    const double dt = traj.time[k] - traj.time[k - 1];
    if (!(dt > 0)) continue;
    const VecXd v0 = traj.v.row(k - 1).transpose(), v1 = traj.v.row(k).transpose();
    const VecXd q_mid = integrate<double>(model, VecXd(traj.q.row(k - 1).transpose()), VecXd(0.5 * dt * v1));
    const VecXd tau_mid = inverse_dynamics_with_contacts(model, data, q_mid, VecXd(0.5 * (v0 + v1)),
                                                         VecXd((v1 - v0) / dt), contacts,
                                                         VecXd(traj.contact_f_W.row(k).transpose()));
    int j = 0;
    const double gap = (r.exact_tau.row(k).transpose() - tau_mid.tail(model.n_joints)).cwiseAbs().maxCoeff(&j);
    if (gap > r.max_discretization_gap_Nm) {
      r.max_discretization_gap_Nm = gap;
      r.discretization_gap_sample = k;
      r.discretization_gap_joint = j;
    }
  }
  if (r.max_discretization_gap_Nm > kDiscretizationNote_Nm) {
    const int k = r.discretization_gap_sample;
    r.notes.push_back(fmt::format("the samples do not resolve the motion at t = {:.3f} s: {}'s exact torque differs "
                                  "by {:.1f} N·m at the interval's midpoint; near it the verdict rests on the time "
                                  "discretization",
                                  traj.time[k], model.joint_names[r.discretization_gap_joint],
                                  r.max_discretization_gap_Nm));
  }
}

/// Index of the smallest finite entry (callers ensure there is one).
template <class Vector>
int lowest_finite(const Vector& x) {
  int best = -1;
  for (int k = 0; k < x.size(); ++k) {
    if (std::isfinite(x[k]) && (best < 0 || x[k] < x[best])) best = k;
  }
  AAKD_DEMAND(best >= 0, "lowest_finite: no finite entry");
  return best;
}

template <class Vector>
double max_abs_finite(const Vector& x) {
  double m = 0;
  for (int k = 0; k < x.size(); ++k) {
    if (std::isfinite(x[k])) m = std::max(m, std::abs(x[k]));
  }
  return m;
}

/// Consecutive violating samples of one joint, as intervals.
std::vector<ViolationInterval> violation_intervals(const TorqueValidation& r, int j) {
  std::vector<ViolationInterval> out;
  const int N = static_cast<int>(r.time.size());
  for (int k = 0; k < N; ++k) {
    const double lo = r.tau_min(k, j), hi = r.tau_max(k, j), tau = r.verdict_tau(k, j);
    const double excess = std::max(tau - hi, lo - tau);
    const double bound = tau > hi ? hi : lo;
    if (!(excess > violation_tolerance(r.options, bound))) continue;
    if (out.empty() || out.back().last_sample != k - 1) {
      out.push_back({k, k, r.time[k], r.time[k], excess, k});
    } else {
      ViolationInterval& iv = out.back();
      iv.last_sample = k;
      iv.end_s = r.time[k];
      if (excess > iv.worst_excess_Nm) {
        iv.worst_excess_Nm = excess;
        iv.worst_sample = k;
      }
    }
  }
  return out;
}

}  // namespace

double violation_tolerance(const TorqueValidationOptions& options, double limit_Nm) {
  return std::max(options.tolerance_abs_Nm, options.tolerance_rel * std::abs(limit_Nm));
}

int TorqueValidation::violation_count() const {
  int count = 0;
  for (const JointValidation& j : joints) count += static_cast<int>(j.violations.size());
  return count;
}

const JointValidation& TorqueValidation::worst_joint() const {
  AAKD_DEMAND(!joints.empty(), "worst_joint of a validation without joints");
  return *std::min_element(joints.begin(), joints.end(), [](const JointValidation& a, const JointValidation& b) {
    return a.worst_margin_Nm < b.worst_margin_Nm;
  });
}

TorqueValidation validate_torques(const Model& model, const JointActuatorModel& actuators, const Trajectory& traj,
                                  const TorqueValidationOptions& options, const std::string& context) {
  const int N = traj.samples(), n = model.n_joints;
  const ChannelSet ch = traj.channels();
  const bool is_plan = traj.metadata.kind == TrajectoryKind::Plan;
  if (N == 0) throw InputError(context + ": the trajectory has no samples");
  if (!ch.v) throw InputError(context + ": no joint rates (channel v, columns qd/*): the envelope needs the speed");
  if (!is_plan && !ch.tau) {
    throw InputError(context + ": a log without torques (channel tau, columns tau/*) has nothing to validate");
  }
  if (is_plan && !ch.vdot) {
    throw InputError(context + ": a plan without accelerations (channel vdot, columns qdd/*): the exact torques "
                               "need them");
  }
  if (is_plan && !ch.contact_f_W) {
    throw InputError(context + ": a plan without contact forces (columns contact/*/f_W/*): the exact torques need "
                               "them (write zeros for a flight-only plan)");
  }

  TorqueValidation r;
  r.kind = traj.metadata.kind;
  r.options = options;
  r.time = traj.time;
  const std::vector<int> contacts = model_contacts(model, traj, context);
  if (ch.vdot && ch.contact_f_W) {
    inverse_dynamics_torques(model, traj, contacts, r);
    if (is_plan && N > 1) discretization_gap(model, traj, contacts, r);
    else r.max_discretization_gap_Nm = kNaN;
  } else {
    r.max_discretization_gap_Nm = kNaN;
    r.max_base_residual_force_N = r.max_base_residual_moment_Nm = r.max_contact_position_error_m = kNaN;
    r.notes.push_back(std::string("no inverse-dynamics torques: the log has no ") +
                      (ch.vdot ? "contact forces (contact/*/f_W/*)" : "accelerations (qdd/*)"));
  }
  if (ch.tau) r.file_tau = traj.tau;
  r.verdict_tau = is_plan ? r.exact_tau : r.file_tau;
  r.speed = traj.v.rightCols(n);

  std::vector<size_t> actuator(n);
  for (int j = 0; j < n; ++j) actuator[j] = actuators.index_of(model.joint_names[j]);

  r.tau_min.resize(N, n);
  r.tau_max.resize(N, n);
  r.margin.resize(N, n);
  r.bus_power_W.resize(N);
  r.bus_voltage_V.resize(N);
  r.bus_state.assign(N, BusState::kNominal);
  // bus_power takes the actuator file's joint order.
  std::vector<double> qd_act(actuators.size(), 0.0), tau_act(actuators.size(), 0.0);
  const double v_open = actuators.battery().open_circuit_voltage_V;
  for (int k = 0; k < N; ++k) {
    if (!r.speed.row(k).allFinite() || !r.verdict_tau.row(k).allFinite()) {
      // A log may hold NaN (a sensor that did not answer): such a sample has no bus power, hence no limits.
      r.unjudged_samples.push_back(k);
      r.bus_power_W[k] = r.bus_voltage_V[k] = kNaN;
      r.tau_min.row(k).setConstant(kNaN);
      r.tau_max.row(k).setConstant(kNaN);
      r.margin.row(k).setConstant(kNaN);
      continue;
    }
    for (int j = 0; j < n; ++j) {
      qd_act[actuator[j]] = r.speed(k, j);
      tau_act[actuator[j]] = r.verdict_tau(k, j);
    }
    r.bus_power_W[k] = bus_power(qd_act, tau_act, options.motor_efficiency, options.regen);
    if (options.battery_droop) {
      const BusVoltage bus = bus_voltage(actuators.battery(), r.bus_power_W[k]);
      r.bus_voltage_V[k] = bus.voltage_V;
      r.bus_state[k] = bus.state;
      if (bus.state == BusState::kPowerUnattainable) r.unattainable_power_samples.push_back(k);
    } else {
      r.bus_voltage_V[k] = v_open;
    }
    for (int j = 0; j < n; ++j) {
      const TorqueInterval lim = actuators.torque_limits(actuator[j], r.speed(k, j), r.bus_voltage_V[k]);
      r.tau_min(k, j) = lim.min;
      r.tau_max(k, j) = lim.max;
      // An uncontrollable drive (far past the no-load speed) holds no torque interval: min = max, so any
      // torque other than that one shows as outside.
      r.margin(k, j) = std::min(r.verdict_tau(k, j) - lim.min, lim.max - r.verdict_tau(k, j));
    }
  }
  if (static_cast<int>(r.unjudged_samples.size()) == N) {
    throw InputError(context + ": every sample has a non-finite joint rate or torque: nothing to validate");
  }
  if (!r.unjudged_samples.empty()) {
    r.notes.push_back(std::to_string(r.unjudged_samples.size()) + " samples with a non-finite joint rate or torque "
                      "were not judged (first at t = " + std::to_string(r.time[r.unjudged_samples.front()]) + " s)");
  }
  r.min_voltage_sample = lowest_finite(r.bus_voltage_V);
  r.min_voltage_V = r.bus_voltage_V[r.min_voltage_sample];

  for (int j = 0; j < n; ++j) {
    JointValidation jv;
    jv.joint = model.joint_names[j];
    jv.actuator = actuator[j];
    const int k = lowest_finite(r.margin.col(j));
    jv.worst_margin_Nm = r.margin(k, j);
    jv.worst_sample = k;
    jv.worst_time_s = r.time[k];
    jv.worst_speed_rad_s = r.speed(k, j);
    jv.worst_voltage_V = r.bus_voltage_V[k];
    jv.worst_torque_Nm = r.verdict_tau(k, j);
    const double to_min = r.verdict_tau(k, j) - r.tau_min(k, j), to_max = r.tau_max(k, j) - r.verdict_tau(k, j);
    jv.worst_limit_Nm = to_min < to_max ? r.tau_min(k, j) : r.tau_max(k, j);
    jv.max_abs_torque_Nm = max_abs_finite(r.verdict_tau.col(j));
    jv.max_abs_speed_rad_s = max_abs_finite(r.speed.col(j));
    jv.max_approximation_error_Nm =
        r.exact_tau.rows() == N ? max_abs_finite(r.exact_tau.col(j) - r.approx_tau.col(j)) : kNaN;
    jv.violations = violation_intervals(r, j);
    r.joints.push_back(std::move(jv));
  }
  return r;
}

}  // namespace aakd
