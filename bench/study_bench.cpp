// The transparency study's cost: one subject, one repetition of the six targets, per condition
// (seconds per 2 s trial: free arm, EMU at 10 kHz, ABLE at 1 kHz). The full study is 5 subjects x
// 60 trials x 3 conditions: multiply the per-trial figures by 300 each, divided by the workers'
// speed-up (bench/runner_bench.cpp, BM_RunnerTransparency).
#include <benchmark/benchmark.h>

#include <algorithm>

#include "armrehab/protocol/transparency_study.hpp"

namespace {

using namespace armrehab::protocol;

class NullSink final : public ResultSink {
 public:
  std::vector<int> open_job(const Job&) override { return {}; }
  std::optional<GainState> resume_gains(const Job&) override { return std::nullopt; }
  void commit(const Job&, const TrialOutput&) override {}
};

const char* kConditions[] = {"free", "emu", "exoskeleton"};

void BM_TransparencyCondition(benchmark::State& state) {
  const TransparencyStudy s = load_transparency_study("", 1, 1);
  std::vector<Job> jobs = transparency_jobs(s);
  const std::string cond = kConditions[state.range(0)];
  std::erase_if(jobs, [&](const Job& j) { return j.condition != cond; });
  RunnerOptions o;
  o.workers = 1;
  o.progress = false;
  for (auto _ : state) {
    NullSink sink;
    const RunReport r = run_jobs(jobs, transparency_job(s), sink, o);
    benchmark::DoNotOptimize(r.trials_done);
  }
  state.SetLabel(cond);
  state.counters["s_per_trial"] =
      benchmark::Counter(static_cast<double>(s.targets.size()), benchmark::Counter::kIsIterationInvariantRate |
                                                                  benchmark::Counter::kInvert);
}
BENCHMARK(BM_TransparencyCondition)->DenseRange(0, 2)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
