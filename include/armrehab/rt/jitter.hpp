#pragma once
// Wake-up jitter of a paced loop on this machine: how late each tick of a Pacer runs, at a given
// rate, with or without SCHED_FIFO and memory locking. Backs `armrehab bench jitter`.

#include <cstdint>
#include <string>
#include <vector>

namespace armrehab::rt {

struct JitterResult {
  double rate_hz = 0;       // loop rate [Hz]
  double seconds = 0;       // duration asked for [s]
  bool fifo = false;        // SCHED_FIFO (and mlockall) requested
  std::int64_t spin_ns = 0; // busy-wait before each deadline [ns]
  long ticks = 0;           // ticks run (round(rate * seconds) minus deadlines skipped on overrun)
  std::int64_t p50 = 0;     // lateness percentiles [ns], upper bounds within 1/64 (see
  std::int64_t p99 = 0;     //   LatenessHistogram)
  std::int64_t p999 = 0;
  std::int64_t max = 0;     // largest lateness [ns], exact
  long overruns = 0;        // ticks late by one period or more (Pacer::overruns)
  std::vector<std::string> warnings;  // privileges refused by apply_realtime
};

// Runs round(rate_hz * seconds) deadlines of a Pacer(1e9 / rate_hz ns, spin_ns) on a dedicated
// thread that first calls apply_realtime({fifo, priority 80, lock_memory = fifo}), recording each
// tick's lateness into a LatenessHistogram. Blocks for about `seconds`. Throws
// std::invalid_argument naming the option unless rate_hz is in [1, 100000] (--rate), seconds in
// (0, 3600] (--seconds) and spin_ns in [0, 1e9] (--spin-us).
JitterResult measure_jitter(double rate_hz, double seconds, bool fifo, std::int64_t spin_ns);

}  // namespace armrehab::rt
