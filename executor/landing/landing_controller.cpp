#include "executor/landing/landing_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <utility>

#include "models/error.hpp"
#include "trajectories/interpolation.hpp"

namespace aakd {

namespace {

using Clock = std::chrono::steady_clock;

/// The torque the drivers can command: the gearbox output, friction acting after it (as in the simulator).
constexpr EnvelopeOptions kDriverEnvelope{.friction = false};
/// The request bound of a joint without a rating (URDF effort 0): none.
constexpr double kUnboundedTorque_Nm = std::numeric_limits<double>::infinity();

/// How long after its plan (s) a run records its timings without allocating: the landing and the 2 s of standing
/// a simulation judges, with room for the robot path's standing.
constexpr double kTimingReserve_s = 10;

double elapsed_us(Clock::time_point since) {
  return std::chrono::duration<double, std::micro>(Clock::now() - since).count();
}

std::vector<int> foot_of_points(const Model& model) {
  std::map<std::string, int> ids;
  std::vector<int> out;
  for (int c : model.foot_contacts()) {
    auto [it, inserted] = ids.emplace(model.contacts[c].foot, static_cast<int>(ids.size()));
    out.push_back(it->second);
  }
  return out;
}

/// Plan time at which the takeoff ends: the last sample of its first phase (unused without a plan).
double takeoff_end_of(const Trajectory* plan) {
  if (plan == nullptr) return -1;
  for (int k = 1; k < plan->samples(); ++k) {
    if (plan->phase[k] != plan->phase[0]) return plan->time[k - 1];
  }
  return plan->time[plan->samples() - 1];
}

/// True when some sample of the plan has no active contact (a flight); a plan without contact flags has one.
bool has_flight(const Trajectory* plan) {
  if (plan == nullptr || plan->contact_active.size() == 0) return true;
  for (int k = 0; k < plan->samples(); ++k)
    if ((plan->contact_active.row(k).array() == 0).all()) return true;
  return false;
}

}  // namespace

int plan_force_knot(const Trajectory& plan, double t) {
  const int k = segment_index(plan, t);
  return t > plan.time[k] && k + 1 < plan.samples() ? k + 1 : k;
}

double takeoff_pushoff_start_s(const LandingControllerSettings& settings, double takeoff_end_s) {
  return takeoff_end_s - settings.takeoff_pushoff_lead_s;
}

double takeoff_base_weight(const LandingControllerSettings& settings, double takeoff_end_s, double t) {
  const double start_s = takeoff_pushoff_start_s(settings, takeoff_end_s);
  const double s = settings.takeoff_pushoff_ramp_s > 0
                       ? std::clamp((t - start_s) / settings.takeoff_pushoff_ramp_s, 0.0, 1.0)
                       : (t >= start_s ? 1.0 : 0.0);
  // Geometric: the weight spans three and a half decades, and a linear ramp would stay above 100 for most of it.
  return std::pow(settings.wbic.weight_floating_base, 1 - s) * std::pow(settings.takeoff_pushoff_weight, s);
}

LandingTarget landing_target_of(const Trajectory& plan) {
  AAKD_DEMAND(plan.samples() > 0, "landing_target_of: empty plan");
  LandingTarget target;
  const int n = plan.n_joints();
  const VecXd q = plan.q.row(0).transpose();
  target.joints = q.tail(n);
  const Vec3d rpy = roll_pitch_yaw_of(base_rotation<double>(q));
  target.roll_rad = rpy.x();
  target.pitch_rad = rpy.y();
  return target;
}

LandingController::LandingController(const Model& model, const Trajectory* plan, LandingTarget target,
                                     const Vec3d& p_WB_guess, const Vec3d& v_WB_guess,
                                     LandingControllerSettings settings)
    : model_(model),
      plan_(plan),
      target_(std::move(target)),
      settings_(settings),
      takeoff_end_s_(takeoff_end_of(plan)),
      points_(model.foot_contacts()),
      foot_of_point_(foot_of_points(model)),
      estimator_(model, settings.estimator),
      phases_(foot_of_point_, settings.phases, plan ? ExecutionPhase::Takeoff : ExecutionPhase::Flight,
              plan ? plan->time[0] : 0.0, takeoff_end_s_, has_flight(plan)),
      wbic_(model, settings.wbic),
      mpc_(model.total_mass(), static_cast<int>(model.foot_contacts().size()), settings.mpc),
      data_(model),
      placement_(model, target_.joints, target_.roll_rad, target_.pitch_rad, settings.placement),
      placed_joints_(target_.joints),
      p_guess_(p_WB_guess),
      v_guess_(v_WB_guess) {
  if (target_.joints.size() != model.n_joints) {
    throw InputError("landing target: expected " + std::to_string(model.n_joints) + " joint angles, got " +
                     std::to_string(target_.joints.size()));
  }
  for (int c : points_) {
    int column = -1;
    if (plan) {
      const auto& names = plan->metadata.contact_names;
      const auto it = std::find(names.begin(), names.end(), model.contacts[c].name);
      if (it != names.end()) column = static_cast<int>(it - names.begin());
    }
    plan_contact_of_point_.push_back(column);
  }
  if (plan != nullptr && plan->h_G.size() > 0) {
    sample_at(*plan, takeoff_end_s_, sample_);
    liftoff_k_W_ = sample_.h_G.head<3>();
  }
  // Sized for every foot point and joint up front: the first tick of a phase and the touchdown allocate nothing.
  mpc_input_.contact_p_W.reserve(points_.size());
  mpc_input_.in_contact.assign(points_.size(), false);
  wbic_cmd_.contacts.reserve(points_.size());
  mpc_contacts_.assign(points_.size(), false);
  no_contacts_.assign(points_.size(), false);
  support_.assign(points_.size(), false);
  request_min_.resize(model.n_joints);
  request_max_.resize(model.n_joints);
  placed_before_.resize(model.n_joints);
  placed_rate_.resize(model.n_joints);
  foot_down_.assign(static_cast<size_t>(*std::max_element(foot_of_point_.begin(), foot_of_point_.end()) + 1), false);
}

void LandingController::start(const SensorReadings& readings) {
  estimator_.reset(readings, p_guess_, v_guess_);
  q_ = estimator_.q();
  v_ = estimator_.v();
  // The plan's clock starts with the controller: the simulator starts at the plan's first time, the robot's
  // backend clock has already run through pre-flight and the ramp.
  clock_offset_s_ = (plan_ != nullptr ? plan_->time[0] : 0.0) - readings.time_s;
  last_time_s_ = readings.time_s + clock_offset_s_;
  // Room for the plan and kTimingReserve_s after it, so that recording a tick's timing does not allocate.
  const double plan_s = plan_ != nullptr ? plan_->time[plan_->samples() - 1] - plan_->time[0] : 0.0;
  const auto ticks = static_cast<std::size_t>((plan_s + kTimingReserve_s) / settings_.period_s);
  timings_.wbic_us.reserve(ticks);
  timings_.estimator_us.reserve(ticks);
  timings_.mpc_us.reserve(ticks);  // at most one solve a tick
}

void LandingController::update(const SensorReadings& readings, std::span<JointCommand> commands) {
  AAKD_DEMAND(static_cast<int>(commands.size()) == model_.n_joints, "LandingController: one command per joint");
  const double t = readings.time_s + clock_offset_s_;  // plan time
  const ExecutionPhase before = phases_.phase();
  phases_.update(t, readings.foot_contact, before == ExecutionPhase::Takeoff && pushing_past_liftoff(t));
  const ExecutionPhase phase = phases_.phase();
  if (phase != before) {
    if (phase == ExecutionPhase::Flight) events_.liftoff_s = t;
    if (phase == ExecutionPhase::Landing) events_.touchdown_s = t;
    if (phase == ExecutionPhase::Standing) events_.standing_s = t;
  }

  const auto estimator_start = Clock::now();
  // In flight the feet are leaving or in the air: the plan's takeoff has ended and the legs retract, so a switch
  // still closed (the debounce, the robot lagging the plan) belongs to a moving foot. The IMU alone carries the
  // estimate until touchdown (spin180, seed 35: the last heel, flagged 6 ms into the flight, took the lateral velocity
  // estimate 0.5 m/s off).
  estimator_.update(readings, phase == ExecutionPhase::Flight ? no_contacts_ : phases_.contacts(),
                    std::max(t - last_time_s_, 0.0));
  timings_.estimator_us.push_back(elapsed_us(estimator_start));
  last_time_s_ = t;
  q_ = estimator_.q();
  v_ = estimator_.v();
  if (state_source_) state_source_(q_, v_);

  update_request_bounds(readings);
  switch (phase) {
    case ExecutionPhase::Takeoff: takeoff(t, commands); break;
    case ExecutionPhase::Flight: flight(t, commands); break;
    case ExecutionPhase::Landing:
    case ExecutionPhase::Standing: land(t, commands); break;
  }
  limit_requests(readings, commands);
}

void LandingController::set_actuators(const ActuatorSet& actuators) {
  actuators_.emplace(actuators, kDriverEnvelope);
  actuator_of_joint_.clear();
  for (const std::string& joint : model_.joint_names) actuator_of_joint_.push_back(actuators_->index_of(joint));
}

void LandingController::update_request_bounds(const SensorReadings& readings) {
  const int n = model_.n_joints;
  request_min_.setConstant(n, -kUnboundedTorque_Nm);
  request_max_.setConstant(n, kUnboundedTorque_Nm);
  for (int j = 0; j < n; ++j) {
    const double effort = model_.limits[j].effort;
    if (!(effort > 0)) continue;
    double lo = -effort, hi = effort;
    if (actuators_) {
      const TorqueInterval envelope =
          actuators_->torque_limits(actuator_of_joint_[static_cast<size_t>(j)], readings.qd_joint[j],
                                    readings.bus_voltage_V);
      if (envelope.controllable) {
        lo = std::max(lo, envelope.min);
        hi = std::min(hi, envelope.max);
      }
    }
    // The margin is a fraction of the rated torque, so it does not vanish where the envelope closes at speed.
    const double margin = (1 - settings_.request_fraction) * effort;
    lo += margin;
    hi -= margin;
    if (lo > hi) lo = hi = 0.5 * (lo + hi);
    request_min_[j] = lo;
    request_max_[j] = hi;
  }
}

void LandingController::limit_requests(const SensorReadings& readings, std::span<JointCommand> commands) const {
  for (int j = 0; j < model_.n_joints; ++j) {  // an unrated joint's bounds are infinite: no clamp
    JointCommand& c = commands[static_cast<size_t>(j)];
    const double request = driver_torque(c, readings.q_joint[j], readings.qd_joint[j]);
    c.tau_ff += std::clamp(request, request_min_[j], request_max_[j]) - request;
  }
}

bool LandingController::pushing_past_liftoff(double t) {
  const double k_plan = liftoff_k_W_.norm();
  if (t < takeoff_end_s_ || k_plan < settings_.pushoff_extension_momentum_Nms) return false;
  centroidal_dynamics(model_, data_, q_, v_);
  return data_.h_G.head<3>().dot(liftoff_k_W_ / k_plan) < k_plan - settings_.pushoff_extension_tolerance_Nms;
}

void LandingController::takeoff(double t_clock, std::span<JointCommand> commands) {
  // Past the plan's liftoff (a push-off extension) the references stay the liftoff's.
  const double t = std::min(t_clock, takeoff_end_s_);
  sample_at(*plan_, t, sample_);
  const int n = model_.n_joints;
  const int force_knot = plan_force_knot(*plan_, t);
  const Mat3d R_plan = base_rotation<double>(sample_.q);
  WbicCommand& cmd = wbic_cmd_;
  cmd.contacts.clear();
  auto active = [&](size_t i) {
    const int column = plan_contact_of_point_[i];
    return column < 0 || sample_.contact_active.size() == 0 || sample_.contact_active[column] != 0;
  };
  int stance = 0;
  for (size_t i = 0; i < points_.size(); ++i) stance += active(i) ? 1 : 0;
  cmd.f_des_W.resize(3, stance);
  for (size_t i = 0; i < points_.size(); ++i) {
    if (!active(i)) continue;
    const int column = plan_contact_of_point_[i];
    cmd.f_des_W.col(static_cast<int>(cmd.contacts.size())) =
        column >= 0 && plan_->contact_f_W.size() > 0
            ? Vec3d(plan_->contact_f_W.row(force_knot).segment<3>(3 * column).transpose())
            : Vec3d::Zero();
    cmd.contacts.push_back(points_[i]);
  }
  cmd.track_orientation = true;
  cmd.R_WB_des = R_plan;
  cmd.omega_W_des = sample_.v.size() > 0 ? Vec3d(R_plan * sample_.v.head<3>()) : Vec3d::Zero();
  cmd.omegadot_W_des.setZero();
  cmd.track_com = true;
  cmd.com_W_des = sample_.com_p_W.size() == 3 ? Vec3d(sample_.com_p_W) : center_of_mass(model_, data_, sample_.q);
  cmd.comdot_W_des = sample_.com_v_W.size() == 3 ? Vec3d(sample_.com_v_W) : Vec3d::Zero();
  cmd.comddot_W_des.setZero();
  cmd.track_centroidal = false;
  const bool pushoff = t >= takeoff_pushoff_start_s(settings_, takeoff_end_s_);
  if (pushoff && settings_.takeoff_pushoff_momentum && sample_.h_G.size() == 6 && plan_->hdot_G.size() > 0) {
    centroidal_momentum_matrix(model_, data_, q_);
    const Eigen::LDLT<Mat3d> inertia = data_.I_G.topLeftCorner<3, 3>().ldlt();
    cmd.track_orientation = false;
    cmd.track_centroidal = true;
    cmd.centroidal_omega_W_des = inertia.solve(Vec3d(sample_.h_G.head<3>()));
    cmd.centroidal_omegadot_W_des = inertia.solve(Vec3d(plan_->hdot_G.row(force_knot).head<3>().transpose()));
  }
  cmd.track_posture = true;
  cmd.q_joint_des = sample_.q.tail(n);
  if (sample_.v.size() > 0) {
    cmd.qd_joint_des = sample_.v.tail(n);
  } else {
    cmd.qd_joint_des.setZero(n);
  }
  // The plan's joint accelerations feed the posture task forward (the PD alone lags the push-off). Not the torso's
  // angular or the CoM's acceleration: on the lateral jump's campaign (30 trials) none / q̈ / ω̇ / r̈ / all three
  // gave 67 / 73 / 47 / 20 / 43 %: at liftoff the plan's torso rate jumps within one knot, and following it leaves
  // the robot rotating in flight (touchdown roll and pitch 0.19 and 0.22 rad against 0.06 and 0.02).
  if (sample_.vdot.size() == model_.nv) {
    cmd.qdd_joint_des = sample_.vdot.tail(n);
  } else {
    cmd.qdd_joint_des.resize(0);
  }
  send_wbic(commands);
}

void LandingController::flight(double t_clock, std::span<JointCommand> commands) {
  const int n = model_.n_joints;
  // The plan's flight starts where the run's does: a push-off extension ends the takeoff up to
  // max_pushoff_extension_s after the plan's liftoff, and by the clock the flight's first references would be that
  // far into the plan's flight (a front flip 29 ms late: the hip yaw's reference stepped 0.02 → 0.26 rad in one tick
  // and the joint swung at 18 rad/s).
  const double t = t_clock - flight_clock_delay_s();
  const double plan_end = plan_ != nullptr ? plan_->time[plan_->samples() - 1] : t;
  const bool in_plan = plan_ != nullptr && t <= plan_end;
  if (in_plan) sample_at(*plan_, t, sample_);
  // Legs: the foot placement (foot_placement.hpp), blended in before the plan's end.
  const double w = std::clamp((t - (plan_end - settings_.placement_lead_s)) / settings_.placement_ramp_s, 0.0, 1.0);
  placed_before_ = placed_joints_;
  if (w > 0) {
    centroidal_dynamics(model_, data_, q_, v_);
    placement_.place(q_, data_.h_G.tail<3>() / model_.total_mass(), placed_joints_);
  } else {
    if (in_plan) {
      placed_joints_ = sample_.q.tail(n);  // the placement starts from here
    } else {
      placed_joints_ = target_.joints;
    }
  }
  // The placed legs' rate, so that the PD follows a moving target instead of damping against it (q̇_des = 0 left
  // the hips 0.04–0.07 rad behind the placement at touchdown). Clamped: while the search converges over its first
  // ticks the placement jumps (up to 0.6 rad in a tick).
  const bool rate_known = last_flight_s_ >= 0 && t > last_flight_s_;  // a flight tick before this one
  const double max_rate = settings_.max_placement_rate_radps;
  placed_rate_.setZero(n);
  if (rate_known) {
    placed_rate_ = ((placed_joints_ - placed_before_) / (t - last_flight_s_)).cwiseMax(-max_rate).cwiseMin(max_rate);
  }
  last_flight_s_ = t;
  for (int j = 0; j < n; ++j) {
    JointCommand& c = commands[static_cast<size_t>(j)];
    c.tau_ff = 0;  // in free fall the joints carry no gravity load
    const double nominal = in_plan ? sample_.q[Model::q_index(j)] : target_.joints[j];
    const double nominal_rate = in_plan && sample_.v.size() > 0 ? sample_.v[Model::v_index(j)] : 0.0;
    const double wj = placement_.places(j) ? w : 0.0;
    c.q_des = (1 - wj) * nominal + wj * placed_joints_[j];
    c.qd_des = (1 - wj) * nominal_rate + wj * placed_rate_[j];
    c.kp = settings_.flight_kp;
    c.kd = settings_.flight_kd;
  }
}

double LandingController::flight_clock_delay_s() const {
  return events_.liftoff_s >= 0 ? std::max(events_.liftoff_s - takeoff_end_s_, 0.0) : 0.0;
}

Vec12d LandingController::lumped_state() {
  centroidal_dynamics(model_, data_, q_, v_);
  Vec12d x;
  x.head<3>() = roll_pitch_yaw_of(base_rotation<double>(q_));
  x.segment<3>(3) = data_.com;
  // The lumped body's ω is the robot's average angular velocity I_CM⁻¹ k_G (not the torso's).
  x.segment<3>(6) = data_.I_G.topLeftCorner<3, 3>().ldlt().solve(data_.h_G.head<3>());
  x.segment<3>(9) = data_.h_G.tail<3>() / model_.total_mass();
  return x;
}

void LandingController::update_support() {
  const std::vector<bool>& closed = phases_.contacts();
  for (size_t i = 0; i < closed.size(); ++i) {
    if (closed[i]) foot_down_[static_cast<size_t>(foot_of_point_[i])] = true;
  }
  for (size_t i = 0; i < closed.size(); ++i) support_[i] = foot_down_[static_cast<size_t>(foot_of_point_[i])];
}

void LandingController::solve_mpc(double t) {
  LandingMpcInput& in = mpc_input_;
  in.x0 = lumped_state();
  in.inertia_W = data_.I_G.topLeftCorner<3, 3>();
  forward_kinematics(model_, data_, q_);
  in.contact_p_W.clear();
  for (int c : points_) in.contact_p_W.push_back(point_position(data_, model_.contacts[c].body, model_.contacts[c].p_B));
  in.in_contact = support_;
  double height_sum = 0;
  int in_support = 0;
  for (size_t i = 0; i < support_.size(); ++i) {
    if (!support_[i]) continue;
    height_sum += in.contact_p_W[i].z();
    ++in_support;
  }
  if (in_support > 0) support_height_m_ = height_sum / in_support;
  if (phases_.touchdown_now()) {
    events_.touchdown_com_W = in.x0.segment<3>(3);
    // The yaw where the touchdown's yaw rate comes to rest, not where it was: stopping at the touchdown yaw turned
    // the spin back (ω_z −1 rad/s, 0.3–0.4 rad) once its yaw had stopped, on feet whose friction it had used up.
    const double rest_yaw = in.x0[2] + settings_.reference_yaw_lead_s * in.x0[8];
    const Vec3d landing_rpy(target_.roll_rad, target_.pitch_rad, rest_yaw);
    events_.reference = landing_reference(in.contact_p_W, in.x0[5], landing_rpy, settings_.mpc);
  }
  in.reference = events_.reference;
  // Keep the yaw error in (−π, π] around the reference so a wrap does not command a full turn.
  in.x0[2] = in.reference.rpy.z() + std::remainder(in.x0[2] - in.reference.rpy.z(), 2 * std::numbers::pi);
  in.time_s = t;
  const auto start = Clock::now();
  const MpcQpSolution& sol = mpc_.solve(in);
  timings_.mpc_us.push_back(elapsed_us(start));
  ++events_.mpc_solves;
  if (!sol.solved()) ++events_.mpc_failures;
  last_mpc_s_ = t;
  mpc_contacts_ = in.in_contact;
}

void LandingController::land(double t, std::span<JointCommand> commands) {
  update_support();
  const bool contacts_changed = support_ != mpc_contacts_;
  if (phases_.touchdown_now() || contacts_changed || t - last_mpc_s_ >= settings_.mpc_period_s - 1e-9) solve_mpc(t);
  const int n = model_.n_joints;
  WbicCommand& cmd = wbic_cmd_;
  cmd.contacts.clear();
  cmd.f_des_W.resize(3, static_cast<int>(std::count(support_.begin(), support_.end(), true)));
  for (size_t i = 0; i < points_.size(); ++i) {
    if (!support_[i]) continue;
    cmd.f_des_W.col(static_cast<int>(cmd.contacts.size())) =
        mpc_.has_prediction() ? mpc_.predicted_force(t, static_cast<int>(i)) : Vec3d::Zero();
    cmd.contacts.push_back(points_[i]);
  }

  const Vec12d x = mpc_.has_prediction() ? mpc_.predicted_state(t) : lumped_state();
  cmd.track_orientation = true;
  cmd.R_WB_des = rotation_of_roll_pitch_yaw(x.head<3>());
  cmd.omega_W_des = x.segment<3>(6);
  cmd.omegadot_W_des.setZero();
  cmd.track_com = settings_.landing_middle_task == LandingMiddleTask::CenterOfMass;
  if (cmd.track_com) {
    cmd.com_W_des = x.segment<3>(3);
    cmd.comdot_W_des = x.segment<3>(9);
    cmd.comddot_W_des.setZero();  // the MPC forces' acceleration as feed-forward: forward jump 90 → 80 % (30 trials)
    // The MPC's reference stands height_offset_m above the CoM at touchdown; the posture stands lower (spin: base
    // 4.8 cm over the nominal height, at the criterion's edge). The cap leaves the MPC's prediction and its forces
    // as they are and keeps the CoM task from lifting the robot out of its posture.
    const double max_height_m = support_height_m_ + placement_.standing_com_height();
    if (cmd.com_W_des.z() > max_height_m) {
      cmd.com_W_des.z() = max_height_m;
      cmd.comdot_W_des.z() = std::min(cmd.comdot_W_des.z(), 0.0);
    }
  }
  cmd.track_centroidal = settings_.landing_middle_task == LandingMiddleTask::CentroidalAngularVelocity;
  if (cmd.track_centroidal) {
    const Vec12d x_next = mpc_.has_prediction() ? mpc_.predicted_state(t + settings_.mpc.dt_s) : x;
    cmd.centroidal_omega_W_des = x.segment<3>(6);
    cmd.centroidal_omegadot_W_des = (x_next.segment<3>(6) - x.segment<3>(6)) / settings_.mpc.dt_s;
  }
  cmd.track_posture = true;
  cmd.q_joint_des = target_.joints;
  cmd.qd_joint_des = VecXd::Zero(n);
  cmd.qdd_joint_des.resize(0);
  send_wbic(commands);
}

void LandingController::send_wbic(std::span<JointCommand> commands) {
  const bool in_takeoff = phases_.phase() == ExecutionPhase::Takeoff;
  wbic_.settings().gains = in_takeoff ? settings_.wbic.gains : settings_.landing_gains;
  wbic_.settings().weight_floating_base = in_takeoff ? takeoff_base_weight(settings_, takeoff_end_s_, last_time_s_)
                                                     : settings_.wbic.weight_floating_base;
  // The QP keeps the stance legs' feed-forward inside what the drivers will give (their PD comes on top).
  if (settings_.torque_bounds_in_wbic) {
    wbic_cmd_.tau_min = request_min_;
    wbic_cmd_.tau_max = request_max_;
  } else {
    wbic_cmd_.tau_min.resize(0);
    wbic_cmd_.tau_max.resize(0);
  }
  const auto start = Clock::now();
  const WbicOutput& out = wbic_.compute(q_, v_, wbic_cmd_);
  timings_.wbic_us.push_back(elapsed_us(start));
  if (!out.solved()) ++events_.wbic_failures;
  const WbicGains& g = settings_.wbic.gains;
  for (int j = 0; j < model_.n_joints; ++j) {
    JointCommand& c = commands[static_cast<size_t>(j)];
    // The feed-forward never asks more than the joint's rated torque (URDF effort): near a singular state the
    // inverse dynamics can return thousands of N·m, which only the drivers' limits would otherwise stop.
    const double effort = model_.limits[j].effort;
    c.tau_ff = effort > 0 ? std::clamp(out.tau_ff[j], -effort, effort) : out.tau_ff[j];
    // The kinematic stage's Δq is unbounded near singular task Jacobians: keep the PD target inside the joint range.
    c.q_des = std::clamp(out.q_joint_cmd[j], model_.limits[j].lower, model_.limits[j].upper);
    c.qd_des = out.qd_joint_cmd[j];
    c.kp = g.kp_joint;
    c.kd = g.kd_joint;
  }
}

}  // namespace aakd
