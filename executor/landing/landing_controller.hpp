#pragma once
/// The controller that executes a planned acrobatic motion and lands it (paper, "Landing Control"): a Controller
/// (executor/controller.hpp) that reads only sensors, estimates the state, and runs the phase machine
///
///   takeoff   WBIC tracks the plan (torso orientation → CoM → posture) with the plan's reaction forces as
///             feed-forward, contacts from the plan's schedule;
///   flight    joint PD to the plan's joint trajectory, the legs blending into the foot placement
///             (foot_placement.hpp: feet where the CoM velocity can be stopped over them) before the plan ends;
///   landing   on debounced toe/heel switches: the landing MPC (10 Hz, and at once at touchdown or when the support
///             changes) and WBIC (every tick: orientation from the MPC's prediction → CoM along the MPC's predicted
///             trajectory (or the paper's centroidal angular velocity, LandingMiddleTask) → landing posture); the
///             support is every point of each foot that has touched down (see support_);
///   standing  the same controllers, settle_s after touchdown.
///
/// Without a plan it starts in flight toward a given landing posture, feet placed (the drop test).
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <vector>

#include "executor/controller.hpp"
#include "executor/landing/foot_placement.hpp"
#include "executor/landing/landing_mpc.hpp"
#include "executor/landing/phase_machine.hpp"
#include "executor/landing/state_estimator.hpp"
#include "executor/landing/wbic.hpp"
#include "models/actuators.hpp"
#include "trajectories/trajectory.hpp"

