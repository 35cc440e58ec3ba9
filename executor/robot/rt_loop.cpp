#include "executor/robot/rt_loop.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <ctime>

#include "models/error.hpp"

namespace aakd {

namespace {

constexpr double kNanosecondsPerSecond = 1e9;
constexpr double kP99 = 0.99;

timespec to_timespec(double t_s) {
  timespec ts{};
  double whole = std::floor(t_s);
  ts.tv_sec = static_cast<time_t>(whole);
  ts.tv_nsec = static_cast<long>((t_s - whole) * kNanosecondsPerSecond);
  if (ts.tv_nsec >= static_cast<long>(kNanosecondsPerSecond)) {  // rounding at the top of a second
    ++ts.tv_sec;
    ts.tv_nsec = 0;
  }
  return ts;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  const auto k = static_cast<std::size_t>(std::floor(q * static_cast<double>(values.size() - 1)));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

// The signal handler's flag: the one process-wide variable (a handler may only touch a volatile sig_atomic_t).
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int signal_number) { g_stop_signal = signal_number; }

}  // namespace

double monotonic_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) / kNanosecondsPerSecond;
}

PeriodicDeadlines::PeriodicDeadlines(double start_s, double period_s) : next_s_(start_s), period_s_(period_s) {
  AAKD_DEMAND(period_s > 0, "PeriodicDeadlines: period must be > 0");
}

PeriodicDeadlines::Wake PeriodicDeadlines::wait_next() {
  Wake wake;
  double now = monotonic_now_s();
  if (now - next_s_ >= period_s_) {
    wake.missed_periods = static_cast<int>(std::floor((now - next_s_) / period_s_));
    next_s_ += wake.missed_periods * period_s_;
  }
  const timespec deadline = to_timespec(next_s_);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
    if (g_stop_signal != 0) break;  // a stop request is handled by the caller now, not one tick later
  }
  now = monotonic_now_s();
  wake.deadline_s = next_s_;
  wake.latency_s = std::max(0.0, now - next_s_);
  next_s_ += period_s_;
  return wake;
}

TickStatistics::TickStatistics(std::size_t expected_ticks) {
  latency_s_.reserve(expected_ticks);
  work_s_.reserve(expected_ticks);
}

void TickStatistics::add(double latency_s, double work_s, int missed_periods) {
  latency_s_.push_back(latency_s);
  work_s_.push_back(work_s);
  if (missed_periods > 0) {
    ++overruns_;
    missed_periods_ += static_cast<std::size_t>(missed_periods);
  }
}

TickTimingSummary TickStatistics::summary() const {
  TickTimingSummary s;
  s.ticks = latency_s_.size();
  s.overruns = overruns_;
  s.missed_periods = missed_periods_;
  s.latency_median_s = quantile(latency_s_, 0.5);
  s.latency_p99_s = quantile(latency_s_, kP99);
  s.latency_worst_s = quantile(latency_s_, 1.0);
  s.work_median_s = quantile(work_s_, 0.5);
  s.work_p99_s = quantile(work_s_, kP99);
  s.work_worst_s = quantile(work_s_, 1.0);
  return s;
}

RealtimeStatus apply_realtime_settings(const RealtimeSettings& settings) {
  RealtimeStatus status;
  if (settings.sched_fifo) {
    sched_param param{};
    param.sched_priority = settings.priority;
    const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (error == 0) {
      status.sched_fifo = true;
    } else {
      status.notes.push_back(std::string("SCHED_FIFO priority ") + std::to_string(settings.priority) +
                             " refused (" + std::strerror(error) +
                             "): the loop runs at normal priority, with more jitter; allow it with CAP_SYS_NICE "
                             "(setcap cap_sys_nice+ep aakd) or an rtprio limit in /etc/security/limits.conf");
    }
  }
  if (settings.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      status.memory_locked = true;
    } else {
      status.notes.push_back(std::string("mlockall refused (") + std::strerror(errno) +
                             "): pages may be swapped out during the run; allow it with CAP_IPC_LOCK or a "
                             "memlock limit (ulimit -l unlimited)");
    }
  }
  return status;
}

StopSignals::StopSignals() {
  g_stop_signal = 0;
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a blocking poll or sleep returns EINTR, so the loop reacts at once
  sigaction(SIGINT, &action, &previous_int_);
  sigaction(SIGTERM, &action, &previous_term_);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &previous_int_, nullptr);
  sigaction(SIGTERM, &previous_term_, nullptr);
}

bool StopSignals::requested() const { return g_stop_signal != 0; }
int StopSignals::signal_number() const { return g_stop_signal; }

}  // namespace aakd
