#pragma once
/// The real-time pieces of the robot loop: absolute deadlines on CLOCK_MONOTONIC (clock_nanosleep, so sleeping
/// never accumulates drift), tick timing statistics, optional SCHED_FIFO and mlockall with a note when the system
/// refuses them, and SIGINT/SIGTERM turned into a flag by sigaction (the signal handler's flag is the one piece of
/// process-wide state, as a handler can touch nothing else safely).
#include <signal.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "executor/robot/robot_config.hpp"

namespace aakd {

/// Seconds on CLOCK_MONOTONIC.
double monotonic_now_s();

/// Periodic absolute deadlines: deadline k = start + k · period.
class PeriodicDeadlines {
 public:
  /// The first deadline is `start_s` (monotonic seconds).
  PeriodicDeadlines(double start_s, double period_s);

  struct Wake {
    double deadline_s = 0;    ///< the deadline this tick belongs to
    double latency_s = 0;     ///< how late the wake-up was (≥ 0)
    int missed_periods = 0;   ///< whole deadlines skipped because the previous tick ran past them (an overrun)
  };
  /// Sleeps until the next deadline with clock_nanosleep(TIMER_ABSTIME). When that deadline has already passed by a
  /// whole period or more, the missed deadlines are skipped (the loop keeps its phase) and reported.
  Wake wait_next();
  double next_deadline_s() const { return next_s_; }
  double period_s() const { return period_s_; }

 private:
  double next_s_;
  double period_s_;
};

/// Timing of one run: wake-up latency (deadline → start of the tick's work), work time (start → commands sent and
/// replies collected or given up on), and overruns.
struct TickTimingSummary {
  std::size_t ticks = 0;
  std::size_t overruns = 0;        ///< ticks that started a whole period late or later
  std::size_t missed_periods = 0;  ///< deadlines skipped in all
  double latency_median_s = 0, latency_p99_s = 0, latency_worst_s = 0;
  double work_median_s = 0, work_p99_s = 0, work_worst_s = 0;
};

class TickStatistics {
 public:
  /// Reserves room for `expected_ticks` (no allocation in the loop up to there).
  explicit TickStatistics(std::size_t expected_ticks);
  void add(double latency_s, double work_s, int missed_periods);
  TickTimingSummary summary() const;

 private:
  std::vector<double> latency_s_, work_s_;
  std::size_t overruns_ = 0, missed_periods_ = 0;
};

/// What apply_realtime_settings achieved.
struct RealtimeStatus {
  bool sched_fifo = false;
  bool memory_locked = false;
  std::vector<std::string> notes;  ///< one per setting that was refused, saying why and how to allow it
};

/// Tries SCHED_FIFO at the configured priority for the calling thread and mlockall, as configured. Never throws
/// for a refusal: it is reported in the notes (the loop still runs, with worse jitter).
RealtimeStatus apply_realtime_settings(const RealtimeSettings& settings);

/// SIGINT and SIGTERM set a flag while an object of this class lives (the previous handlers are restored after).
/// Nest them only in stack order (each restores what it found).
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// True once SIGINT or SIGTERM arrived; which one in signal_number().
  bool requested() const;
  int signal_number() const;

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

}  // namespace aakd