namespace aakd {

/// The landing's WBIC gains: the takeoff's with a stiffer torso orientation task, critically damped. Measured over 50
/// trials of the campaign: success 68 → 74 % (KD forward jump) and 80 → 84 % (KD lateral jump) going from kp 100
/// to 200; 25 and 1600 are worse on both. The touchdown comes with the torso pitched back 0.3–0.4 rad (the legs
/// swing forward to their placement in flight) and righting it late lets the CoM run over the toes.
inline WbicGains landing_wbic_gains() {
  WbicGains g;
  g.kp_orientation = 200;
  g.kd_orientation = 2 * std::sqrt(g.kp_orientation);
  return g;
}

/// The landing WBIC's task between the torso orientation and the posture.
enum class LandingMiddleTask {
  /// The CoM follows the MPC's predicted position and velocity, its height capped at standing in the landing
  /// posture. With W_fb = 1000 the WBIC realises its tasks' accelerations, not the MPC's forces, so without a CoM
  /// task nothing regulates the CoM after touchdown: the torso is righted, the CoM keeps the horizontal velocity that
  /// righting gives it and runs over the toes. Campaign (30 trials, seeds 0–29): AAKD forward jump 67 → 90 %, KD
  /// forward jump 80 → 90 %, KD lateral jump 97 → 97 %, AAKD spin 0 → 35 % (20 trials).
  CenterOfMass,
  /// The paper's: the average angular velocity I_CM⁻¹k_G tracks the MPC's ω. Together with a CoM task it is worse
  /// than either (forward jump 10 %: with the feet and the torso held, only the arms are left to make the momentum).
  CentroidalAngularVelocity,
};

struct LandingControllerSettings {
  WbicSettings wbic;  ///< the takeoff uses wbic.gains
  WbicGains landing_gains = landing_wbic_gains();  ///< landing and standing
  LandingMiddleTask landing_middle_task = LandingMiddleTask::CenterOfMass;
  LandingMpcSettings mpc;
  StateEstimatorSettings estimator;
  PhaseMachineSettings phases;
  double period_s = kDefaultControlPeriod_s;  ///< 500 Hz
  double mpc_period_s = 0.1;                  ///< 10 Hz re-solve
  double flight_kp = 150;                     ///< N·m/rad, joint PD in flight
  /// N·m·s/rad. Not more: the flight gains are still on when a foot strikes (touchdown is debounced), and the
  /// toe strike spins the ankle at ~19 rad/s (forward jump): at 4 the damping alone asked 139 % of the ankle's torque.
  double flight_kd = 2;
  /// The MPC's reference yaw leads the yaw at touchdown by ω_z × this (s): where the yaw rate comes to rest, about
  /// half the 0.12 s the landing takes to stop the spin's 6.5 rad/s (at a constant deceleration the yaw travels
  /// ½ ω_z T). Campaign on the spin (50 trials, seeds 0–49 · 100–149), friction pyramids at μ 0.6: 0 / 0.06 /
  /// 0.1 s gave 84 · 86 / 94 · 92 / 96 · 90 %; at μ 0.5: 0 / 0.03 / 0.06 / 0.1 s gave 90 · 88 / 96 · 96 / 96 · 96 /
  /// 96 · 96 %.
  double reference_yaw_lead_s = 0.06;
  FootPlacementSettings placement;
  /// The legs blend from the plan's flight to the foot placement starting this long before the plan's end, over
  /// placement_ramp_s (s); without a plan (or after its end) they are placed all along. The plan's last leg motion
  /// is its own (wrong) placement: the blend is complete before it ends so that its weight is gone at touchdown.
  double placement_lead_s = 0.15;
  double placement_ramp_s = 0.1;
  /// Largest rate (rad/s) fed forward from the placement's motion; the lateral jump's reaches 2.5 rad/s.
  double max_placement_rate_radps = 5;
  /// Driver requests stay (1 − request_fraction) × rated torque inside the envelope (or the rating): the drivers
  /// run their PD on their own encoder readings, which differ from the controller's by the sensor noise
  /// (kd·σ_q̇ ≈ 0.1 N·m), so a request capped exactly at the edge lands above it half the time.
  double request_fraction = 0.99;
  /// The takeoff's W_fb (wbic.weight_floating_base in the crouch) falls geometrically to takeoff_pushoff_weight over
  /// takeoff_pushoff_ramp_s, starting takeoff_pushoff_lead_s (s) before the plan's liftoff, and stays there until
  /// the feet leave. At W_fb 1000 the QP meets the base rows by moving the plan's forces, which the push-off needs
  /// as planned (front flip k_y at liftoff 8.47 of the plan's 11.6 N·m·s; 9.89 at W_fb 1 all takeoff), while the
  /// crouch's CoM feedback acts through that redistribution (W_fb 1 all takeoff: spin 82 · 82 %). Lead 0.1 s, ramp
  /// 0.025 s, weight 0.3: flip 9.54; campaigns (50 trials, seeds 0–49 · 100–149) spin 98 · 96 → 96 · 100 %, forward
  /// jump AAKD 100 · 98 → 98 · 98, KD 100 · 98 → 100 · 96, lateral jump AAKD and KD 100 · 100 unchanged. Lead 0.15 s
  /// or weight 10: forward jump KD s100 80 / 88 %.
  double takeoff_pushoff_lead_s = 0.1;
  double takeoff_pushoff_ramp_s = 0.025;
  double takeoff_pushoff_weight = 0.3;  ///< on δ_fb in (m/s², rad/s²)², against W_rf = 1 on N²
  /// Over the same push-off the first task tracks the plan's centroidal angular momentum (the average angular
  /// velocity I_CM⁻¹ k, its rate I_CM⁻¹ k̇ of the force knot fed forward) in place of the torso's orientation: what
  /// the flight rotates with is the momentum the feet leave the robot with, which the orientation task gave up to
  /// hold the torso on the plan (front flip k_y at liftoff 9.54 → 9.82 of 11.6 N·m·s). Campaigns (50 trials, seeds
  /// 0–49 · 100–149, same plans): spin 90 · 94 → 98 · 96 %, forward jump AAKD 98 · 98 → 100 · 100, KD 100 · 98 →
  /// 100 · 100, lateral jump AAKD and KD 100 · 100 → 96 · 98 (docs/landing.md).
  bool takeoff_pushoff_momentum = true;
  /// The WBIC's QP keeps the stance legs' torques inside the drivers' envelope (WbicCommand::tau_min, tau_max),
  /// moving forces and base acceleration to do so, instead of the drivers clipping each joint alone.
  bool torque_bounds_in_wbic = true;
  /// A flip's push-off ends in a burst of moment (front flip: 5 of its 11.6 N·m·s in the last 25 ms knot) that the
  /// run delivers about a knot late. Switched to flight by the plan's clock, its feet are still down, and the
  /// flight's joint PD pushes through them the wrong way: k_y 9.17 at the plan's liftoff, 8.37 N·m·s 25 ms later.
  /// For a plan whose liftoff angular momentum k is at least pushoff_extension_momentum_Nms, the takeoff goes on at
  /// the liftoff's references while a foot is down and the robot's momentum along k is more than
  /// pushoff_extension_tolerance_Nms short of |k| (at most PhaseMachineSettings::max_pushoff_extension_s). Front flip
  /// k_y at liftoff 9.86 → 11.96 of 11.57 N·m·s, back flip −10.07 → −11.97 of −11.80. Not for the others (spin 3.8, jumps ≤ 1.3 N·m·s): held for every
  /// plan, the liftoff's forces tip the jumps over (campaigns 0–32 %).
  double pushoff_extension_momentum_Nms = 5;
  double pushoff_extension_tolerance_Nms = 0.1;
};

/// Plan time at which the push-off begins for a plan whose takeoff ends (liftoff) at takeoff_end_s
/// (LandingControllerSettings::takeoff_pushoff_lead_s).
double takeoff_pushoff_start_s(const LandingControllerSettings& settings, double takeoff_end_s);

/// The takeoff WBIC's W_fb at plan time t for a plan whose takeoff ends (liftoff) at takeoff_end_s
/// (LandingControllerSettings::takeoff_pushoff_lead_s).
double takeoff_base_weight(const LandingControllerSettings& settings, double takeoff_end_s, double t);

/// Where the motion should end: the landing posture (joints) and the torso's roll and pitch in it (the yaw is
/// where the yaw rate at touchdown comes to rest, reference_yaw_lead_s: the controller does not try to turn after
/// landing).
struct LandingTarget {
  VecXd joints;                       ///< dim n
  double roll_rad = 0, pitch_rad = 0;
};

/// The landing target of a plan: the joints and torso roll and pitch of its first sample, the posture it stands in
/// before the takeoff. Not its last sample: that is the touchdown instant of the plan's flight, not a posture to
/// stand in (the lateral jump's ends with the hips abducted ±0.4 rad, the feet 0.12–0.32 m beside the CoM).
LandingTarget landing_target_of(const Trajectory& plan);

/// The plan knot whose contact forces act at plan time t (within the plan's times), for the takeoff's force
/// references: the plans are backward Euler, so knot k's force holds over (t_{k−1}, t_k]. Interpolating between
/// knots, as sample_at does, delays each force by half a knot (the front flip's heel forces rise 150 → 640 N within
/// two 25 ms knots of its push-off).
int plan_force_knot(const Trajectory& plan, double t);

/// Wall-clock durations of the controller's parts, for the timing statistics (µs).
struct ControllerTimings {
  std::vector<double> wbic_us, mpc_us, estimator_us;
};

/// What the controller did, for the run summary.
struct LandingEvents {
  double liftoff_s = -1;        ///< controller time the flight phase began (−1: never)
  double touchdown_s = -1;      ///< controller time the landing phase began
  double standing_s = -1;
  int wbic_failures = 0;        ///< ticks whose QP did not solve (torques of the uncorrected command were used)
  int mpc_failures = 0;
  int mpc_solves = 0;
  Vec3d touchdown_com_W = Vec3d::Zero();
  LandingReference reference;   ///< the landing MPC's reference
};

class LandingController : public Controller {
 public:
  /// With a plan (takeoff starts at the plan's first sample time, on the controller clock = plan time), or
  /// without one (`plan` null: starts in flight). `model` and `plan` must outlive the controller.
  /// `p_WB_guess`, `v_WB_guess`: the estimator's start (world).
  LandingController(const Model& model, const Trajectory* plan, LandingTarget target, const Vec3d& p_WB_guess,
                    const Vec3d& v_WB_guess, LandingControllerSettings settings = {});

