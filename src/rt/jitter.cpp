#include "armrehab/rt/jitter.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "armrehab/rt/lateness_histogram.hpp"
#include "armrehab/rt/realtime.hpp"

namespace armrehab::rt {
namespace {

constexpr double kMinRateHz = 1;
constexpr double kMaxRateHz = 100000;
constexpr double kMaxSeconds = 3600;
constexpr std::int64_t kMaxSpinNs = 1000000000;

std::string number(double x) {
  std::string s = std::to_string(x);
  // Trim to the shortest form "1000" / "0.5".
  if (s.find('.') != std::string::npos) {
    s.erase(s.find_last_not_of('0') + 1);
    if (s.back() == '.') s.pop_back();
  }
  return s;
}

}  // namespace

JitterResult measure_jitter(double rate_hz, double seconds, bool fifo, std::int64_t spin_ns) {
  // Arguments, each named by its CLI option (NaN fails every range check).
  if (!(rate_hz >= kMinRateHz && rate_hz <= kMaxRateHz)) {
    throw std::invalid_argument("--rate " + number(rate_hz) + " Hz is outside [1, 100000] Hz");
  }
  if (!(seconds > 0 && seconds <= kMaxSeconds)) {
    throw std::invalid_argument("--seconds " + number(seconds) + " is outside (0, 3600] s");
  }
  if (spin_ns < 0 || spin_ns > kMaxSpinNs) {
    throw std::invalid_argument("--spin-us " + number(static_cast<double>(spin_ns) / 1000) +
                                " is outside [0, 1000000] us");
  }

  JitterResult result;
  result.rate_hz = rate_hz;
  result.seconds = seconds;
  result.fifo = fifo;
  result.spin_ns = spin_ns;
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
  const auto deadlines = std::max<std::int64_t>(1, std::llround(rate_hz * seconds));

  // Allocated before the thread starts, so the loop touches no allocator.
  auto histogram = std::make_unique<LatenessHistogram>();
  Pacer pacer(period_ns, spin_ns);
  std::exception_ptr error;

  // Loop thread: real-time setup, then one record per tick until the last grid deadline passed.
  std::thread loop([&] {
    try {
      RealtimeOptions options;
      options.fifo = fifo;
      options.lock_memory = fifo;
      options.spin_ns = spin_ns;
      result.warnings = apply_realtime(options);
      pacer.start();
      const std::int64_t end_ns = pacer.start_ns() + deadlines * period_ns;
      while (pacer.next_deadline_ns() < end_ns) histogram->record(pacer.wait_next());
    } catch (...) {
      error = std::current_exception();
    }
  });
  loop.join();
  if (error) std::rethrow_exception(error);

  // Summary of the run.
  result.ticks = pacer.ticks();
  result.p50 = histogram->percentile(50);
  result.p99 = histogram->percentile(99);
  result.p999 = histogram->percentile(99.9);
  result.max = histogram->max();
  result.overruns = pacer.overruns();
  return result;
}

}  // namespace armrehab::rt
