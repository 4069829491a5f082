// Cost of the rt primitives: SPSC push/pop (one thread, and producer/consumer on two threads),
// seqlock store/load, lateness histogram record and percentile.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "armrehab/rt/lateness_histogram.hpp"
#include "armrehab/rt/seqlock.hpp"
#include "armrehab/rt/spsc_queue.hpp"

namespace {

using armrehab::rt::LatenessHistogram;
using armrehab::rt::Seqlock;
using armrehab::rt::SpscQueue;

struct Sample {
  std::uint64_t seq;
  double q[4];
  double tau[4];
};

// One push and one pop on the same thread (uncontended cost of the pair).
void BM_SpscPushPop(benchmark::State& state) {
  auto queue = std::make_unique<SpscQueue<Sample, 1024>>();
  Sample s{};
  for (auto _ : state) {
    queue->try_push(s);
    queue->try_pop(s);
    benchmark::DoNotOptimize(s);
    ++s.seq;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SpscPushPop);

// Thread 0 pushes, thread 1 pops, concurrently; a refused push or empty pop still counts as one op.
SpscQueue<Sample, 1024>* g_shared_queue = nullptr;
void BM_SpscTwoThreads(benchmark::State& state) {
  if (state.thread_index() == 0) g_shared_queue = new SpscQueue<Sample, 1024>();
  Sample s{};
  std::int64_t done = 0;
  for (auto _ : state) {
    if (state.thread_index() == 0) {
      done += g_shared_queue->try_push(s) ? 1 : 0;
      ++s.seq;
    } else {
      done += g_shared_queue->try_pop(s) ? 1 : 0;
    }
  }
  state.counters["succeeded"] = benchmark::Counter(static_cast<double>(done), benchmark::Counter::kIsRate);
  if (state.thread_index() == 0) {
    state.counters["dropped"] = static_cast<double>(g_shared_queue->dropped());
  }
  state.SetItemsProcessed(state.iterations());
  if (state.thread_index() == 0) {
    delete g_shared_queue;
    g_shared_queue = nullptr;
  }
}
BENCHMARK(BM_SpscTwoThreads)->Threads(2)->UseRealTime();

// Writer store and reader try_load of a 72-byte sample, uncontended.
void BM_SeqlockStoreLoad(benchmark::State& state) {
  Seqlock<Sample> lock;
  Sample s{};
  for (auto _ : state) {
    lock.store(s);
    lock.try_load(s);
    benchmark::DoNotOptimize(s);
    ++s.seq;
  }
}
BENCHMARK(BM_SeqlockStoreLoad);

// record() of log-normal lateness values (precomputed, cycled).
void BM_HistogramRecord(benchmark::State& state) {
  std::mt19937_64 rng(1);
  std::lognormal_distribution<double> lognormal(10.0, 2.0);
  std::vector<std::int64_t> values(4096);
  for (auto& v : values) v = static_cast<std::int64_t>(lognormal(rng));
  auto h = std::make_unique<LatenessHistogram>();
  std::size_t i = 0;
  for (auto _ : state) {
    h->record(values[i++ & 4095]);
  }
  benchmark::DoNotOptimize(h->count());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HistogramRecord);

// percentile(99.9) over a full histogram (linear scan of the bins).
void BM_HistogramPercentile(benchmark::State& state) {
  std::mt19937_64 rng(2);
  std::lognormal_distribution<double> lognormal(10.0, 2.0);
  auto h = std::make_unique<LatenessHistogram>();
  for (int i = 0; i < 100000; ++i) h->record(static_cast<std::int64_t>(lognormal(rng)));
  for (auto _ : state) benchmark::DoNotOptimize(h->percentile(99.9));
}
BENCHMARK(BM_HistogramPercentile);

}  // namespace

BENCHMARK_MAIN();
