#include "armrehab/rt/realtime.hpp"

#include <gtest/gtest.h>
#include <sys/mman.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "armrehab/rt/jitter.hpp"
#include "armrehab/rt/lateness_histogram.hpp"

namespace armrehab::rt {
namespace {

// Runs f on a fresh thread, so that scheduling changes never touch the test runner's thread.
template <typename F>
void on_own_thread(F f) {
  std::thread t(f);
  t.join();
}

TEST(ApplyRealtime, ReturnsWarningsInsteadOfThrowingForEveryPrivilege) {
  on_own_thread([] {
    RealtimeOptions options;
    options.fifo = true;
    options.lock_memory = true;
    options.cpu = 0;
    std::vector<std::string> warnings;
    EXPECT_NO_THROW(warnings = apply_realtime(options));
    for (const std::string& w : warnings) EXPECT_FALSE(w.empty());
  });
  munlockall();
}

TEST(ApplyRealtime, DefaultOptionsChangeNothingAndWarnNothing) {
  on_own_thread([] { EXPECT_TRUE(apply_realtime(RealtimeOptions{}).empty()); });
}

TEST(ApplyRealtime, AbsentCpuGivesAWarningNamingIt) {
  on_own_thread([] {
    for (int cpu : {1000, 100000}) {
      RealtimeOptions options;
      options.cpu = cpu;
      const std::vector<std::string> warnings = apply_realtime(options);
      ASSERT_EQ(warnings.size(), 1u) << "cpu " << cpu;
      EXPECT_NE(warnings[0].find(std::to_string(cpu)), std::string::npos) << warnings[0];
    }
  });
}

TEST(ApplyRealtime, RejectsPriorityOutsideFifoRange) {
  on_own_thread([] {
    RealtimeOptions options;
    options.fifo = true;
    options.priority = 0;
    EXPECT_THROW(apply_realtime(options), std::invalid_argument);
    options.priority = 100;
    EXPECT_THROW(apply_realtime(options), std::invalid_argument);
  });
}

TEST(Pacer, RecordsEveryTickAndNeverReturnsNegativeLatenessWithoutAllocating) {
  // 200 ticks at 1 kHz; lateness values are not asserted (noisy VM), only their count and sign.
  Pacer pacer(1000000, 50000);
  auto h = std::make_unique<LatenessHistogram>();
  long negative = 0;
  pacer.start();
  {
    testing::AllocationScope scope;
    for (int i = 0; i < 200; ++i) {
      const std::int64_t lateness = pacer.wait_next();
      if (lateness < 0) ++negative;
      h->record(lateness);
    }
    EXPECT_EQ(scope.count(), 0);
  }
  EXPECT_EQ(negative, 0);
  EXPECT_EQ(h->count(), 200u);
  EXPECT_EQ(h->early(), 0u);
  EXPECT_EQ(pacer.ticks(), 200);
  // Deadlines stay on the grid t_0 + k * period.
  EXPECT_EQ((pacer.next_deadline_ns() - pacer.start_ns()) % pacer.period_ns(), 0);
  EXPECT_EQ(pacer.next_deadline_ns() - pacer.start_ns(),
            (200 + pacer.skipped()) * pacer.period_ns());
}

TEST(Pacer, OverrunIsCountedAndMissedDeadlinesAreSkippedNotBurst) {
  // A tick held up for >= 5 periods: its lateness is >= one period (sleep_for sleeps at least that
  // long), so it is an overrun, and the next deadline lies after now, on the original grid.
  Pacer pacer(1000000, 0);
  pacer.start();
  pacer.wait_next();
  std::this_thread::sleep_for(std::chrono::microseconds(5500));
  const std::int64_t before = monotonic_now_ns();
  const std::int64_t lateness = pacer.wait_next();
  EXPECT_GE(lateness, pacer.period_ns());
  EXPECT_GE(pacer.overruns(), 1);
  EXPECT_GE(pacer.skipped(), 4);
  EXPECT_GT(pacer.next_deadline_ns(), before);
  EXPECT_EQ((pacer.next_deadline_ns() - pacer.start_ns()) % pacer.period_ns(), 0);
}

TEST(Pacer, WaitNextWithoutStartStartsFromNow) {
  Pacer pacer(1000000, 10000);
  const std::int64_t before = monotonic_now_ns();
  EXPECT_GE(pacer.wait_next(), 0);
  EXPECT_GE(pacer.start_ns(), before);
  EXPECT_EQ(pacer.ticks(), 1);
}

TEST(Pacer, RejectsNonPositivePeriodAndNegativeSpin) {
  EXPECT_THROW(Pacer(0, 0), std::invalid_argument);
  EXPECT_THROW(Pacer(-1, 0), std::invalid_argument);
  EXPECT_THROW(Pacer(1000, -1), std::invalid_argument);
}

TEST(MeasureJitter, ShortRunReportsOrderedPercentiles) {
  const JitterResult r = measure_jitter(1000, 0.05, false, 20000);
  EXPECT_GT(r.ticks, 0);
  EXPECT_LE(r.ticks, 50);
  EXPECT_LE(r.p50, r.p99);
  EXPECT_LE(r.p99, r.p999);
  EXPECT_LE(r.p999, r.max);
  EXPECT_GE(r.p50, 0);
  EXPECT_EQ(r.rate_hz, 1000);
  EXPECT_EQ(r.spin_ns, 20000);
  EXPECT_FALSE(r.fifo);
}

TEST(MeasureJitter, RejectsArgumentsOutOfRangeNamingTheOption) {
  const auto message = [](auto f) -> std::string {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message([] { measure_jitter(0.5, 1, false, 0); }).find("--rate"), std::string::npos);
  EXPECT_NE(message([] { measure_jitter(200000, 1, false, 0); }).find("--rate"), std::string::npos);
  EXPECT_NE(message([] { measure_jitter(1000, 0, false, 0); }).find("--seconds"), std::string::npos);
  EXPECT_NE(message([] { measure_jitter(1000, 4000, false, 0); }).find("--seconds"), std::string::npos);
  EXPECT_NE(message([] { measure_jitter(1000, 1, false, -1); }).find("--spin-us"), std::string::npos);
}

}  // namespace
}  // namespace armrehab::rt
