#pragma once
// The experiment runner: a study's independent jobs (subject x condition) on N worker threads.
// Each job carries its own seed, so results do not depend on N. Completed trials are kept and
// skipped on a rerun; adapted gains resume from the sink. SIGINT and SIGTERM stop the run cleanly:
// jobs finish no new trial, what has finished is committed, nothing partial is written.

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "armrehab/control/controller.hpp"
#include "armrehab/safety/supervisor.hpp"

namespace armrehab::protocol {

struct Job {
  std::string key;          // unique within the study, e.g. "S1/EEB"
  int subject = 0;          // index of the study's subject
  std::string condition;
  std::string robot;        // "able", "emu" or "none", for the record
  std::string controller;   // for the record
  std::uint64_t seed = 0;   // the job's own seed
  int trials = 1;           // trials 1..trials
};

// A claim of a paper checked against a study's results.
struct ClaimCheck {
  std::string id, statement, source, value;
  bool holds = false;
};

// A seed for a job from the study seed and the job's coordinates (SplitMix64 mixing), so that
// each job's randomness is its own whatever the order or the number of workers.
std::uint64_t job_seed(std::uint64_t study_seed, std::uint64_t a, std::uint64_t b = 0);

// One job per subject and condition, in that order, keyed "SUBJECT/CONDITION" and seeded by
// job_seed(study_seed, subject, condition); robot_and_controller names each condition's robot and
// controller for the record.
std::vector<Job> subject_condition_jobs(
    std::uint64_t study_seed, const std::vector<std::string>& subject_names,
    const std::vector<std::string>& conditions, int trials,
    const std::function<std::pair<std::string, std::string>(const std::string&)>& robot_and_controller);

struct SignalData {
  std::string channel, unit;
  double rate_hz = 0;
  std::vector<double> samples;
};

// Controller state carried from trial to trial (adapted gains).
struct GainState {
  std::vector<double> kp, kd;
  int trial_index = 0;  // the trial after which it was stored
};

struct TrialOutput {
  int index = 0;  // 1-based
  std::string phase;
  double t_start = 0, t_end = 0;  // [s]
  bool aborted = false;
  std::map<std::string, double> metrics;
  std::vector<SignalData> signals;
  std::vector<safety::SafetyEvent> events;
  std::vector<control::ControllerNotice> notices;  // stored with the events (docs/data.md)
  std::optional<GainState> gains;  // state after the trial, if the controller adapts
};

// Where results go (the study store implements it). Called from worker threads.
class ResultSink {
 public:
  virtual ~ResultSink() = default;
  // Records the job (subject, session) if new; returns the indices of its complete trials.
  virtual std::vector<int> open_job(const Job& job) = 0;
  // The gains to resume from, if the job (or the subject's earlier sessions) stored any.
  virtual std::optional<GainState> resume_gains(const Job& job) = 0;
  // Writes one finished trial, atomically.
  virtual void commit(const Job& job, const TrialOutput& trial) = 0;
};

class JobContext {
 public:
  JobContext(const Job& job, ResultSink& sink, std::vector<int> completed,
             std::optional<GainState> resume, std::atomic<long>& done, const std::atomic<bool>& stop);
  // True once the run is being stopped: start no new trial.
  bool stop_requested() const { return stop_.load(std::memory_order_relaxed); }
  bool is_completed(int index) const;
  const std::optional<GainState>& resume() const { return resume_; }
  void commit(const TrialOutput& trial);

 private:
  const Job& job_;
  ResultSink& sink_;
  std::vector<int> completed_;
  std::optional<GainState> resume_;
  std::atomic<long>& done_;
  const std::atomic<bool>& stop_;
};

// A study's job: runs its trials in order, skipping completed ones, committing each.
using JobFunction = std::function<void(const Job&, JobContext&)>;

struct RunnerOptions {
  int workers = 0;            // 0: the number of cores
  bool progress = true;       // progress bar on a terminal, plain lines otherwise
  std::FILE* out = stderr;    // where progress goes
};

struct RunReport {
  int jobs = 0;
  long trials_total = 0;
  long trials_skipped = 0;    // already complete before this run
  long trials_done = 0;       // committed by this run
  bool interrupted = false;
  double wall_s = 0;
  std::vector<std::string> errors;  // one per failed job ("KEY: message")
};

// Throws std::invalid_argument on duplicate job keys or a bad worker count.
RunReport run_jobs(const std::vector<Job>& jobs, const JobFunction& fn, ResultSink& sink,
                   const RunnerOptions& options);

// Asks a running run_jobs() to stop, as SIGINT does.
void request_stop();

}  // namespace armrehab::protocol