  double period_s() const override { return settings_.period_s; }
  std::string name() const override { return "landing"; }
  void start(const SensorReadings& readings) override;
  void update(const SensorReadings& readings, std::span<JointCommand> commands) override;

  /// The drivers' torque-speed envelope: with it every request is kept inside the envelope at the encoder speed and
  /// the reported bus voltage, without it inside the rated torque (URDF effort) only. Throws InputError when the
  /// set has no actuator for a joint of the model.
  void set_actuators(const ActuatorSet& actuators);

  /// Debugging: read the state from here (e.g. the simulator's truth) instead of the estimator (`--cheat`).
  void set_state_source(std::function<void(VecXd& q, VecXd& v)> source) { state_source_ = std::move(source); }

  ExecutionPhase phase() const { return phases_.phase(); }
  const LandingEvents& events() const { return events_; }
  const ControllerTimings& timings() const { return timings_; }
  const VecXd& q_estimate() const { return q_; }
  const VecXd& v_estimate() const { return v_; }
  const StateEstimator& estimator() const { return estimator_; }
  /// The WBIC's tasks and references of the last tick that ran it.
  const WbicCommand& wbic_command() const { return wbic_cmd_; }

 private:
  void takeoff(double t, std::span<JointCommand> commands);
  void flight(double t_clock, std::span<JointCommand> commands);
  /// How much later than the plan's liftoff the flight phase began (s, ≥ 0): the flight runs the plan's flight on
  /// a clock delayed by it.
  double flight_clock_delay_s() const;
  void land(double t, std::span<JointCommand> commands);
  /// Keeps every driver's torque request (feed-forward + PD at the current encoder readings) inside the joint's
  /// envelope (set_actuators; else its rated torque), less the request_fraction margin, by moving the feed-forward:
  /// the motor cannot give more, and the plan's flight can ask for more
  /// (forward jump: the shoulders' PD asked 235 % of the envelope tracking the plan's arm swing reversal of
  /// −12.5 → +9 rad/s in 30 ms after liftoff).
  void limit_requests(const SensorReadings& readings, std::span<JointCommand> commands) const;
  /// request_min_, request_max_ at these readings (limit_requests' bounds, also the WBIC's torque bounds).
  void update_request_bounds(const SensorReadings& readings);
  /// Whether the push-off still owes the plan's liftoff angular momentum (pushoff_extension_momentum_Nms), from
  /// the last tick's estimate.
  bool pushing_past_liftoff(double t);
  void update_support();
  void solve_mpc(double t);
  void send_wbic(std::span<JointCommand> commands);
  Vec12d lumped_state();

