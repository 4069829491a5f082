// The runner: results independent of the worker count, resume skips what is complete and
// continues from the stored gains, a stop request ends the run cleanly.
#include <algorithm>
#include <atomic>
#include <map>
#include <random>
#include <mutex>
#include <set>

#include <gtest/gtest.h>

#include "armrehab/protocol/runner.hpp"

namespace armrehab::protocol {
namespace {

// An in-memory sink that records what was committed.
class MemorySink final : public ResultSink {
 public:
  std::vector<int> open_job(const Job& job) override {
    std::lock_guard<std::mutex> l(m_);
    std::vector<int> out;
    for (const auto& [key, t] : trials_) {
      if (key.first == job.key) out.push_back(key.second);
    }
    return out;
  }
  std::optional<GainState> resume_gains(const Job& job) override {
    std::lock_guard<std::mutex> l(m_);
    const auto it = gains_.find(job.key);
    if (it == gains_.end()) return std::nullopt;
    return it->second;
  }
  void commit(const Job& job, const TrialOutput& t) override {
    std::lock_guard<std::mutex> l(m_);
    const bool fresh = trials_.emplace(std::make_pair(job.key, t.index), t).second;
    ASSERT_TRUE(fresh) << "duplicate " << job.key << " " << t.index;
    if (t.gains) gains_[job.key] = *t.gains;
  }
  std::map<std::pair<std::string, int>, TrialOutput> trials_;
  std::map<std::string, GainState> gains_;
  std::mutex m_;
};

std::vector<Job> jobs(int n, int trials) {
  std::vector<Job> out;
  for (int i = 0; i < n; ++i) {
    Job j;
    j.key = "S" + std::to_string(i);
    j.subject = i;
    j.seed = job_seed(42, i);
    j.trials = trials;
    out.push_back(j);
  }
  return out;
}

// A job whose trials depend on its seed and on the gain carried from trial to trial.
JobFunction adaptive(std::atomic<int>* started = nullptr, int stop_after = -1) {
  return [=](const Job& job, JobContext& ctx) {
    double kp = ctx.resume() ? ctx.resume()->kp[0] : 200.0;
    std::mt19937_64 rng(job.seed);
    for (int k = 1; k <= job.trials; ++k) {
      const double noise = std::uniform_real_distribution<double>(0, 1)(rng);
      if (ctx.is_completed(k)) continue;
      if (ctx.stop_requested()) return;
      if (started && started->fetch_add(1) + 1 == stop_after) request_stop();
      kp = std::clamp(kp - 8.0 + 10.0 * noise, 0.0, 300.0);
      TrialOutput t;
      t.index = k;
      t.metrics["kp"] = kp;
      t.metrics["noise"] = noise;
      t.gains = GainState{{kp}, {kp / 30}, k};
      ctx.commit(t);
    }
  };
}

TEST(Runner, ResultsDoNotDependOnTheWorkerCount) {
  RunnerOptions o;
  o.progress = false;
  MemorySink one, two, four;
  o.workers = 1;
  run_jobs(jobs(6, 10), adaptive(), one, o);
  o.workers = 2;
  run_jobs(jobs(6, 10), adaptive(), two, o);
  o.workers = 4;
  run_jobs(jobs(6, 10), adaptive(), four, o);
  ASSERT_EQ(one.trials_.size(), 60u);
  for (const auto& [key, t] : one.trials_) {
    EXPECT_EQ(t.metrics.at("kp"), two.trials_.at(key).metrics.at("kp"));
    EXPECT_EQ(t.metrics.at("kp"), four.trials_.at(key).metrics.at("kp"));
  }
}

TEST(Runner, StopThenResumeGivesTheSameResultsAsOneRun) {
  RunnerOptions o;
  o.progress = false;
  o.workers = 2;
  MemorySink whole, parts;
  run_jobs(jobs(4, 10), adaptive(), whole, o);
  std::atomic<int> started{0};
  const RunReport first = run_jobs(jobs(4, 10), adaptive(&started, 13), parts, o);
  EXPECT_TRUE(first.interrupted);
  EXPECT_LT(parts.trials_.size(), 40u);
  EXPECT_GE(parts.trials_.size(), 12u);
  const RunReport second = run_jobs(jobs(4, 10), adaptive(), parts, o);
  EXPECT_FALSE(second.interrupted);
  EXPECT_EQ(second.trials_skipped, first.trials_done);
  EXPECT_EQ(second.trials_done + second.trials_skipped, 40);
  ASSERT_EQ(parts.trials_.size(), 40u);
  for (const auto& [key, t] : whole.trials_) {
    EXPECT_EQ(t.metrics.at("kp"), parts.trials_.at(key).metrics.at("kp")) << key.first << key.second;
  }
}

TEST(Runner, RejectsDuplicateKeysAndBadWorkerCounts) {
  MemorySink s;
  RunnerOptions o;
  o.progress = false;
  auto j = jobs(2, 1);
  j[1].key = j[0].key;
  EXPECT_THROW(run_jobs(j, adaptive(), s, o), std::invalid_argument);
  o.workers = -1;
  EXPECT_THROW(run_jobs(jobs(2, 1), adaptive(), s, o), std::invalid_argument);
}

TEST(Runner, AFailingJobIsReportedAndTheOthersFinish) {
  MemorySink s;
  RunnerOptions o;
  o.progress = false;
  o.workers = 2;
  const JobFunction fn = [&](const Job& job, JobContext& ctx) {
    if (job.key == "S1") throw std::runtime_error("boom");
    adaptive()(job, ctx);
  };
  const RunReport r = run_jobs(jobs(3, 5), fn, s, o);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_NE(r.errors[0].find("S1: boom"), std::string::npos);
  EXPECT_EQ(s.trials_.size(), 10u);
}

TEST(JobSeed, DiffersAcrossJobsAndIsStable) {
  std::set<std::uint64_t> seen;
  for (int a = 0; a < 20; ++a)
    for (int b = 0; b < 5; ++b) seen.insert(job_seed(7, a, b));
  EXPECT_EQ(seen.size(), 100u);
  EXPECT_EQ(job_seed(7, 3, 1), job_seed(7, 3, 1));
}

}  // namespace
}  // namespace armrehab::protocol
