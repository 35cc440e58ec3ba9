#include "executor/replay_controller.hpp"

#include <algorithm>

#include "models/error.hpp"
#include "trajectories/interpolation.hpp"

namespace aakd {

ReplayController::ReplayController(const Trajectory& plan, ReplaySettings settings)
    : plan_(plan), settings_(settings) {
  AAKD_DEMAND(plan.samples() > 0, "replay: the plan has no samples");
  AAKD_DEMAND(settings.period_s > 0, "replay: the control period must be > 0");
}

void ReplayController::start(const SensorReadings& readings) {
  start_time_ = readings.time_s;
  finished_ = false;
}

void ReplayController::update(const SensorReadings& readings, std::span<JointCommand> commands) {
  const int n = plan_.n_joints();
  AAKD_DEMAND(static_cast<int>(commands.size()) == n, "replay: expected one command per plan joint");
  const double t0 = plan_.time[0];
  const double t_end = plan_.time[plan_.samples() - 1];
  const double t = t0 + (readings.time_s - start_time_);
  finished_ = t >= t_end;
  sample_at(plan_, std::clamp(t, t0, t_end), sample_);
  const bool has_rates = sample_.v.size() > 0;
  const bool has_torques = settings_.feed_forward && sample_.tau.size() > 0;
  const int nq = static_cast<int>(sample_.q.size());
  for (int j = 0; j < n; ++j) {
    JointCommand& c = commands[j];
    c.q_des = sample_.q[nq - n + j];
    c.qd_des = has_rates && !finished_ ? sample_.v[sample_.v.size() - n + j] : 0.0;
    c.tau_ff = has_torques ? sample_.tau[j] : 0.0;
    c.kp = settings_.kp;
    c.kd = settings_.kd;
  }
}

}  // namespace aakd
