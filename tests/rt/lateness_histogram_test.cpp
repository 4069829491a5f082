#include "armrehab/rt/lateness_histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include "alloc_counter.hpp"

namespace armrehab::rt {
namespace {

// Nearest-rank percentile of sorted data, computed independently of the histogram.
std::int64_t exact_percentile(const std::vector<std::int64_t>& sorted, double p) {
  const auto n = static_cast<double>(sorted.size());
  auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * n));
  rank = std::clamp<std::size_t>(rank, 1, sorted.size());
  return sorted[rank - 1];
}

// Log-normal lateness from ~10 ns to ~1 s, plus a few exact small values.
std::vector<std::int64_t> random_lateness(std::uint64_t seed, int n) {
  std::mt19937_64 rng(seed);
  std::lognormal_distribution<double> lognormal(std::log(20000.0), 2.5);
  std::uniform_int_distribution<std::int64_t> small(0, 3000);
  std::vector<std::int64_t> v;
  v.reserve(n);
  for (int i = 0; i < n; ++i) {
    v.push_back(i % 5 == 0 ? small(rng) : std::min<std::int64_t>(std::llround(lognormal(rng)), 5000000000));
  }
  return v;
}

const double kPercentiles[] = {0, 0.1, 1, 10, 25, 50, 75, 90, 99, 99.9, 99.99, 100};

TEST(LatenessHistogram, PercentilesMatchSortedDataWithinStatedResolution) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    std::vector<std::int64_t> data = random_lateness(seed, 200000);
    auto h = std::make_unique<LatenessHistogram>();
    for (std::int64_t x : data) h->record(x);
    std::sort(data.begin(), data.end());
    EXPECT_EQ(h->count(), data.size());
    EXPECT_EQ(h->max(), data.back());
    // Upper bound: exact <= h <= exact * (1 + 1/64), and exact below the linear limit.
    for (double p : kPercentiles) {
      const std::int64_t exact = exact_percentile(data, p);
      const std::int64_t got = h->percentile(p);
      EXPECT_GE(got, exact) << "seed " << seed << " p " << p;
      EXPECT_LE(static_cast<double>(got - exact),
                LatenessHistogram::kRelativeResolution * static_cast<double>(exact))
          << "seed " << seed << " p " << p;
      if (exact < LatenessHistogram::kLinearLimitNs) {
        EXPECT_EQ(got, exact) << "p " << p;
      }
    }
    EXPECT_EQ(h->percentile(100), data.back());
  }
}

TEST(LatenessHistogram, BinsTileTheRangeWithoutGapsAndWithinResolution) {
  // bin_upper(i) + 1 is the first value of bin i + 1; each bin is narrower than 1/64 of its start.
  std::int64_t lower = 0;
  for (std::size_t i = 0; i + 1 < LatenessHistogram::kBins; ++i) {
    const std::int64_t upper = LatenessHistogram::bin_upper(i);
    ASSERT_EQ(LatenessHistogram::bin_index(lower), i);
    ASSERT_EQ(LatenessHistogram::bin_index(upper), i);
    ASSERT_EQ(LatenessHistogram::bin_index(upper + 1), i + 1);
    if (lower >= LatenessHistogram::kLinearLimitNs) {
      ASSERT_LE(static_cast<double>(upper - lower + 1), LatenessHistogram::kRelativeResolution * lower);
    } else {
      ASSERT_EQ(upper, lower);
    }
    lower = upper + 1;
  }
  EXPECT_EQ(LatenessHistogram::bin_upper(LatenessHistogram::kBins - 1), LatenessHistogram::kMaxTrackableNs);
  EXPECT_GE(LatenessHistogram::kMaxTrackableNs, 10000000000);
}

TEST(LatenessHistogram, MergeEqualsRecordingEverythingInOne) {
  const std::vector<std::int64_t> a = random_lateness(11, 50000);
  const std::vector<std::int64_t> b = random_lateness(12, 30000);
  auto ha = std::make_unique<LatenessHistogram>();
  auto hb = std::make_unique<LatenessHistogram>();
  auto all = std::make_unique<LatenessHistogram>();
  for (std::int64_t x : a) ha->record(x), all->record(x);
  for (std::int64_t x : b) hb->record(x), all->record(x);
  ha->record(-5);
  all->record(-5);
  ha->merge(*hb);
  EXPECT_EQ(ha->count(), all->count());
  EXPECT_EQ(ha->early(), 1u);
  EXPECT_EQ(ha->max(), all->max());
  for (double p : kPercentiles) EXPECT_EQ(ha->percentile(p), all->percentile(p)) << "p " << p;
}

TEST(LatenessHistogram, EarlySamplesClampToZeroAndAreCounted) {
  LatenessHistogram h;
  h.record(-1000);
  h.record(-1);
  h.record(0);
  h.record(10);
  EXPECT_EQ(h.count(), 4u);
  EXPECT_EQ(h.early(), 2u);
  EXPECT_EQ(h.percentile(50), 0);
  EXPECT_EQ(h.percentile(75), 0);
  EXPECT_EQ(h.percentile(100), 10);
  EXPECT_EQ(h.max(), 10);
}

TEST(LatenessHistogram, ValuesBeyondRangeKeepExactMax) {
  LatenessHistogram h;
  h.record(100);
  h.record(100000000000);  // 100 s
  EXPECT_EQ(h.max(), 100000000000);
  EXPECT_EQ(h.percentile(100), 100000000000);
  EXPECT_EQ(h.percentile(50), 100);
}

TEST(LatenessHistogram, ResetForgetsEverythingAndEmptyIsZero) {
  LatenessHistogram h;
  EXPECT_EQ(h.percentile(99), 0);
  h.record(5000);
  h.record(-3);
  h.reset();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.early(), 0u);
  EXPECT_EQ(h.max(), 0);
  EXPECT_EQ(h.percentile(50), 0);
}

TEST(LatenessHistogram, RejectsPercentileOutsideZeroToHundred) {
  LatenessHistogram h;
  EXPECT_THROW(h.percentile(-1), std::invalid_argument);
  EXPECT_THROW(h.percentile(100.5), std::invalid_argument);
  EXPECT_THROW(h.percentile(std::nan("")), std::invalid_argument);
}

TEST(LatenessHistogram, RecordDoesNotAllocate) {
  const std::vector<std::int64_t> data = random_lateness(5, 10000);
  auto h = std::make_unique<LatenessHistogram>();
  testing::AllocationScope scope;
  for (std::int64_t x : data) h->record(x);
  h->record(-1);
  h->reset();
  EXPECT_EQ(scope.count(), 0);
}

}  // namespace
}  // namespace armrehab::rt
