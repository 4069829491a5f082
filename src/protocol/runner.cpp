#include "armrehab/protocol/runner.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <tuple>

namespace armrehab::protocol {
namespace {

// The one piece of process state the runner needs: a signal handler can only reach a global.
std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) { g_stop.store(true); }

std::string duration_text(double s) {
  if (!(s >= 0) || s > 1e7) return "--";
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  if (t >= 3600) {
    std::snprintf(buf, sizeof(buf), "%ldh%02ldm", t / 3600, (t % 3600) / 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%ldm%02lds", t / 60, t % 60);
  }
  return buf;
}

}  // namespace

void request_stop() { g_stop.store(true); }

std::uint64_t job_seed(std::uint64_t study_seed, std::uint64_t a, std::uint64_t b) {
  std::uint64_t x = study_seed ^ (a * 0x9E3779B97F4A7C15ull) ^ (b * 0xC2B2AE3D27D4EB4Full);
  // SplitMix64 finaliser.
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::vector<Job> subject_condition_jobs(
    std::uint64_t study_seed, const std::vector<std::string>& subject_names,
    const std::vector<std::string>& conditions, int trials,
    const std::function<std::pair<std::string, std::string>(const std::string&)>& robot_and_controller) {
  std::vector<Job> jobs;
  for (size_t i = 0; i < subject_names.size(); ++i) {
    for (size_t c = 0; c < conditions.size(); ++c) {
      Job j;
      j.key = subject_names[i] + "/" + conditions[c];
      j.subject = static_cast<int>(i);
      j.condition = conditions[c];
      std::tie(j.robot, j.controller) = robot_and_controller(conditions[c]);
      j.seed = job_seed(study_seed, i, c);
      j.trials = trials;
      jobs.push_back(j);
    }
  }
  return jobs;
}

JobContext::JobContext(const Job& job, ResultSink& sink, std::vector<int> completed,
                       std::optional<GainState> resume, std::atomic<long>& done,
                       const std::atomic<bool>& stop)
    : job_(job), sink_(sink), completed_(std::move(completed)), resume_(std::move(resume)),
      done_(done), stop_(stop) {}

bool JobContext::is_completed(int index) const {
  return std::find(completed_.begin(), completed_.end(), index) != completed_.end();
}

void JobContext::commit(const TrialOutput& trial) {
  sink_.commit(job_, trial);
  done_.fetch_add(1);
}

RunReport run_jobs(const std::vector<Job>& jobs, const JobFunction& fn, ResultSink& sink,
                   const RunnerOptions& options) {
  std::set<std::string> keys;
  for (const Job& j : jobs) {
    if (!keys.insert(j.key).second) throw std::invalid_argument("runner: duplicate job key " + j.key);
    if (j.trials < 1) throw std::invalid_argument("runner: job " + j.key + " has no trial");
  }
  int workers = options.workers;
  if (workers == 0) workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (workers < 1 || workers > 256) {
    throw std::invalid_argument("runner: workers = " + std::to_string(workers) +
                                " is outside [1, 256] (0 for the number of cores)");
  }

  RunReport report;
  report.jobs = static_cast<int>(jobs.size());
  for (const Job& j : jobs) report.trials_total += j.trials;

  // Open every job first, in order, so that the store's rows do not depend on thread timing.
  std::vector<std::vector<int>> completed(jobs.size());
  std::vector<std::optional<GainState>> resume(jobs.size());
  for (size_t k = 0; k < jobs.size(); ++k) {
    completed[k] = sink.open_job(jobs[k]);
    resume[k] = sink.resume_gains(jobs[k]);
    for (int idx : completed[k]) {
      if (idx >= 1 && idx <= jobs[k].trials) ++report.trials_skipped;
    }
  }

  g_stop.store(false);
  struct sigaction sa {}, old_int{}, old_term{};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

  std::atomic<long> done{0};
  std::atomic<size_t> next{0};
  std::mutex error_mutex;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (;;) {
      if (g_stop.load()) return;
      const size_t k = next.fetch_add(1);
      if (k >= jobs.size()) return;
      try {
        JobContext ctx(jobs[k], sink, completed[k], resume[k], done, g_stop);
        fn(jobs[k], ctx);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        report.errors.push_back(jobs[k].key + ": " + e.what());
      }
    }
  };
  std::vector<std::thread> threads;
  const int n_threads = std::min<int>(workers, static_cast<int>(std::max<size_t>(1, jobs.size())));
  for (int i = 0; i < n_threads; ++i) threads.emplace_back(worker);

  // Progress from this thread while the workers run.
  const bool tty = isatty(fileno(options.out)) != 0;
  const long to_run = report.trials_total - report.trials_skipped;
  long last_reported = -1;
  auto last_line = t0;
  auto print = [&](bool final) {
    const long d = done.load();
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double frac = to_run > 0 ? static_cast<double>(d) / to_run : 1.0;
    const double eta = d > 0 ? el * (to_run - d) / d : -1.0;
    if (tty) {
      const int width = 30;
      const int fill = static_cast<int>(frac * width + 0.5);
      std::fprintf(options.out, "\r[%s%s] %3.0f%%  %ld/%ld trials  elapsed %s  ETA %s   ",
                   std::string(fill, '#').c_str(), std::string(width - fill, '.').c_str(),
                   100 * frac, d, to_run, duration_text(el).c_str(),
                   final ? "0m00s" : duration_text(eta).c_str());
      if (final) std::fprintf(options.out, "\n");
    } else {
      std::fprintf(options.out, "progress: %ld/%ld trials (%.0f%%), elapsed %s, ETA %s\n", d, to_run,
                   100 * frac, duration_text(el).c_str(), final ? "0m00s" : duration_text(eta).c_str());
    }
    std::fflush(options.out);
    last_reported = d;
  };
  if (options.progress && report.trials_skipped > 0) {
    std::fprintf(options.out, "resuming: %ld of %ld trials already complete\n",
                 report.trials_skipped, report.trials_total);
  }
  for (;;) {
    const long d = done.load();
    if (d >= to_run || g_stop.load()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(tty ? 200 : 100));
    const auto now = std::chrono::steady_clock::now();
    // Plain lines: at most one every 10 s or every 10 % of the trials.
    const bool line_due = tty || (d != last_reported &&
                                  (now - last_line > std::chrono::seconds(10) ||
                                   (to_run >= 10 && d / std::max(1L, to_run / 10) !=
                                                      last_reported / std::max(1L, to_run / 10))));
    if (options.progress && line_due) {
      print(false);
      last_line = now;
    }
    // Stop waiting early if every worker has exited (errors).
    if (next.load() >= jobs.size() + threads.size()) break;
  }
  for (auto& t : threads) t.join();
  if (options.progress) print(true);
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);

  report.trials_done = done.load();
  report.interrupted = g_stop.load();
  report.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report.interrupted && options.progress) {
    std::fprintf(options.out, "stopped: %ld trials committed; rerun the same command to resume\n",
                 report.trials_done);
  }
  return report;
}

}  // namespace armrehab::protocol
