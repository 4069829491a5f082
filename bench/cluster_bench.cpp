// The MPI coordinator's capacity (docs/cluster.md): what rank 0 does per trial it receives,
// decode the message and commit it to the study store in one transaction, on a real AAN trial
// (the first trial of the first AAN job). Read trials/s (items_per_second) and bytes per trial.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <mutex>
#include <unistd.h>

#include "armrehab/cluster/trial_codec.hpp"
#include "armrehab/protocol/study_plan.hpp"
#include "armrehab/store/study_sink.hpp"

namespace {

using namespace armrehab;

// Keeps the first trial a job commits, then asks the job to stop.
class FirstTrial final : public protocol::ResultSink {
 public:
  explicit FirstTrial(std::atomic<bool>& stop) : stop_(stop) {}
  std::vector<int> open_job(const protocol::Job&) override { return {}; }
  std::optional<protocol::GainState> resume_gains(const protocol::Job&) override { return std::nullopt; }
  void commit(const protocol::Job&, const protocol::TrialOutput& t) override {
    if (!trial) trial = t;
    stop_.store(true);
  }
  std::optional<protocol::TrialOutput> trial;

 private:
  std::atomic<bool>& stop_;
};

struct Sample {
  protocol::StudyPlan plan;
  protocol::TrialOutput trial;
};

const Sample& sample(const std::string& study) {
  static std::map<std::string, Sample> cache;
  static std::mutex m;
  std::lock_guard<std::mutex> lock(m);
  if (auto it = cache.find(study); it != cache.end()) return it->second;
  Sample s;
  s.plan = protocol::plan_study(study, {"", 1, 1, false});
  std::atomic<bool> stop{false};
  std::atomic<long> done{0};
  FirstTrial sink(stop);
  protocol::JobContext ctx(s.plan.jobs.front(), sink, {}, std::nullopt, done, stop);
  s.plan.job(s.plan.jobs.front(), ctx);
  s.trial = *sink.trial;
  return cache[study] = s;
}

void BM_EncodeDecode(benchmark::State& state, const std::string& study) {
  const Sample& s = sample(study);
  size_t bytes = 0;
  for (auto _ : state) {
    const cluster::Bytes b = cluster::encode(cluster::TrialMessage{0, s.trial});
    bytes = b.size();
    benchmark::DoNotOptimize(cluster::decode_trial(b));
  }
  state.counters["bytes_per_trial"] = static_cast<double>(bytes);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(BM_EncodeDecode, aan, std::string("aan"));
BENCHMARK_CAPTURE(BM_EncodeDecode, transparency, std::string("transparency"));
BENCHMARK_CAPTURE(BM_EncodeDecode, interaction, std::string("interaction"));
BENCHMARK_CAPTURE(BM_EncodeDecode, arm_support, std::string("arm-support"));

// Decode and commit, as rank 0 does for every trial; 40 trials per session as in the AAN study.
void BM_CoordinatorIngest(benchmark::State& state, const std::string& study) {
  const Sample& s = sample(study);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("armrehab_cluster_bench_" + std::to_string(::getpid()) + ".db")).string();
  std::filesystem::remove(path);
  const cluster::Bytes b = cluster::encode(cluster::TrialMessage{0, s.trial});
  {
    store::StudyStore st(path);
    store::StudySink sink(st, {s.plan.name, s.plan.config_yaml, "bench", s.plan.subjects});
    protocol::Job job = s.plan.jobs.front();
    long n = 0;
    for (auto _ : state) {
      if (n % 40 == 0) {
        job.key = "bench/" + std::to_string(n / 40);
        sink.open_job(job);
      }
      cluster::TrialMessage m = cluster::decode_trial(b);
      m.trial.index = static_cast<int>(n % 40) + 1;
      sink.commit(job, m.trial);
      ++n;
    }
  }
  std::filesystem::remove(path);
  std::filesystem::remove(path + "-wal");
  std::filesystem::remove(path + "-shm");
  state.counters["bytes_per_trial"] = static_cast<double>(b.size());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(BM_CoordinatorIngest, aan, std::string("aan"))->UseRealTime()->MinTime(2.0);
BENCHMARK_CAPTURE(BM_CoordinatorIngest, transparency, std::string("transparency"))->UseRealTime()->MinTime(2.0);
BENCHMARK_CAPTURE(BM_CoordinatorIngest, interaction, std::string("interaction"))->UseRealTime()->MinTime(2.0);
BENCHMARK_CAPTURE(BM_CoordinatorIngest, arm_support, std::string("arm-support"))->UseRealTime()->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
