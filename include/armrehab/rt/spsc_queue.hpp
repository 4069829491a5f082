#pragma once
// Bounded lock-free single-producer single-consumer ring (Lamport queue with cached indices, as in
// rigtorp::SPSCQueue). One thread calls try_push, one other thread calls try_pop; neither ever
// blocks, allocates or throws. A push into a full queue is refused and counted in dropped(), so a
// real-time producer is never held up by a slow consumer.
//
// Indices grow without bound (size_t wraps, which is harmless because Capacity divides 2^N) and
// are masked on access; the queue is full when tail - head == Capacity, so all Capacity slots are
// usable. The storage is a std::array inside the object: a large queue should be put on the heap
// by its owner (std::make_unique) before the loop starts.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace armrehab::rt {

// Spacing that keeps producer-written and consumer-written fields on different cache lines.
inline constexpr std::size_t kCacheLineBytes = 64;

template <typename T, std::size_t Capacity>
class SpscQueue {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0,
                "SpscQueue: Capacity must be a power of two >= 2");
  static_assert(std::is_trivially_copyable_v<T>, "SpscQueue: T must be trivially copyable");
  static_assert(std::is_default_constructible_v<T>, "SpscQueue: T must be default constructible");

 public:
  SpscQueue() = default;
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  static constexpr std::size_t capacity() { return Capacity; }

  // Producer only. Copies value into the ring; false (and one more dropped()) if the ring is full.
  bool try_push(const T& value) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    // Full against the cached head? Refresh it once from the consumer's index (acquire: the slot
    // it released has been read before we overwrite it).
    if (tail - head_cache_ == Capacity) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail - head_cache_ == Capacity) {
        dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
        return false;
      }
    }
    // Write the slot, then publish it (release: the consumer sees the slot's contents).
    slots_[tail & kMask] = value;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Consumer only. Moves the oldest element into out; false if the ring is empty (out untouched).
  bool try_pop(T& out) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    // Empty against the cached tail? Refresh it once from the producer's index (acquire).
    if (head == tail_cache_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_) return false;
    }
    // Read the slot, then hand it back to the producer (release).
    out = slots_[head & kMask];
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Number of elements: exact while the other end is idle, otherwise a snapshot. Safe from any
  // thread. head is read first, so tail - head >= 0; it can exceed Capacity only if both ends
  // moved between the two loads, and is then clamped.
  std::size_t size_approx() const noexcept {
    const std::size_t head = head_.load(std::memory_order_acquire);
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    const std::size_t n = tail - head;
    return n > Capacity ? Capacity : n;
  }

  bool empty_approx() const noexcept { return size_approx() == 0; }

  // Pushes refused because the ring was full, since construction. Safe from any thread.
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::size_t kMask = Capacity - 1;

  // Consumer's line: its index, and its cached copy of the producer's index.
  alignas(kCacheLineBytes) std::atomic<std::size_t> head_{0};
  std::size_t tail_cache_ = 0;
  // Producer's line: its index, its cached copy of the consumer's index, and its drop counter
  // (written only by the producer, hence load + store rather than a locked fetch_add).
  alignas(kCacheLineBytes) std::atomic<std::size_t> tail_{0};
  std::size_t head_cache_ = 0;
  std::atomic<std::uint64_t> dropped_{0};
  // Ring storage, on its own lines.
  alignas(kCacheLineBytes) std::array<T, Capacity> slots_{};
};

}  // namespace armrehab::rt
