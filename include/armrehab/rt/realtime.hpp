#pragma once
// Real-time setup of a loop thread and an absolute-deadline pacer on CLOCK_MONOTONIC.
//
// Setup (apply_realtime) may allocate and is called once, from the loop thread, before the loop.
// Pacer::wait_next is the loop's only blocking call: it never allocates, locks or throws.

#include <cstdint>
#include <string>
#include <vector>

namespace armrehab::rt {

// One pause of a busy-wait loop: tells the core we are spinning (x86 PAUSE, Arm YIELD).
inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__) || defined(__arm__)
  asm volatile("yield" ::: "memory");
#else
  asm volatile("" ::: "memory");
#endif
}

// CLOCK_MONOTONIC now [ns].
std::int64_t monotonic_now_ns() noexcept;

// What apply_realtime asks of the OS for the calling thread (and, for memory, the process).
struct RealtimeOptions {
  bool fifo = false;         // SCHED_FIFO at `priority` for the calling thread
  int priority = 80;         // SCHED_FIFO priority, in [sched_get_priority_min, _max] = [1, 99]
  bool lock_memory = false;  // mlockall(MCL_CURRENT | MCL_FUTURE): process-wide, never undone here
  int cpu = -1;              // pin the calling thread to this CPU; -1 leaves affinity alone
  std::int64_t spin_ns = 50000;  // busy-wait before each deadline [ns], for the thread's Pacer
};

// Applies options to the calling thread. Each privilege the OS refuses (no CAP_SYS_NICE, RLIMIT_
// MEMLOCK too low, CPU absent) leaves that setting as it was and adds one human-readable warning;
// the thread keeps running with what it got. Throws std::invalid_argument only for options that
// are wrong whatever the privileges (fifo with priority outside the SCHED_FIFO range, spin_ns < 0).
std::vector<std::string> apply_realtime(const RealtimeOptions& options);

// Paces a loop on a fixed grid of absolute deadlines t_k = t_0 + k * period.
//
// wait_next() sleeps with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) until t_k - spin_ns,
// busy-waits until t_k (the spin absorbs the kernel's wake-up latency), and returns the lateness
// now - t_k >= 0. Overrun policy: a tick that returns one full period late or more (t_{k+1}
// already passed) counts one overrun and skips every deadline already in the past, so that the
// next deadline is the first grid point after now. The loop then resumes on the same grid (phase
// kept) instead of firing a burst of back-to-back ticks to catch up; skipped() counts the
// deadlines that were dropped.
class Pacer {
 public:
  // Throws std::invalid_argument unless period_ns > 0 and spin_ns >= 0.
  Pacer(std::int64_t period_ns, std::int64_t spin_ns);

  // Takes CLOCK_MONOTONIC now as t_0, the first deadline, and clears the counters.
  void start() noexcept;

  // Waits for the next deadline and returns its lateness [ns] (>= 0). Calls start() if it has not
  // been called. Real-time safe.
  std::int64_t wait_next() noexcept;

  std::int64_t period_ns() const noexcept { return period_ns_; }
  std::int64_t spin_ns() const noexcept { return spin_ns_; }
  std::int64_t start_ns() const noexcept { return start_ns_; }        // t_0 [ns, CLOCK_MONOTONIC]
  std::int64_t next_deadline_ns() const noexcept { return deadline_ns_; }  // what wait_next waits for
  long ticks() const noexcept { return ticks_; }        // wait_next calls since start()
  long overruns() const noexcept { return overruns_; }  // ticks late by >= one period
  long skipped() const noexcept { return skipped_; }    // deadlines dropped by the overrun policy

 private:
  std::int64_t period_ns_;
  std::int64_t spin_ns_;
  std::int64_t start_ns_ = 0;
  std::int64_t deadline_ns_ = 0;
  bool started_ = false;
  long ticks_ = 0;
  long overruns_ = 0;
  long skipped_ = 0;
};

}  // namespace armrehab::rt
