#include "armrehab/rt/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <stdexcept>
#include <system_error>

namespace armrehab::rt {
namespace {

// "EPERM (Operation not permitted)"-style text for an errno value, thread-safe.
std::string errno_text(int err) {
  return std::error_code(err, std::generic_category()).message() + " (errno " +
         std::to_string(err) + ")";
}

timespec to_timespec(std::int64_t ns) noexcept {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(ns / 1000000000);
  ts.tv_nsec = static_cast<long>(ns % 1000000000);
  return ts;
}

}  // namespace

std::int64_t monotonic_now_ns() noexcept {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

std::vector<std::string> apply_realtime(const RealtimeOptions& options) {
  std::vector<std::string> warnings;
  if (options.spin_ns < 0) {
    throw std::invalid_argument("apply_realtime: spin_ns = " + std::to_string(options.spin_ns) +
                                " must be >= 0");
  }
  // SCHED_FIFO for the calling thread; on refusal it stays under its current policy.
  if (options.fifo) {
    const int lo = sched_get_priority_min(SCHED_FIFO);
    const int hi = sched_get_priority_max(SCHED_FIFO);
    if (options.priority < lo || options.priority > hi) {
      throw std::invalid_argument("apply_realtime: priority = " + std::to_string(options.priority) +
                                  " is outside the SCHED_FIFO range [" + std::to_string(lo) + ", " +
                                  std::to_string(hi) + "]");
    }
    sched_param param{};
    param.sched_priority = options.priority;
    if (const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); rc != 0) {
      warnings.push_back("SCHED_FIFO priority " + std::to_string(options.priority) +
                         " refused: " + errno_text(rc) +
                         "; running under the default scheduler (needs CAP_SYS_NICE or "
                         "RLIMIT_RTPRIO)");
    }
  }
  // Lock current and future pages in RAM, so that no tick takes a page fault.
  if (options.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    warnings.push_back("mlockall(MCL_CURRENT | MCL_FUTURE) refused: " + errno_text(errno) +
                       "; memory may be paged (needs CAP_IPC_LOCK or a larger RLIMIT_MEMLOCK)");
  }
  // Pin the calling thread to one CPU.
  if (options.cpu >= 0) {
    if (options.cpu >= CPU_SETSIZE) {
      warnings.push_back("CPU affinity " + std::to_string(options.cpu) + " refused: beyond " +
                         std::to_string(CPU_SETSIZE) + " CPUs; affinity left unchanged");
    } else {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(options.cpu, &set);
      if (const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set); rc != 0) {
        warnings.push_back("CPU affinity " + std::to_string(options.cpu) + " refused: " +
                           errno_text(rc) + "; affinity left unchanged");
      }
    }
  }
  return warnings;
}

Pacer::Pacer(std::int64_t period_ns, std::int64_t spin_ns) : period_ns_(period_ns), spin_ns_(spin_ns) {
  if (period_ns <= 0) {
    throw std::invalid_argument("Pacer: period_ns = " + std::to_string(period_ns) + " must be > 0");
  }
  if (spin_ns < 0) {
    throw std::invalid_argument("Pacer: spin_ns = " + std::to_string(spin_ns) + " must be >= 0");
  }
}

void Pacer::start() noexcept {
  start_ns_ = monotonic_now_ns();
  deadline_ns_ = start_ns_;
  started_ = true;
  ticks_ = 0;
  overruns_ = 0;
  skipped_ = 0;
}

std::int64_t Pacer::wait_next() noexcept {
  if (!started_) start();
  // Sleep until deadline - spin (absolute, so a signal or a late wake-up does not shift the grid).
  const timespec wake = to_timespec(deadline_ns_ - spin_ns_);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) == EINTR) {
  }
  // Busy-wait the rest of the way: lateness = now - deadline >= 0.
  std::int64_t now = monotonic_now_ns();
  while (now < deadline_ns_) {
    cpu_relax();
    now = monotonic_now_ns();
  }
  const std::int64_t lateness = now - deadline_ns_;
  ++ticks_;
  // Next deadline on the grid; after an overrun, the first grid point after now (no burst).
  if (lateness >= period_ns_) {
    const std::int64_t missed = lateness / period_ns_;  // grid points already in the past
    ++overruns_;
    skipped_ += static_cast<long>(missed);
    deadline_ns_ += (missed + 1) * period_ns_;
  } else {
    deadline_ns_ += period_ns_;
  }
  return lateness;
}

}  // namespace armrehab::rt
