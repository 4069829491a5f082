// The simulated tracker: sample instants, latency, noise statistics, validation, no allocation.
#include "armrehab/sim/tracker.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"

namespace armrehab::sim {
namespace {

TEST(Tracker, SamplesAtItsRateAndDeliversAfterTheLatency) {
  TrackerParams p;
  p.rate = 100;
  p.noise = 0;
  p.latency = 0.025;
  Tracker tr(p);
  // A caller clock of 1 kHz, the true position x = t.
  std::vector<double> delivered_at, sampled_at, value;
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * 1e-3;
    if (tr.observe(t, Vec3(t, 0, 0))) {
      delivered_at.push_back(t);
      sampled_at.push_back(tr.latest().t_sample);
      value.push_back(tr.latest().p.x());
    }
  }
  ASSERT_EQ(delivered_at.size(), 98u);  // samples at 0 .. 0.97 s delivered by 1.0 s
  for (size_t i = 0; i < sampled_at.size(); ++i) {
    EXPECT_NEAR(sampled_at[i], 0.01 * i, 1e-12);
    EXPECT_NEAR(delivered_at[i], sampled_at[i] + 0.025, 0.5e-3 + 1e-12);  // next caller tick
    EXPECT_NEAR(value[i], sampled_at[i], 1e-12);  // taken at the sample instant
  }
}

TEST(Tracker, NoiseHasTheConfiguredStandardDeviation) {
  TrackerParams p;
  p.rate = 1000;
  p.noise = 0.002;
  p.seed = 7;
  Tracker tr(p);
  const int n = 20000;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < n; ++k) {
    ASSERT_TRUE(tr.observe(k * 1e-3, Vec3(0.1, 0.2, 0.3)));
    const double e = tr.latest().p.y() - 0.2;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4 * p.noise / std::sqrt(n));
  EXPECT_NEAR(sd, p.noise, 0.03 * p.noise);  // SE of an SD estimate is sd / sqrt(2n) = 0.5 %
}

TEST(Tracker, FirstSampleIsTheFirstInstantAtOrAfterTheFirstCall) {
  TrackerParams p;
  p.rate = 50;
  p.noise = 0;
  Tracker tr(p);
  EXPECT_FALSE(tr.latest().valid);
  EXPECT_FALSE(tr.observe(0.031, Vec3::Zero()));
  EXPECT_TRUE(tr.observe(0.040, Vec3::Ones()));
  EXPECT_DOUBLE_EQ(tr.latest().t_sample, 0.04);
  EXPECT_EQ(tr.latest().index, 1u);
  tr.reset();
  EXPECT_FALSE(tr.latest().valid);
}

TEST(Tracker, RejectsBadParameters) {
  TrackerParams p;
  p.rate = 0;
  EXPECT_THROW(Tracker{p}, std::invalid_argument);
  p = TrackerParams{};
  p.noise = NAN;
  EXPECT_THROW(Tracker{p}, std::invalid_argument);
  p = TrackerParams{};
  p.latency = -0.1;
  try {
    Tracker tr(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tracker.latency"), std::string::npos);
  }
}

TEST(Tracker, ObserveDoesNotAllocate) {
  TrackerParams p;
  p.latency = 0.1;
  Tracker tr(p);
  tr.observe(0, Vec3::Zero());
  armrehab::testing::AllocationScope scope;
  for (int k = 1; k < 5000; ++k) tr.observe(k * 1e-4, Vec3(k, 0, 0));
  EXPECT_EQ(scope.count(), 0);
}

}  // namespace
}  // namespace armrehab::sim
