#include "armrehab/rt/seqlock.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"

namespace armrehab::rt {
namespace {

// Seven words whose fields all hold the same counter: any mix of two stores shows as unequal.
struct Pose {
  std::uint64_t a, b, c, d;
  double e, f;
  std::uint64_t g;
  bool consistent() const {
    return a == b && b == c && c == d && double(d) == e && e == f && double(g) == f;
  }
};

Pose pose_of(std::uint64_t i) { return Pose{i, i, i, i, double(i), double(i), i}; }

// Size not a multiple of 8, to exercise the last partial word.
struct Odd {
  std::uint32_t x;
  std::uint16_t y;
  std::uint8_t z[5];
};

TEST(Seqlock, ReadersNeverObserveATornValue) {
  constexpr std::uint64_t kStores = 1000000;
  Seqlock<Pose> lock(pose_of(0));
  std::atomic<bool> done{false};
  constexpr int kReaders = 2;
  std::vector<std::uint64_t> torn(kReaders, 0), regressed(kReaders, 0), busy(kReaders, 0);
  std::vector<std::atomic<std::uint64_t>> ok(kReaders);
  std::atomic<int> started{0};
  std::vector<std::thread> readers;
  // Readers alternate try_load and load; every value must be consistent and never go backwards.
  for (int r = 0; r < kReaders; ++r) {
    readers.emplace_back([&, r] {
      std::uint64_t last = 0;
      Pose p{};
      started.fetch_add(1);
      for (std::uint64_t n = 0; !done.load(std::memory_order_acquire); ++n) {
        if (n % 2 == 0) {
          if (!lock.try_load(p)) {
            ++busy[r];
            continue;
          }
        } else {
          p = lock.load();
        }
        if (!p.consistent()) ++torn[r];
        if (p.a < last) ++regressed[r];
        last = p.a;
        ok[r].fetch_add(1, std::memory_order_relaxed);
      }
    });
  }
  // Writer: one store per counter value, wait-free; it starts once the readers run and goes on
  // past kStores until every reader has read while it writes (a loaded machine may start the
  // readers late).
  while (started.load() < kReaders) std::this_thread::yield();
  std::uint64_t stores = 0;
  auto min_ok = [&] {
    std::uint64_t m = ok[0].load();
    for (int r = 1; r < kReaders; ++r) m = std::min<std::uint64_t>(m, ok[r].load());
    return m;
  };
  while (stores < kStores || (min_ok() < 1000 && stores < 100 * kStores)) lock.store(pose_of(++stores));
  done.store(true, std::memory_order_release);
  for (auto& t : readers) t.join();
  for (int r = 0; r < kReaders; ++r) {
    EXPECT_EQ(torn[r], 0u) << "reader " << r;
    EXPECT_EQ(regressed[r], 0u) << "reader " << r;
    EXPECT_GT(ok[r].load(), 0u) << "reader " << r;
  }
  EXPECT_EQ(lock.load().a, stores);
  EXPECT_EQ(lock.version(), stores + 1);
}

TEST(Seqlock, DefaultHoldsZeroAndLoadReturnsLastStore) {
  Seqlock<Pose> lock;
  Pose p = pose_of(7);
  ASSERT_TRUE(lock.try_load(p));
  EXPECT_EQ(p.a, 0u);
  EXPECT_EQ(p.e, 0.0);
  lock.store(pose_of(3));
  lock.store(pose_of(5));
  EXPECT_EQ(lock.load().g, 5u);
  EXPECT_EQ(lock.version(), 2u);
}

TEST(Seqlock, RoundTripsAValueWhoseSizeIsNotAWordMultiple) {
  static_assert(sizeof(Odd) % 8 != 0);
  Seqlock<Odd> lock;
  const Odd in{0xdeadbeef, 0xabcd, {1, 2, 3, 4, 5}};
  lock.store(in);
  Odd out{};
  ASSERT_TRUE(lock.try_load(out));
  EXPECT_EQ(out.x, in.x);
  EXPECT_EQ(out.y, in.y);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(out.z[i], in.z[i]);
}

TEST(Seqlock, StoreAndLoadDoNotAllocate) {
  Seqlock<Pose> lock;
  Pose p{};
  testing::AllocationScope scope;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    lock.store(pose_of(i));
    lock.try_load(p);
    p = lock.load();
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_EQ(p.a, 999u);
}

}  // namespace
}  // namespace armrehab::rt