  const Model& model_;
  const Trajectory* plan_;
  LandingTarget target_;
  LandingControllerSettings settings_;
  double takeoff_end_s_;  ///< plan time of the plan's liftoff (the end of its first phase)
  Vec3d liftoff_k_W_ = Vec3d::Zero();  ///< the plan's centroidal angular momentum at liftoff (N·m·s, world)
  std::vector<int> points_;  ///< model.foot_contacts()
  std::vector<int> foot_of_point_;  ///< per point: its foot (0, 1, ...)
  std::vector<int> plan_contact_of_point_;  ///< per point: its column in the plan's contacts (−1: none)
  StateEstimator estimator_;
  PhaseMachine phases_;
  Wbic wbic_;
  LandingMpc mpc_;
  LandingMpcInput mpc_input_;  ///< reused by every solve (no allocation in the loop)
  Data<double> data_;
  FootPlacement placement_;
  VecXd placed_joints_;  ///< the flight's leg placement (warm start of the next tick)
  VecXd request_min_, request_max_;    ///< N·m, per joint: what a driver request may be this tick
  VecXd placed_before_, placed_rate_;  ///< the last tick's placement; the placement's rate (rad/s)
  double last_flight_s_ = -1;          ///< plan time of the last flight tick
  Vec3d p_guess_, v_guess_;
  std::function<void(VecXd&, VecXd&)> state_source_;
  std::optional<JointActuatorModel> actuators_;
  std::vector<size_t> actuator_of_joint_;  ///< model joint → actuators_ index

  VecXd q_, v_;
  double clock_offset_s_ = 0;  ///< plan time − backend time, fixed at start()
  double last_time_s_ = 0;     ///< plan time of the last update
  double last_mpc_s_ = -1e9;
  double support_height_m_ = 0;  ///< mean height of the support's points at the last MPC solve (world z)
  std::vector<bool> mpc_contacts_;
  std::vector<bool> no_contacts_;  ///< all false: the estimator's contacts in flight
  /// Per point: its foot is down, i.e. one of the foot's switches has closed since touchdown. MPC and WBIC take
  /// every point of a foot that is down as a contact, and a foot stays down (the landing never steps):
  ///  - a foot lands flat in the landing posture, but one switch closes first (the toes take the impact, the heel
  ///    1–3 mm up carries nothing); leaving the heel out of both made the ankle press the toes down, the centre of
  ///    pressure stayed at the toes and the robot tipped backwards off them (hard drop: pitch −0.09 rad and
  ///    −0.25 m/s within 0.15 s, heels never loaded);
  ///  - a foot whose switches open as it unloads (lateral jump: the outer foot 5–9 mm up at the heel, toe at zero
  ///    force) was dropped, and nothing brought it back: the robot balanced on the other foot and fell.
  /// With the point in the contact set the WBIC's contact constraint and force bring it down onto the ground.
  std::vector<bool> support_;
  std::vector<bool> foot_down_;
  WbicCommand wbic_cmd_;
  TrajectorySample sample_;
  LandingEvents events_;
  ControllerTimings timings_;
};

}  // namespace aakd
