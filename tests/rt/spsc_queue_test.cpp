#include "armrehab/rt/spsc_queue.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <thread>

#include "alloc_counter.hpp"

namespace armrehab::rt {
namespace {

struct Sample {
  std::uint64_t seq;
  double q[4];
};

TEST(SpscQueue, DeliversEveryItemInOrderAcrossThreadsWhenProducerRetries) {
  // One producer retries each refused push, so the consumer must see 0..N-1 exactly once, in order.
  constexpr std::uint64_t kItems = 2000000;
  auto queue = std::make_unique<SpscQueue<Sample, 1024>>();
  std::uint64_t refused = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems; ++i) {
      const Sample s{i, {double(i), 1, 2, 3}};
      while (!queue->try_push(s)) {
        ++refused;
        std::this_thread::yield();
      }
    }
  });
  std::uint64_t expected = 0;
  std::uint64_t out_of_order = 0;
  Sample s{};
  while (expected < kItems) {
    if (!queue->try_pop(s)) {
      std::this_thread::yield();
      continue;
    }
    if (s.seq != expected || s.q[0] != double(expected) || s.q[3] != 3) ++out_of_order;
    ++expected;
  }
  producer.join();
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(expected, kItems);
  EXPECT_FALSE(queue->try_pop(s));
  EXPECT_EQ(queue->dropped(), refused);
}

TEST(SpscQueue, LosesOnlyCountedDropsWhenProducerNeverWaits) {
  // A producer that never retries: received + dropped == pushed, and what arrives is increasing.
  constexpr std::uint64_t kItems = 1000000;
  auto queue = std::make_unique<SpscQueue<std::uint64_t, 256>>();
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems; ++i) queue->try_push(i);
    done.store(true, std::memory_order_release);
  });
  std::uint64_t received = 0;
  std::uint64_t last = 0;
  bool increasing = true;
  std::uint64_t v = 0;
  for (;;) {
    if (queue->try_pop(v)) {
      if (received > 0 && v <= last) increasing = false;
      last = v;
      ++received;
    } else if (done.load(std::memory_order_acquire) && queue->size_approx() == 0) {
      break;
    }
  }
  producer.join();
  EXPECT_TRUE(increasing);
  EXPECT_EQ(received + queue->dropped(), kItems);
}

TEST(SpscQueue, FullQueueRefusesAndCountsDrops) {
  SpscQueue<int, 8> queue;
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(queue.try_push(i));
  EXPECT_EQ(queue.size_approx(), 8u);
  EXPECT_FALSE(queue.try_push(100));
  EXPECT_FALSE(queue.try_push(101));
  EXPECT_EQ(queue.dropped(), 2u);
  // The refused items never appear; the queue still holds 0..7 and accepts again after a pop.
  int v = -1;
  ASSERT_TRUE(queue.try_pop(v));
  EXPECT_EQ(v, 0);
  EXPECT_TRUE(queue.try_push(8));
  for (int expected = 1; expected <= 8; ++expected) {
    ASSERT_TRUE(queue.try_pop(v));
    EXPECT_EQ(v, expected);
  }
  EXPECT_FALSE(queue.try_pop(v));
  EXPECT_EQ(queue.size_approx(), 0u);
  EXPECT_EQ(queue.dropped(), 2u);
}

TEST(SpscQueue, EmptyQueuePopLeavesOutputUntouched) {
  SpscQueue<int, 4> queue;
  int v = 42;
  EXPECT_FALSE(queue.try_pop(v));
  EXPECT_EQ(v, 42);
  EXPECT_TRUE(queue.empty_approx());
}

TEST(SpscQueue, IndicesWrapAroundTheRingManyTimes) {
  SpscQueue<std::uint32_t, 4> queue;
  std::uint32_t v = 0;
  for (std::uint32_t i = 0; i < 10000; ++i) {
    ASSERT_TRUE(queue.try_push(i));
    ASSERT_TRUE(queue.try_push(i + 1));
    ASSERT_TRUE(queue.try_pop(v));
    EXPECT_EQ(v, i);
    ASSERT_TRUE(queue.try_pop(v));
    EXPECT_EQ(v, i + 1);
  }
}

TEST(SpscQueue, HeadAndTailLiveOnSeparateCacheLines) {
  EXPECT_GE(alignof(SpscQueue<char, 2>), kCacheLineBytes);
  EXPECT_GE(sizeof(SpscQueue<char, 2>), 3 * kCacheLineBytes);
}

TEST(SpscQueue, PushAndPopDoNotAllocate) {
  auto queue = std::make_unique<SpscQueue<Sample, 64>>();
  Sample s{};
  testing::AllocationScope scope;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    s.seq = i;
    queue->try_push(s);
    queue->try_push(s);
    queue->try_pop(s);
  }
  while (queue->try_pop(s)) {
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_GT(queue->dropped(), 0u);
}

}  // namespace
}  // namespace armrehab::rt
