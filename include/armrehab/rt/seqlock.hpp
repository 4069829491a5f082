#pragma once
// Single-writer, many-reader sequence lock for a small trivially copyable value (a state sample,
// a setpoint). The writer never waits; a reader retries if it raced a write.
//
// Memory-order pattern (H.-J. Boehm, "Can seqlocks get along with programming language memory
// models?", MSPC 2012, fig. 6 and 7):
//   writer:  s = seq (relaxed); seq = s + 1 (relaxed); fence(release);
//            data words = new (relaxed); seq = s + 2 (release)
//   reader:  s0 = seq (acquire); data words (relaxed); fence(acquire); s1 = seq (relaxed);
//            valid iff s0 == s1 and s0 is even
// Data-race freedom: the value is kept as an array of std::atomic<uint64_t> words, written and
// read with relaxed atomic operations, and converted to and from T with std::memcpy on private
// copies. Concurrent access is therefore only ever to atomics (no undefined behaviour; Thread-
// Sanitizer reports no race, though it does not model the fences), and a torn copy is never
// returned because the sequence check rejects it before the memcpy into the caller's T. std::atomic_ref<T> was not used because it is not
// lock-free for T larger than 16 bytes; a whole-T memcpy between the fences would be a data race.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "armrehab/rt/realtime.hpp"
#include "armrehab/rt/spsc_queue.hpp"

namespace armrehab::rt {

template <typename T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>, "Seqlock: T must be trivially copyable");
  static_assert(std::atomic<std::uint64_t>::is_always_lock_free,
                "Seqlock: needs lock-free 64-bit atomics");

 public:
  // Holds the all-zero bit pattern until the first store.
  Seqlock() = default;
  explicit Seqlock(const T& initial) noexcept { store(initial); }
  Seqlock(const Seqlock&) = delete;
  Seqlock& operator=(const Seqlock&) = delete;

  // Writer only (one thread). Wait-free: two sequence stores and kWords relaxed stores.
  void store(const T& value) noexcept {
    // Private word image of value (the tail bytes of the last word stay zero).
    std::uint64_t words[kWords] = {};
    std::memcpy(words, &value, sizeof(T));
    // Odd sequence: a write is in progress; the fence keeps the data stores after it.
    const std::uint64_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    // Publish the words, then the even sequence (release: readers seeing s + 2 see the words).
    for (std::size_t i = 0; i < kWords; ++i) data_[i].store(words[i], std::memory_order_relaxed);
    seq_.store(s + 2, std::memory_order_release);
  }

  // Any thread. One attempt: true and out = the last stored value, or false (out untouched) if a
  // write was in progress or completed during the copy.
  bool try_load(T& out) const noexcept {
    // Even sequence before the copy, else a write is in progress.
    const std::uint64_t s0 = seq_.load(std::memory_order_acquire);
    if (s0 & 1U) return false;
    // Copy the words; the acquire fence keeps the copy before the second sequence load.
    std::uint64_t words[kWords];
    for (std::size_t i = 0; i < kWords; ++i) words[i] = data_[i].load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    // Unchanged sequence: no write overlapped the copy, so the words form one stored value.
    if (seq_.load(std::memory_order_relaxed) != s0) return false;
    std::memcpy(&out, words, sizeof(T));
    return true;
  }

  // Any thread. Retries try_load until it succeeds (bounded by the writer's store time unless the
  // writer is preempted mid-store). Not for a real-time thread that must not spin on another one.
  T load() const noexcept {
    static_assert(std::is_default_constructible_v<T>, "Seqlock::load: T must be default constructible");
    T out;
    while (!try_load(out)) cpu_relax();
    return out;
  }

  // Number of completed stores, from any thread.
  std::uint64_t version() const noexcept { return seq_.load(std::memory_order_acquire) / 2; }

 private:
  static constexpr std::size_t kWords = (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);

  // Sequence on its own line (readers poll it), then the data words.
  alignas(kCacheLineBytes) std::atomic<std::uint64_t> seq_{0};
  alignas(kCacheLineBytes) std::atomic<std::uint64_t> data_[kWords] = {};
};

}  // namespace armrehab::rt
