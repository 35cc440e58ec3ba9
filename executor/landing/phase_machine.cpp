#include "executor/landing/phase_machine.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "models/error.hpp"

namespace aakd {

std::string_view to_string(ExecutionPhase phase) {
  switch (phase) {
    case ExecutionPhase::Takeoff: return "takeoff";
    case ExecutionPhase::Flight: return "flight";
    case ExecutionPhase::Landing: return "landing";
    case ExecutionPhase::Standing: return "standing";
  }
  return "?";
}

ContactDebouncer::ContactDebouncer(int points, int ticks)
    : ticks_(ticks), state_(static_cast<size_t>(points), false), disagree_(static_cast<size_t>(points), 0) {
  if (ticks < 1) throw InputError("debounce_ticks: expected >= 1, got " + std::to_string(ticks));
}

const std::vector<bool>& ContactDebouncer::update(const std::vector<bool>& raw) {
  AAKD_DEMAND(raw.size() == state_.size(), "ContactDebouncer: reading count differs from the point count");
  for (size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] == state_[i]) {
      disagree_[i] = 0;
    } else if (++disagree_[i] >= ticks_) {
      state_[i] = raw[i];
      disagree_[i] = 0;
    }
  }
  return state_;
}

void ContactDebouncer::reset(const std::vector<bool>& state) {
  AAKD_DEMAND(state.size() == state_.size(), "ContactDebouncer: reset with a different point count");
  state_ = state;
  std::fill(disagree_.begin(), disagree_.end(), 0);
}

PhaseMachine::PhaseMachine(std::vector<int> foot_of_point, PhaseMachineSettings settings, ExecutionPhase initial,
                           double start_s, double takeoff_end_s, bool plan_has_flight)
    : foot_of_point_(std::move(foot_of_point)),
      settings_(settings),
      debouncer_(static_cast<int>(foot_of_point_.size()), settings.debounce_ticks),
      phase_(initial),
      phase_start_s_(start_s),
      takeoff_end_s_(takeoff_end_s),
      plan_has_flight_(plan_has_flight) {
  for (int f : foot_of_point_) feet_ = std::max(feet_, f + 1);
  foot_down_.assign(static_cast<size_t>(feet_), false);
  // Standing on the ground at the start of a takeoff: the switches are closed already.
  if (initial == ExecutionPhase::Takeoff) debouncer_.reset(std::vector<bool>(foot_of_point_.size(), true));
}

void PhaseMachine::enter(ExecutionPhase phase, double time_s) {
  phase_ = phase;
  phase_start_s_ = time_s;
}

ExecutionPhase PhaseMachine::update(double time_s, const std::vector<bool>& raw_contacts, bool pushing) {
  const std::vector<bool>& closed = debouncer_.update(raw_contacts);
  touchdown_now_ = false;
  switch (phase_) {
    case ExecutionPhase::Takeoff: {
      if (time_s < takeoff_end_s_) break;
      const bool feet_down = std::any_of(closed.begin(), closed.end(), [](bool b) { return b; });
      if (plan_has_flight_ && pushing && feet_down && time_s < takeoff_end_s_ + settings_.max_pushoff_extension_s) break;
      if (plan_has_flight_) {
        enter(ExecutionPhase::Flight, time_s);
      } else {  // the feet never left the ground: a flight phase here would swing the standing legs
        enter(ExecutionPhase::Landing, time_s);
        touchdown_s_ = time_s;
        touchdown_now_ = true;
      }
      break;
    }
    case ExecutionPhase::Flight: {
      if (time_s - phase_start_s_ < settings_.min_flight_s) break;
      std::fill(foot_down_.begin(), foot_down_.end(), false);
      bool any = false;
      for (size_t i = 0; i < closed.size(); ++i) {
        if (closed[i]) foot_down_[static_cast<size_t>(foot_of_point_[i])] = any = true;
      }
      if (!any) {
        first_contact_s_ = -1;
        break;
      }
      if (first_contact_s_ < 0) first_contact_s_ = time_s;
      const bool every_foot = std::all_of(foot_down_.begin(), foot_down_.end(), [](bool b) { return b; });
      if (every_foot || time_s - first_contact_s_ >= settings_.single_foot_timeout_s) {
        enter(ExecutionPhase::Landing, time_s);
        touchdown_s_ = time_s;
        touchdown_now_ = true;
      }
      break;
    }
    case ExecutionPhase::Landing:
      if (time_s - touchdown_s_ >= settings_.settle_s) enter(ExecutionPhase::Standing, time_s);
      break;
    case ExecutionPhase::Standing: break;
  }
  return phase_;
}

}  // namespace aakd
