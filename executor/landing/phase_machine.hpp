#pragma once
/// The execution phases, takeoff → flight → landing → standing, and the per-point debounce of the foot contact
/// switches that decides touchdown. Landing is triggered by the sensors, never by the clock: a planned flight time
/// that is 20 ms off must not switch the controller while the feet are still in the air.
#include <string_view>
#include <vector>

namespace aakd {

enum class ExecutionPhase { Takeoff, Flight, Landing, Standing };
std::string_view to_string(ExecutionPhase phase);

/// A switch reading must disagree with the debounced state for `ticks` consecutive readings before the debounced
/// state follows it (rising and falling alike): a single bouncing sample changes nothing.
class ContactDebouncer {
 public:
  ContactDebouncer(int points, int ticks);
  /// Feeds one reading per point; returns the debounced states.
  const std::vector<bool>& update(const std::vector<bool>& raw);
  const std::vector<bool>& state() const { return state_; }
  void reset(const std::vector<bool>& state);

 private:
  int ticks_;
  std::vector<bool> state_;
  std::vector<int> disagree_;
};

struct PhaseMachineSettings {
  int debounce_ticks = 3;            ///< controller ticks (3 at 500 Hz: 6 ms) a switch must hold before it counts
  /// After liftoff, contacts are ignored this long (s): the toes leave the ground last and may chatter.
  double min_flight_s = 0.05;
  /// Touchdown normally needs a debounced point on every foot; one foot alone counts after this long (s), so a
  /// crooked landing still gets the landing controller.
  double single_foot_timeout_s = 0.03;
  double settle_s = 1.0;             ///< landing → standing this long after touchdown (s)
  /// The takeoff may outlast the plan's liftoff by this much (s) while a switch is still closed and the controller
  /// says the push-off is unfinished (update's pushing): a run that lags its plan still has its feet down then.
  double max_pushoff_extension_s = 0.03;
};

class PhaseMachine {
 public:
  /// `foot_of_point[i]`: which foot (0, 1, ...) contact point i belongs to. `takeoff_end_s`: when the plan's
  /// takeoff ends (controller clock); the machine starts in `initial` at `start_s`. `plan_has_flight` false: the
  /// plan never leaves the ground (a standing plan), so its end is no liftoff and the machine goes on to landing there.
  PhaseMachine(std::vector<int> foot_of_point, PhaseMachineSettings settings, ExecutionPhase initial,
               double start_s, double takeoff_end_s, bool plan_has_flight = true);

  /// One tick with the raw switch readings; returns the phase for this tick. `pushing`: the controller's push-off
  /// has not given the robot the plan's liftoff momentum yet, so a takeoff whose feet are still down goes on past
  /// the plan's liftoff (at most max_pushoff_extension_s).
  ExecutionPhase update(double time_s, const std::vector<bool>& raw_contacts, bool pushing = false);

  ExecutionPhase phase() const { return phase_; }
  /// True on the tick the landing phase began.
  bool touchdown_now() const { return touchdown_now_; }
  double touchdown_time_s() const { return touchdown_s_; }
  double phase_start_s() const { return phase_start_s_; }
  const std::vector<bool>& contacts() const { return debouncer_.state(); }

 private:
  void enter(ExecutionPhase phase, double time_s);

  std::vector<int> foot_of_point_;
  int feet_ = 0;
  std::vector<bool> foot_down_;  ///< per foot, this tick (kept: the 500 Hz tick allocates nothing)
  PhaseMachineSettings settings_;
  ContactDebouncer debouncer_;
  ExecutionPhase phase_;
  double phase_start_s_;
  double takeoff_end_s_;
  bool plan_has_flight_;
  double touchdown_s_ = 0;
  double first_contact_s_ = -1;
  bool touchdown_now_ = false;
};

}  // namespace aakd
