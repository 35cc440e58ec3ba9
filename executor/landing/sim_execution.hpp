#pragma once
/// One simulated execution with the landing controller, judged by the landing criteria: the robot landed and,
/// settle_s after touchdown, stands — torso upright, base at its standing height, nothing but the feet touched the
/// ground, no foot point slid, the drivers' torque requests inside the actuators' envelopes.
#include <string>
#include <vector>

#include "executor/landing/landing_controller.hpp"

namespace aakd {

class Simulator;
class SensorModel;
class SimLogWriter;

struct LandingCriteria {
  double settle_s = 2.0;            ///< judged this long after touchdown (s)
  double max_tilt_rad = 0.2;        ///< |roll|, |pitch| of the torso
  double height_tolerance_m = 0.05; ///< base height vs standing in the landing posture
  double max_slide_m = 0.05;        ///< horizontal travel of any foot point after it touched down
  /// Torque requests up to this fraction of the envelope count as inside (1: at the envelope).
  double max_torque_ratio = 1.0;
};

struct ExecutionOutcome {
  bool landed = false;      ///< the landing phase began
  bool standing = false;    ///< every criterion holds
  std::string reason;       ///< the first failed criterion, or "landed and standing"
  double touchdown_s = -1;  ///< simulation time of touchdown (the controller's)
  double judged_at_s = 0;
  double final_roll_rad = 0, final_pitch_rad = 0;
  double base_height_m = 0, nominal_height_m = 0;
  double max_slide_m = 0;
  std::string non_foot_contact;          ///< the first collision point that touched, "" if none
  std::vector<double> peak_torque_ratio; ///< per joint: max |τ_request| / envelope limit in the request's direction
  int saturated_steps = 0;
  LandingEvents events;
  ControllerTimings timings;
};

/// A push: a constant force at the CoM from time_s for duration_s (so it adds no angular momentum) whose integral is
/// impulse_Ns_W; none when time_s < 0. Applied as a force, not as a jump in velocity, so that the IMU measures it
/// as an accelerometer would (a velocity set from outside is invisible to it: the estimator missed the whole 5 N·s,
/// 0.2 m/s, and placed the feet for the velocity before the push).
struct Push {
  /// A firm shove's contact time (s): 5 N·s over 20 ms is 250 N.
  static constexpr double kDefaultDuration_s = 0.02;
  double time_s = -1;
  Vec3d impulse_Ns_W = Vec3d::Zero();
  double duration_s = kDefaultDuration_s;
};

/// Base height when standing on the ground (height `ground_m`) in the target posture with its roll and pitch.
double nominal_standing_height(const Model& model, const LandingTarget& target, double ground_m);

/// Runs the simulation from its current state until settle_s after touchdown (or `max_duration_s` without one),
/// with the controller at its own rate; logs every step to `log` when given. The push, if any, changes the state's
/// velocity by impulse / mass uniformly (an impulse through the CoM); the simulator is reset to that state, which
/// also forgets its contact warm starts (there are none in flight).
ExecutionOutcome run_sim_execution(Simulator& sim, SensorModel& sensors, LandingController& controller,
                                   const LandingTarget& target, const LandingCriteria& criteria,
                                   double max_duration_s, SimLogWriter* log, const Push& push = {});

/// Median and maximum of a sample (0 for an empty one).
struct TimingStats {
  double median = 0, p99 = 0, max = 0;
  size_t count = 0;
};
TimingStats timing_stats(std::vector<double> samples);

}  // namespace aakd
