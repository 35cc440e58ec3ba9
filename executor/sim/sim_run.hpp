#pragma once
/// Closed-loop simulation: the simulator, its sensors and a Controller (executor/controller.hpp) at the
/// controller's own rate, with optional logging and progress.
///
/// Each simulation step: sensors record the true state; when the controller is due (every period_s, on the
/// simulation clock) it reads the sensors and updates the commands, which the drivers hold until the next update;
/// the simulator steps with them; the step is logged.
#include <functional>
#include <string>

#include "executor/controller.hpp"
#include "models/spatial.hpp"

namespace aakd {

class Simulator;
class SensorModel;
class SimLogWriter;

struct RunOptions {
  double duration_s = 1;
  int log_every = 1;          ///< log one step in this many (1: every step)
  bool stop_when_finished = true;  ///< stop when the controller reports finished()
  /// Called about every progress_period_s of simulated time with the current time (for a progress line).
  std::function<void(double time_s)> progress;
  double progress_period_s = 0.1;
};

/// What happened, for the CLI summary and the log notes.
struct RunSummary {
  int steps = 0;
  double simulated_s = 0;
  VecXd final_q;                      ///< dim nq
  double max_penetration_m = 0;       ///< over the whole run
  bool non_foot_contact = false;      ///< a collision point (knee, hand, head, torso...) touched the terrain
  std::string first_non_foot_contact; ///< its name
  double first_non_foot_contact_time_s = 0;
  double min_bus_voltage_V = 0;
  int saturated_steps = 0;            ///< steps in which some motor's torque was cut by the envelope
  int unconverged_steps = 0;          ///< steps whose PGS hit the sweep limit
};

RunSummary run_simulation(Simulator& sim, SensorModel& sensors, Controller& controller, const RunOptions& options,
                          SimLogWriter* log);

}  // namespace aakd
