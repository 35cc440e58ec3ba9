#include "problems/kd_problem.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <span>
#include <sstream>
#include <thread>
#include <tuple>

#include "models/contact_dynamics.hpp"
#include "models/dynamics.hpp"
#include "models/error.hpp"
#include "problems/kd_constraints.hpp"

namespace aakd {

namespace {

/// CoM rise from the crouched start to takeoff in the reference (m): the legs extend by about this much.
constexpr double kTakeoffExtension_m = 0.10;
/// Share of the net rotation the reference makes before takeoff, and its cap (rad): a flip leaves the ground only
/// slightly rotated.
constexpr double kTakeoffAngleFraction = 0.1;
constexpr double kMaxTakeoffAngle_rad = 0.5;
/// Damped least-squares iterations that keep the reference's stance feet on their footholds.
constexpr int kStanceIkIterations = 30;
constexpr double kStanceIkDamping = 1e-4;
/// Upper bound on one contact's normal force (N): several body weights, far above what the actuators allow.
constexpr double kMaxNormalForce_N = 2000;
/// Linearised joints of the paper's leg Jacobian approximation, by joint-name suffix.
constexpr std::array<const char*, 3> kLinearisedJointSuffixes = {"hip_yaw", "hip_abad", "ankle"};

/// The torque limit of an envelope at standstill: its row without speed term (a τ ≤ c with a > 0).
double standstill_torque_limit(const LinearEnvelope& envelope) {
  for (const LinearTorqueSpeedRow& row : envelope.rows) {
    if (row.a > 0 && row.b == 0) return row.c / row.a;
  }
  throw InternalError("linear envelope without a torque cap row");
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// Joint angles of a posture map (unknown joint names are errors naming the spec).
VecXd posture_vector(const Model& model, const MotionSpec& spec, const std::map<std::string, double>& posture,
                     const VecXd& fallback, const char* field) {
  VecXd q = fallback;
  for (const auto& [joint, angle] : posture) {
    const int j = model.joint_index(joint);
    if (j < 0) throw InputError(where(spec.file.string()) + field + "." + joint + ": no such joint in " + model.name);
    const JointLimits& lim = model.limits[j];
    if (angle < lim.lower || angle > lim.upper) {
      throw InputError(where(spec.file.string()) + field + "." + joint + ": " + std::to_string(angle) +
                       " rad is outside the joint range [" + std::to_string(lim.lower) + ", " +
                       std::to_string(lim.upper) + "]");
    }
    q[j] = angle;
  }
  return q;
}

/// A configuration with the given orientation and joints, lifted so its lowest foot contact touches the terrain.
VecXd standing_configuration(const Model& model, const Terrain& terrain, const Eigen::Vector2d& xy, const Mat3d& R,
                             const VecXd& joints, const std::vector<int>& contacts) {
  VecXd q = neutral_configuration(model);
  q.head<2>() = xy;
  q.segment<4>(3) = rotation_to_quaternion(R);
  q.tail(model.n_joints) = joints;
  Data<double> data(model);
  forward_kinematics(model, data, q);
  double lift = -kUnbounded;
  for (int c : contacts) {
    const Vec3d p = point_position(data, model.contacts[c].body, model.contacts[c].p_B);
    lift = std::max(lift, terrain.height_at(p.x(), p.y()) - p.z());
  }
  q[2] += lift;
  return q;
}

Vec3d com_of(const Model& model, const VecXd& q) {
  Data<double> data(model);
  return center_of_mass(model, data, q);
}

}  // namespace

KnotPlan make_knot_plan(const Model& model, const MotionSpec& spec) {
  KnotPlan plan;
  plan.dt = spec.knot_dt_s;
  plan.num_knots = spec.num_knots();
  plan.contacts = model.foot_contacts();
  const int K = plan.num_knots, nc = static_cast<int>(plan.contacts.size());
  if (nc == 0) throw InputError(where(spec.robot.string()) + "the robot has no foot contacts (*_toe, *_heel links)");

  // Schedule: knot k > 0 takes the phase of the interval (t_{k−1}, t_k]; knot 0 the first phase.
  std::vector<double> phase_end;
  double t = 0;
  for (const PhaseSpec& p : spec.phases) {
    t += p.duration_s;
    phase_end.push_back(t);
    for (const std::string& c : p.contacts) {
      const int ci = model.contact_index(c);
      if (ci < 0 || model.contacts[ci].role != ContactRole::Foot) {
        throw InputError(where(spec.file.string()) + "phase '" + p.name + "': '" + c +
                         "' is not a foot contact of " + model.name);
      }
    }
  }
  // The selector interpolates "stance phases, then one flight phase until touchdown".
  double stance_duration = 0;
  for (std::size_t i = 0; i + 1 < spec.phases.size(); ++i) {
    if (spec.phases[i].contacts.empty()) {
      throw InputError(where(spec.file.string()) + "phases: only the last phase may be a flight phase (phase '" +
                       spec.phases[i].name + "')");
    }
    stance_duration += spec.phases[i].duration_s;
  }
  const double flight_duration = spec.phases.back().duration_s;
  plan.phase_of_knot.resize(K);
  plan.stance.assign(K, std::vector<char>(nc, 0));
  for (int k = 0; k < K; ++k) {
    const double mid = k == 0 ? 0.0 : (k - 0.5) * plan.dt;
    int phase = 0;
    while (phase + 1 < static_cast<int>(spec.phases.size()) && mid >= phase_end[phase] - 1e-9) ++phase;
    plan.phase_of_knot[k] = phase;
    for (int i = 0; i < nc; ++i) {
      const std::string& name = model.contacts[plan.contacts[i]].name;
      const auto& on = spec.phases[phase].contacts;
      plan.stance[k][i] = std::find(on.begin(), on.end(), name) != on.end();
    }
  }

  // Initial and terminal states.
  const VecXd zero_joints = VecXd::Zero(model.n_joints);
  const VecXd joints0 = posture_vector(model, spec, spec.initial_posture, zero_joints, "initial.posture");
  const VecXd joints1 = posture_vector(model, spec, spec.landing_posture, joints0, "terminal.posture");
  const Mat3d R0 = rotation_about<double>(Vec3d::UnitZ(), spec.initial_base_yaw);
  plan.R_terminal = so3_exp<double>(Vec3d(spec.rotation_axis_W * spec.rotation_angle)) * R0;
  plan.q_initial = standing_configuration(model, spec.terrain, spec.initial_base_xy, R0, joints0, plan.contacts);
  const Vec3d com0 = com_of(model, plan.q_initial);
  const Eigen::Vector2d landing_xy = com0.head<2>() + spec.displacement_xy;
  // Landing: the landing posture and target orientation, feet on the terrain under the landing CoM.
  VecXd q_land = standing_configuration(model, spec.terrain, Eigen::Vector2d::Zero(), plan.R_terminal, joints1,
                                        plan.contacts);
  const Vec3d com_land_offset = com_of(model, q_land) - q_land.head<3>();
  q_land.head<2>() = landing_xy - com_land_offset.head<2>();
  q_land = standing_configuration(model, spec.terrain, q_land.head<2>(), plan.R_terminal, joints1, plan.contacts);
  const Vec3d com1 = com_of(model, q_land);

  // Reference CoM: a cubic from rest to the takeoff state over the stance phases, then a ballistic arc.
  const Vec3d g = model.gravity;
  Vec3d com_to = com0;
  com_to.z() += kTakeoffExtension_m;
  const Vec3d v_to = (com1 - com_to - 0.5 * g * flight_duration * flight_duration) / flight_duration;
  // Reference rotation angle: the feet hold the ground in stance, so the body turns only a little there (quadratic
  // to the takeoff angle) and the rest at a constant rate in flight.
  const double takeoff_angle =
      std::copysign(std::min(kTakeoffAngleFraction * std::abs(spec.rotation_angle), kMaxTakeoffAngle_rad),
                    spec.rotation_angle);
  auto angle_at = [&](double time) {
    if (time <= stance_duration) return takeoff_angle * (time / stance_duration) * (time / stance_duration);
    return takeoff_angle + (spec.rotation_angle - takeoff_angle) * (time - stance_duration) / flight_duration;
  };
  const double total = spec.total_duration();

  Data<double> data(model);
  plan.q_ref.resize(K);
  plan.v_ref.resize(K);
  plan.com_ref.resize(K);
  plan.com_vel_ref.resize(K);
  plan.com_acc_ref.resize(K);
  plan.h_ref.resize(K);
  plan.hdot_ref.resize(K);
  plan.contact_p_ref.assign(K, VecXd::Zero(3 * nc));
  plan.contact_f_ref.assign(K, VecXd::Zero(3 * nc));
  forward_kinematics(model, data, plan.q_initial);
  VecXd contacts0(3 * nc);
  for (int i = 0; i < nc; ++i) {
    const ContactPoint& c = model.contacts[plan.contacts[i]];
    contacts0.segment<3>(3 * i) = point_position(data, c.body, c.p_B);
  }
  for (int k = 0; k < K; ++k) {
    const double tk = std::min(k * plan.dt, total);
    Vec3d c, cd, cdd;
    if (tk <= stance_duration) {
      // Hermite cubic with zero start velocity: c(s) = c0 + (3s² − 2s³)Δ + (s³ − s²) T v_to.
      const double T = stance_duration, s = tk / T;
      const Vec3d delta = com_to - com0;
      c = com0 + (3 * s * s - 2 * s * s * s) * delta + (s * s * s - s * s) * T * v_to;
      cd = (6 * s - 6 * s * s) / T * delta + (3 * s * s - 2 * s) * v_to;
      cdd = (6 - 12 * s) / (T * T) * delta + (6 * s - 2) / T * v_to;
    } else {
      const double tf = tk - stance_duration;
      c = com_to + v_to * tf + 0.5 * g * tf * tf;
      cd = v_to + g * tf;
      cdd = g;
    }
    const double blend = tk / total;
    const VecXd joints = (1 - blend) * joints0 + blend * joints1;
    const Mat3d R = so3_exp<double>(Vec3d(spec.rotation_axis_W * angle_at(tk))) * R0;
    VecXd q = neutral_configuration(model);
    q.segment<4>(3) = rotation_to_quaternion(R);
    q.tail(model.n_joints) = joints;
    q.head<3>() = c - com_of(model, q);  // base placed so that the CoM is on the reference
    if (tk <= stance_duration) {
      // Legs reach the footholds (damped least squares on the joint columns), then the base re-centres the CoM.
      for (int pass = 0; pass < 2; ++pass) {
        for (int it = 0; it < kStanceIkIterations; ++it) {
          forward_kinematics(model, data, q);
          VecXd error(3 * nc);
          MatXd J(3 * nc, model.n_joints);
          for (int i = 0; i < nc; ++i) {
            const ContactPoint& cp = model.contacts[plan.contacts[i]];
            Mat3X<double> Jp;
            point_jacobian(model, data, cp.body, cp.p_B, Jp);
            error.segment<3>(3 * i) =
                plan.stance[k][i] ? Vec3d(contacts0.segment<3>(3 * i) - point_position(data, cp.body, cp.p_B))
                                  : Vec3d::Zero();
            J.middleRows<3>(3 * i) = plan.stance[k][i] ? MatXd(Jp.rightCols(model.n_joints))
                                                       : MatXd::Zero(3, model.n_joints);
          }
          const MatXd JJt = J * J.transpose() + kStanceIkDamping * MatXd::Identity(3 * nc, 3 * nc);
          VecXd joints_new = q.tail(model.n_joints) + J.transpose() * JJt.ldlt().solve(error);
          for (int j = 0; j < model.n_joints; ++j) {
            joints_new[j] = std::clamp(joints_new[j], model.limits[j].lower, model.limits[j].upper);
          }
          q.tail(model.n_joints) = joints_new;
        }
        q.head<3>() += c - com_of(model, q);
      }
    }
    plan.q_ref[k] = q;
    plan.com_ref[k] = c;
    plan.com_vel_ref[k] = cd;
    plan.com_acc_ref[k] = cdd;
    forward_kinematics(model, data, q);
    int in_stance = 0;
    for (int i = 0; i < nc; ++i) in_stance += plan.stance[k][i];
    for (int i = 0; i < nc; ++i) {
      const ContactPoint& cp = model.contacts[plan.contacts[i]];
      plan.contact_p_ref[k].segment<3>(3 * i) =
          plan.stance[k][i] ? Vec3d(contacts0.segment<3>(3 * i)) : point_position(data, cp.body, cp.p_B);
      if (plan.stance[k][i]) {
        plan.contact_f_ref[k].segment<3>(3 * i) = model.total_mass() * (cdd - g) / in_stance;
      }
    }
  }
  plan.q_ref[0] = plan.q_initial;
  plan.com_ref[0] = com0;
  // Velocities of the reference by backward differences (the integration scheme), momenta from them.
  for (int k = 0; k < K; ++k) {
    plan.v_ref[k] = k == 0 ? VecXd(VecXd::Zero(model.nv))
                           : VecXd(difference(model, plan.q_ref[k - 1], plan.q_ref[k]) / plan.dt);
    centroidal_dynamics(model, data, plan.q_ref[k], plan.v_ref[k]);
    plan.h_ref[k] = data.h_G.head<3>();
    plan.hdot_ref[k] = k == 0 ? Vec3d::Zero() : Vec3d((plan.h_ref[k] - plan.h_ref[k - 1]) / plan.dt);
  }
  plan.com_vel_ref[0].setZero();
  return plan;
}

std::vector<LegChain> leg_chains(const Model& model, const KnotPlan& plan) {
  std::vector<LegChain> legs;
  for (std::size_t slot = 0; slot < plan.contacts.size(); ++slot) {
    const ContactPoint& c = model.contacts[plan.contacts[slot]];
    auto it = std::find_if(legs.begin(), legs.end(), [&](const LegChain& l) { return l.foot == c.foot; });
    if (it == legs.end()) {
      LegChain leg;
      leg.foot = c.foot;
      for (int b = c.body; b > 0; b = model.parent[b]) leg.joints.insert(leg.joints.begin(), b - 1);
      for (int j : leg.joints) {
        bool lin = false;
        for (const char* suffix : kLinearisedJointSuffixes) lin = lin || ends_with(model.joint_names[j], suffix);
        leg.linearised.push_back(lin);
      }
      legs.push_back(leg);
      it = legs.end() - 1;
    }
    it->contact_slots.push_back(static_cast<int>(slot));
  }
  return legs;
}

KdProblem::KdProblem(const Model& model, const MotionSpec& spec, const JointActuatorModel* actuators,
                     double bus_voltage_V, const TorqueModelCorrection* correction)
    : model_(model), spec_(spec), plan_(make_knot_plan(model, spec)), legs_(leg_chains(model, plan_)) {
  const int K = plan_.num_knots, nv = model.nv, n = model.n_joints;
  const int nc = static_cast<int>(plan_.contacts.size());
  const KnotPlan& p = plan_;

  // ---- variables, bounds, initial guess (the reference) ----
  VariableSet q("q", K * nv), v("v", K * nv);
  for (int k = 0; k < K; ++k) {
    q.initial.segment(nv * k, nv) << Vec3d::Zero(), p.q_ref[k].head<3>(), p.q_ref[k].tail(n);
    v.initial.segment(nv * k, nv) = p.v_ref[k];
    for (int j = 0; j < n; ++j) {
      q.lower[nv * k + 6 + j] = model.limits[j].lower;
      q.upper[nv * k + 6 + j] = model.limits[j].upper;
      v.lower[nv * k + 6 + j] = -model.limits[j].velocity;
      v.upper[nv * k + 6 + j] = model.limits[j].velocity;
    }
  }
  // Knot 0: standing still at the initial configuration.
  q.lower.head(nv) = q.upper.head(nv) = q.initial.head(nv);
  v.lower.head(nv).setZero();
  v.upper.head(nv).setZero();
  v.initial.head(nv).setZero();
  // Terminal set at touchdown: orientation within tolerance of the target, landing posture within tolerance.
  const int last = K - 1;
  const Vec3d delta_terminal = so3_log<double>(Mat3d(base_rotation<double>(p.q_ref[last]).transpose() * p.R_terminal));
  for (int a = 0; a < 3; ++a) {
    q.lower[nv * last + a] = delta_terminal[a] - spec.orientation_tolerance;
    q.upper[nv * last + a] = delta_terminal[a] + spec.orientation_tolerance;
  }
  const VecXd joints_land = p.q_ref[last].tail(n);
  for (int j = 0; j < n; ++j) {
    const int i = nv * last + 6 + j;
    q.lower[i] = std::max(q.lower[i], joints_land[j] - spec.posture_tolerance);
    q.upper[i] = std::min(q.upper[i], joints_land[j] + spec.posture_tolerance);
  }

  if (spec.sagittal_base) {
    // The base stays in the world x-z plane through its start and turns about y only: the chart's centre does
    // (the terminal rotation is about y), so its roll and yaw coordinates stay 0.
    constexpr int kRoll = 0, kYaw = 2, kLateral = 4;
    for (int k = 0; k < K; ++k) {
      q.lower[nv * k + kRoll] = q.upper[nv * k + kRoll] = 0;
      q.lower[nv * k + kYaw] = q.upper[nv * k + kYaw] = 0;
      q.lower[nv * k + kLateral] = q.upper[nv * k + kLateral] = spec.initial_base_xy.y();
    }
  }

  auto stack3 = [&](const std::string& name, const std::vector<Vec3d>& ref) {
    VariableSet set(name, 3 * K);
    for (int k = 0; k < K; ++k) set.initial.segment<3>(3 * k) = ref[k];
    return set;
  };
  VariableSet com = stack3("com", p.com_ref), com_vel = stack3("com_vel", p.com_vel_ref);
  VariableSet com_acc = stack3("com_acc", p.com_acc_ref), h = stack3("h", p.h_ref), hdot = stack3("hdot", p.hdot_ref);
  com.lower.head<3>() = com.upper.head<3>() = com.initial.head<3>();
  com_vel.lower.head<3>().setZero();
  com_vel.upper.head<3>().setZero();
  com_vel.initial.head<3>().setZero();
  h.lower.head<3>().setZero();
  h.upper.head<3>().setZero();
  h.initial.head<3>().setZero();
  const Eigen::Vector2d landing_xy = p.com_ref[0].head<2>() + spec.displacement_xy;
  for (int a = 0; a < 2; ++a) {
    com.lower[3 * last + a] = landing_xy[a] - spec.displacement_tolerance;
    com.upper[3 * last + a] = landing_xy[a] + spec.displacement_tolerance;
  }

  VariableSet cp("contact_p", 3 * nc * K), cf("contact_f", 3 * nc * K);
  for (int k = 0; k < K; ++k) {
    for (int i = 0; i < nc; ++i) {
      const int o = 3 * (nc * k + i);
      const Vec3d c_ref = p.contact_p_ref[k].segment<3>(3 * i);
      cp.initial.segment<3>(o) = c_ref;
      cf.initial.segment<3>(o) = p.contact_f_ref[k].segment<3>(3 * i);
      const double ground = spec.terrain.height_at(c_ref.x(), c_ref.y());
      if (p.stance[k][i]) {
        cp.lower[o + 2] = cp.upper[o + 2] = ground;  // on the surface
        cf.lower[o + 2] = spec.min_normal_force_N;
        cf.upper[o + 2] = kMaxNormalForce_N;
      } else {
        cp.lower[o + 2] = ground;  // above the terrain (its height under the reference contact point)
        cf.lower.segment<3>(o).setZero();
        cf.upper.segment<3>(o).setZero();
        cf.initial.segment<3>(o).setZero();
      }
    }
  }
  // Knot 0 contacts where they stand; touchdown: every foot contact on the terrain under the landing reference.
  cp.lower.head(3 * nc) = cp.upper.head(3 * nc) = cp.initial.head(3 * nc);
  {
    Data<double> data(model);
    VecXd q_land = p.q_ref[last];
    forward_kinematics(model, data, q_land);
    for (int i = 0; i < nc; ++i) {
      const int o = 3 * (nc * last + i);
      const ContactPoint& c = model.contacts[p.contacts[i]];
      const Vec3d pos = point_position(data, c.body, c.p_B);
      cp.lower[o + 2] = cp.upper[o + 2] = spec.terrain.height_at(pos.x(), pos.y());
    }
  }

  ids_.q = nlp_.add_variables(std::move(q));
  ids_.v = nlp_.add_variables(std::move(v));
  ids_.com = nlp_.add_variables(std::move(com));
  ids_.com_vel = nlp_.add_variables(std::move(com_vel));
  ids_.com_acc = nlp_.add_variables(std::move(com_acc));
  ids_.h = nlp_.add_variables(std::move(h));
  ids_.hdot = nlp_.add_variables(std::move(hdot));
  ids_.contact_p = nlp_.add_variables(std::move(cp));
  ids_.contact_f = nlp_.add_variables(std::move(cf));

  // ---- AAKD: envelopes and torque variables ----
  std::vector<std::vector<LinearEnvelope>> envelopes;
  if (actuators) {
    if (correction != nullptr) {
      AAKD_DEMAND(correction->linearisation.q.size() == static_cast<std::size_t>(K) &&
                      correction->linearisation.v.size() == static_cast<std::size_t>(K) &&
                      correction->bus_voltage_V.size() == static_cast<std::size_t>(K),
                  "TorqueModelCorrection: one entry per knot");
    }
    // One envelope per joint and knot, at the knot's bus voltage (uniform unless corrected); equal voltages share fits.
    std::map<double, std::vector<LinearEnvelope>> fits;
    for (int k = 0; k < K; ++k) {
      const double volts = correction ? correction->bus_voltage_V[static_cast<std::size_t>(k)] : bus_voltage_V;
      auto [it, fresh] = fits.try_emplace(volts);
      if (fresh) {
        for (int j = 0; j < n; ++j) {
          LinearEnvelope e = actuators->linear_envelope(actuators->index_of(model.joint_names[j]), volts);
          // a τ + b q̇ ≤ c bounds τ by (c − b q̇)/a; the fraction s scales that limit: a τ + s b q̇ ≤ s c.
          for (LinearTorqueSpeedRow& row : e.rows) {
            if (row.a == 0) continue;  // a speed row
            row.b *= spec.planning_torque_fraction;
            row.c *= spec.planning_torque_fraction;
          }
          it->second.push_back(std::move(e));
        }
      }
      envelopes.push_back(it->second);
    }
    // Torque variables in units of each joint's limit at standstill (the same in every round: the planning
    // voltage's), so that they and their rows are O(1) like the rest of the NLP.
    torque_scale_.resize(n);
    for (int j = 0; j < n; ++j) {
      torque_scale_[j] = standstill_torque_limit(
          actuators->linear_envelope(actuators->index_of(model.joint_names[j]), bus_voltage_V));
    }
    torque_pairs_ = aakd::torque_pairs(model, plan_, legs_, spec.actuator_inertia, spec.interval_start_torques);
    VariableSet tau("tau", static_cast<int>(torque_pairs_.size()));
    torque_variable_bounds(torque_pairs_, envelopes, torque_scale_, tau);
    ids_.tau = nlp_.add_variables(std::move(tau));
  }

  // ---- constraints and cost ----
  linearisation_ = correction ? correction->linearisation : TorqueLinearisation{plan_.q_ref, plan_.v_ref};
  const KdContext ctx{&model_, &plan_, ids_, &linearisation_};
  nlp_.add_constraint(make_centroidal_dynamics(ctx));
  nlp_.add_constraint(make_kinematic_agreement(ctx));
  nlp_.add_constraint(make_integration(ctx));
  nlp_.add_constraint(make_stationary_contacts(ctx));
  nlp_.add_constraint(make_friction_pyramid(ctx, spec.terrain.friction * spec.friction_margin));
  if (spec.has_touchdown_pivot()) {
    nlp_.add_constraint(make_touchdown_pivot(ctx, spec.rotation_axis_W, spec.touchdown_pivot_Nms[0],
                                             spec.touchdown_pivot_Nms[1]));
  }
  if (spec.touchdown_foot_speed_mps > 0) nlp_.add_constraint(make_touchdown_foot_speed(ctx, spec.touchdown_foot_speed_mps));
  if (spec.foot_pressure_share > 0) nlp_.add_constraint(make_foot_pressure_margin(ctx, legs_, spec.foot_pressure_share));
  if (actuators) {
    nlp_.add_constraint(make_torque_model(ctx, legs_, torque_pairs_, torque_scale_, spec.actuator_inertia));
    nlp_.add_constraint(make_actuator_limits(ctx, torque_pairs_, envelopes, torque_scale_));
  }
  nlp_.add_cost(make_tracking_cost(ctx, spec.weights));
  start_from(nlp_.initial_point());
}

void KdProblem::start_from(const VecXd& x) {
  VecXd start = x;
  if (!torque_pairs_.empty()) {
    // τ̃ at the model's value: the torque model holds at the start, as when the envelope read the model directly.
    const int offset = nlp_.variable_offset(ids_.tau);
    start.segment(offset, ids_.tau.size).setZero();
    for (const auto& c : nlp_.constraints()) {
      if (c->name() != "torque_model") continue;
      VecXd g(c->num_rows());
      c->values(nlp_.view(start.data()), g);
      start.segment(offset, ids_.tau.size) = g;
    }
  }
  nlp_.set_initial_point(start);
}

VecXd KdProblem::configuration(int k, const Eigen::Ref<const VecXd>& x_q) const {
  return chart_configuration<double>(model_, plan_.q_ref[k], VecXd(x_q));
}

VecXd KdProblem::approximate_torques(int k, const VecXd& x_q, const VecXd& forces) const {
  const KdContext ctx{&model_, &plan_, ids_, &linearisation_};
  Data<double> data(model_);
  return leg_torques<double>(ctx, legs_, k, x_q, forces, data);
}

Trajectory KdProblem::to_trajectory(const Eigen::VectorXd& x, const TrajectoryMetadata& metadata_in) const {
  const int K = plan_.num_knots, nv = model_.nv, nc = static_cast<int>(plan_.contacts.size());
  TrajectoryMetadata metadata = metadata_in;
  metadata.contact_names.clear();
  for (int c : plan_.contacts) metadata.contact_names.push_back(model_.contacts[c].name);
  metadata.phase_names.clear();
  for (const PhaseSpec& ph : spec_.phases) metadata.phase_names.push_back(ph.name);
  ChannelSet channels;
  channels.v = channels.vdot = channels.tau = channels.contact_active = channels.contact_p_W = true;
  channels.contact_f_W = channels.com_p_W = channels.com_v_W = channels.h_G = channels.hdot_G = true;
  Trajectory traj = make_trajectory(metadata, K, channels);
  const VariableValues vals = nlp_.view(x.data());
  const double mass = model_.total_mass();
  for (int k = 0; k < K; ++k) {
    const VecXd x_q = vals[ids_.q].segment(nv * k, nv);
    const VecXd forces = vals[ids_.contact_f].segment(3 * nc * k, 3 * nc);
    traj.time[k] = k * plan_.dt;
    traj.phase[k] = plan_.phase_of_knot[k];
    traj.q.row(k) = configuration(k, x_q).transpose();
    traj.v.row(k) = vals[ids_.v].segment(nv * k, nv).transpose();
    traj.tau.row(k) = approximate_torques(k, x_q, forces).transpose();
    for (int i = 0; i < nc; ++i) traj.contact_active(k, i) = plan_.stance[k][i];
    traj.contact_p_W.row(k) = vals[ids_.contact_p].segment(3 * nc * k, 3 * nc).transpose();
    traj.contact_f_W.row(k) = forces.transpose();
    traj.com_p_W.row(k) = vals[ids_.com].segment<3>(3 * k).transpose();
    traj.com_v_W.row(k) = vals[ids_.com_vel].segment<3>(3 * k).transpose();
    traj.h_G.row(k) << vals[ids_.h].segment<3>(3 * k).transpose(), mass * vals[ids_.com_vel].segment<3>(3 * k).transpose();
    traj.hdot_G.row(k) << vals[ids_.hdot].segment<3>(3 * k).transpose(),
        mass * vals[ids_.com_acc].segment<3>(3 * k).transpose();
  }
  // v̇ by the scheme's backward differences (the last sample repeats: a plan ends at touchdown).
  for (int k = 1; k < K; ++k) traj.vdot.row(k) = (traj.v.row(k) - traj.v.row(k - 1)) / plan_.dt;
  if (K > 1) traj.vdot.row(0) = traj.vdot.row(1);
  // tau: the torques the AAKD model predicts (with its inertial part unless the spec turns it off), for KD plans too:
  // at stance knots linearised about the linearisation point, at flight knots exact (make_actuator_limits).
  if (spec_.actuator_inertia && K > 1) {
    const std::vector<ReferenceInertia> inertia = reference_inertia(model_, linearisation_);
    Data<double> data(model_);
    for (int k = 0; k < K; ++k) {
      const bool flight = std::none_of(plan_.stance[k].begin(), plan_.stance[k].end(), [](char c) { return c != 0; });
      if (flight && k > 0) {
        traj.tau.row(k) = flight_torques<double>(model_, plan_.q_ref[k], VecXd(vals[ids_.q].segment(nv * k, nv)),
                                                 VecXd(vals[ids_.v].segment(nv * k, nv)),
                                                 VecXd(vals[ids_.v].segment(nv * (k - 1), nv)), plan_.dt, data)
                              .transpose();
      } else {
        traj.tau.row(k) += inertia[k].torques(traj.vdot.row(k).transpose()).transpose();
      }
    }
  }
  return traj;
}

PlanResult plan_motion(const Model& model, const MotionSpec& spec, const ActuatorSet& actuators,
                       const ProgressCallback& progress) {
  const JointActuatorModel joint_actuators(actuators);
  const double voltage =
      spec.planning_bus_voltage_V > 0 ? spec.planning_bus_voltage_V : actuators.battery.open_circuit_voltage_V;
  const JointActuatorModel* envelope = spec.planner == PlannerKind::AAKD ? &joint_actuators : nullptr;
  const int threads = spec.solver.threads > 0 ? spec.solver.threads
                                              : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  auto problem = std::make_unique<KdProblem>(model, spec, envelope, voltage);
  problem->nlp().set_threads(threads);
  IpoptOptions options;
  options.hessian = spec.solver.exact_hessian ? HessianMode::kExact : HessianMode::kLimitedMemory;
  options.max_iterations = spec.solver.max_iterations;
  options.tolerance = spec.solver.tolerance;
  options.constraint_violation_tolerance = spec.solver.constraint_tolerance;
  options.max_wall_time_s = spec.solver.max_wall_time_s;
  constexpr double kStallFeasibilityShare = 0.1;  ///< a stalled iterate must be this much inside the tolerance
  options.stall_iterations = spec.solver.stall_iterations;
  options.stall_objective_change = spec.solver.stall_objective_change;
  options.stall_constraint_violation = kStallFeasibilityShare * spec.solver.constraint_tolerance;
  options.limited_memory_history = spec.solver.limited_memory_history;
  options.barrier = spec.solver.adaptive_barrier ? BarrierStrategy::kAdaptive : BarrierStrategy::kMonotone;
  PlanResult result;
  result.solve = solve_with_ipopt(problem->nlp(), options, progress);
  TrajectoryMetadata metadata = metadata_for(model, TrajectoryKind::Plan);
  // AAKD refinement (sequential linearisation). The paper's torque model, expanded about the reference, misses the
  // exact inverse dynamics by tens of N·m at push-off, and an envelope at the open-circuit voltage ignores the
  // battery's droop under the push-off's power. Re-solve from the last solution with the model expanded about that
  // solution (exact there) and each knot's envelope at the bus voltage its exact torques draw (never raised), until
  // the model's error at the solution is within tolerance and the voltages have settled: the envelope the solver
  // respects is then the one the validator checks.
  constexpr double kVoltageSettled_V = 0.5;
  Data<double> data(model);
  // The exact inverse dynamics with the plan's contact forces (dim nv): base rows, then the joint torques.
  const auto exact_dynamics = [&](const Trajectory& traj, int k) {
    return inverse_dynamics_with_contacts(model, data, traj.q.row(k).transpose(), traj.v.row(k).transpose(),
                                          traj.vdot.row(k).transpose(), problem->knots().contacts,
                                          traj.contact_f_W.row(k).transpose());
  };
  // Where the model misses most: (error, knot, joint), and the largest base wrench the contact forces leave
  // unexplained (the exact inverse dynamics' base rows).
  struct ModelGap {
    double error_Nm = 0;
    int knot = -1, joint = -1;
    double base_force_N = 0, base_moment_Nm = 0;
  };
  const auto model_gap = [&](const Trajectory& traj) {
    ModelGap worst;
    for (int k = 0; k < traj.samples(); ++k) {
      const VecXd exact = exact_dynamics(traj, k);
      int j = 0;
      const double e = (exact.tail(model.n_joints) - traj.tau.row(k).transpose()).cwiseAbs().maxCoeff(&j);
      if (e > worst.error_Nm) std::tie(worst.error_Nm, worst.knot, worst.joint) = std::tuple{e, k, j};
      // Stance knots after the first: flight knots conserve the momentum exactly in the centroidal rows, and their
      // base residual is the body-frame backward difference's error at flip rates; knot 0's forces no dynamics read.
      const auto& stance = problem->knots().stance[static_cast<std::size_t>(k)];
      if (k == 0 || std::none_of(stance.begin(), stance.end(), [](char c) { return c != 0; })) continue;
      worst.base_moment_Nm = std::max(worst.base_moment_Nm, exact.head<3>().norm());
      worst.base_force_N = std::max(worst.base_force_N, exact.segment<3>(3).norm());
    }
    return worst;
  };
  std::vector<double> volts(static_cast<std::size_t>(problem->knots().num_knots), voltage);
  const bool refine = spec.planner == PlannerKind::AAKD;
  // The record of each solve (PlanResult::rounds); the gap is filled in once the solution is known.
  const auto record = [&](const SolveResult& solve, int iterations, double wall_s, const Trajectory* previous) {
    const Trajectory traj = problem->to_trajectory(solve.x, metadata);
    const ModelGap gap = model_gap(traj);
    RefinementRound r;
    r.model_error_Nm = gap.error_Nm;
    r.worst_knot = gap.knot;
    r.worst_joint = gap.joint;
    r.base_force_N = gap.base_force_N;
    r.base_moment_Nm = gap.base_moment_Nm;
    r.min_bus_voltage_V = *std::min_element(volts.begin(), volts.end());
    r.iterations = iterations;
    r.wall_time_s = wall_s;
    if (previous != nullptr) {
      r.max_joint_step_rad =
          (traj.q.rightCols(model.n_joints) - previous->q.rightCols(model.n_joints)).cwiseAbs().maxCoeff();
    }
    result.rounds.push_back(r);
  };
  if (refine && result.solve.succeeded()) {
    record(result.solve, result.solve.iterations, result.solve.wall_time_s, nullptr);
  }
  for (int round = 0; refine && result.solve.succeeded() && round < spec.solver.torque_refinements; ++round) {
    const Trajectory traj = problem->to_trajectory(result.solve.x, metadata);
    TorqueModelCorrection next_correction;
    next_correction.bus_voltage_V = volts;
    double worst_drop = 0;
    for (int k = 0; k < traj.samples(); ++k) {
      const VecXd exact = exact_dynamics(traj, k).tail(model.n_joints);
      next_correction.linearisation.q.push_back(traj.q.row(k).transpose());
      next_correction.linearisation.v.push_back(traj.v.row(k).transpose());
      const VecXd qd = traj.v.row(k).tail(model.n_joints).transpose();
      const auto span = [](const VecXd& x) {
        return std::span<const double>(x.data(), static_cast<std::size_t>(x.size()));
      };
      const double drawn =
          bus_voltage(actuators.battery, bus_power(span(qd), span(exact), kDefaultMotorEfficiency)).voltage_V;
      double& v_k = next_correction.bus_voltage_V[static_cast<std::size_t>(k)];
      worst_drop = std::max(worst_drop, v_k - drawn);
      v_k = std::min(v_k, drawn);
    }
    // The gap of this very solution was recorded when it solved.
    if (result.rounds.back().model_error_Nm <= spec.solver.torque_model_tolerance_Nm &&
        worst_drop <= kVoltageSettled_V) {
      break;
    }
    auto next_problem = std::make_unique<KdProblem>(model, spec, envelope, voltage, &next_correction);
    next_problem->nlp().set_threads(threads);
    next_problem->start_from(result.solve.x);
    // Same variables and, unless an envelope fit changed its line count, the same rows: start from the last
    // solution's multipliers too.
    IpoptOptions warm = options;
    warm.max_wall_time_s = std::max(0.0, options.max_wall_time_s - result.solve.wall_time_s);  // one budget for all
    if (result.solve.multipliers.constraint_multipliers.size() == next_problem->nlp().num_constraints()) {
      warm.warm_start = result.solve.multipliers;
      // Then the monotone barrier from the last solve's μ, whatever the first solve used: front flip 157 → 147
      // iterations in all (7 rounds both). A cold round keeps the spec's barrier: monotone from Ipopt's μ_init
      // took the forward jump's first round 7 → 20 iterations.
      warm.barrier = BarrierStrategy::kMonotone;
    }
    SolveResult next = solve_with_ipopt(next_problem->nlp(), warm, progress);
    const int round_iterations = next.iterations;
    const double round_wall_s = next.wall_time_s;
    next.iterations += result.solve.iterations;
    next.wall_time_s += result.solve.wall_time_s;
    ++result.refinement_rounds;
    if (!next.succeeded()) {
      // Keep the last plan that solved; its torque-model error is reported (and validate shows its violations).
      result.refinement_failure = "round " + std::to_string(round + 1) + ": " + next.summary();
      result.solve.iterations = next.iterations;
      result.solve.wall_time_s = next.wall_time_s;
      break;
    }
    result.solve = std::move(next);
    problem = std::move(next_problem);
    volts = std::move(next_correction.bus_voltage_V);
    record(result.solve, round_iterations, round_wall_s, &traj);
  }
  metadata.motion_spec_yaml = spec.text;
  metadata.solver_status = result.solve.ipopt_status;
  metadata.solver_statistics = {{"iterations", result.solve.iterations},
                                {"solve_time_s", result.solve.wall_time_s},
                                {"objective", result.solve.objective},
                                {"primal_infeasibility", result.solve.primal_infeasibility},
                                {"variables", problem->nlp().num_variables()},
                                {"constraints", problem->nlp().num_constraints()},
                                {"knots", problem->knots().num_knots},
                                {"refinement_rounds", result.refinement_rounds},
                                {"planning_bus_voltage_V", voltage}};
  metadata.notes["planner"] = to_string(spec.planner);
  metadata.notes["motion"] = spec.name;
  result.trajectory = problem->to_trajectory(result.solve.x, metadata);
  result.torque_model_error_Nm = model_gap(result.trajectory).error_Nm;
  result.trajectory.metadata.solver_statistics["torque_model_error_Nm"] = result.torque_model_error_Nm;
  // One line per solve in the plan's notes: whether (and where) the refinement settles.
  std::ostringstream log;
  for (std::size_t i = 0; i < result.rounds.size(); ++i) {
    const RefinementRound& r = result.rounds[i];
    log << (i == 0 ? "solve" : "round ") << (i == 0 ? "" : std::to_string(i)) << ": model error " << r.model_error_Nm
        << " N·m";
    if (r.worst_joint >= 0) {
      log << " (" << model.joint_names[static_cast<std::size_t>(r.worst_joint)] << ", knot " << r.worst_knot << ")";
    }
    log << ", base residual " << r.base_force_N << " N, " << r.base_moment_Nm << " N·m";
    log << ", max joint step " << r.max_joint_step_rad << " rad, lowest envelope " << r.min_bus_voltage_V << " V, "
        << r.iterations << " iterations, " << r.wall_time_s << " s\n";
  }
  if (!result.refinement_failure.empty()) log << result.refinement_failure << " (the plan is the last round's)\n";
  if (!result.rounds.empty()) result.trajectory.metadata.notes["refinement"] = log.str();
  return result;
}

}  // namespace aakd
