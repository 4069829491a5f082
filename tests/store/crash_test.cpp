// Crash safety: the writer process (crash_writer.cpp) is killed with SIGKILL at random moments of
// a 200-trial run, 24 times, then run to the end. After each kill the file must open, pass
// PRAGMA integrity_check, hold every trial committed before the kill intact (samples re-derived
// from the trial index and compared bit for bit), hold complete trials 1..K with no gap and no
// partial rows, and hold the gains of trial K; the next run must resume at K + 1 from exactly
// those gains.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cinttypes>
#include <cstring>
#include <functional>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "crash_model.hpp"
#include "store_test_util.hpp"

#ifndef ARMREHAB_CRASH_WRITER
#error "ARMREHAB_CRASH_WRITER must name the store_crash_writer executable"
#endif

extern char** environ;

namespace armrehab::store {
namespace {

using testing::RawDb;
using testing::TempStudyFile;
using Clock = std::chrono::steady_clock;

constexpr int kKills = 24;
constexpr int kTrialMs = 2;  // how long the writer's simulated trial runs before its commit

// The writer as a child process whose stdout is read line by line.
class Writer {
 public:
  Writer(const std::string& db, int trial_ms) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe2 failed");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    const std::string exe = ARMREHAB_CRASH_WRITER, ms = std::to_string(trial_ms);
    char* argv[] = {const_cast<char*>(exe.c_str()), const_cast<char*>(db.c_str()), const_cast<char*>(ms.c_str()),
                    nullptr};
    const int rc = posix_spawn(&pid_, exe.c_str(), &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    fd_ = fds[0];
    if (rc != 0) throw std::runtime_error("cannot start " + exe + ": " + std::strerror(rc));
  }
  ~Writer() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      reap();
    }
    close(fd_);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Reads output until done() holds, the output ends or timeout passes; returns done().
  bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (!done()) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0 || !pump(static_cast<int>(left))) return done();
    }
    return true;
  }

  void kill_now() { kill(pid_, SIGKILL); }

  // Waits for the process to end and reads the rest of its output; returns the wait status.
  int reap() {
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    while (pump(1000)) {
    }
    return status;
  }

  const std::vector<std::string>& lines() const { return lines_; }
  int count(const std::string& word) const {
    return static_cast<int>(std::count_if(lines_.begin(), lines_.end(),
                                          [&](const std::string& l) { return l.rfind(word + " ", 0) == 0; }));
  }
  std::string output() const {
    std::string all;
    for (const auto& l : lines_) all += l + "\n";
    return all + partial_;
  }

 private:
  // Reads what arrives within timeout_ms; false at the end of the output.
  bool pump(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    const int n = poll(&p, 1, timeout_ms);
    if (n <= 0) return n == 0;
    char buf[4096];
    const ssize_t got = read(fd_, buf, sizeof buf);
    if (got <= 0) return false;
    partial_.append(buf, static_cast<std::size_t>(got));
    for (std::size_t nl; (nl = partial_.find('\n')) != std::string::npos;) {
      lines_.push_back(partial_.substr(0, nl));
      partial_.erase(0, nl + 1);
    }
    return true;
  }

  pid_t pid_ = -1;
  int fd_ = -1;
  std::vector<std::string> lines_;
  std::string partial_;
};

std::string bits_text(const crash::Gains& g) {
  std::string s;
  char buf[24];
  for (const auto* v : {&g.kp, &g.kd}) {
    for (double d : *v) {
      std::snprintf(buf, sizeof buf, " %016" PRIx64, std::bit_cast<std::uint64_t>(d));
      s += buf;
    }
  }
  return s;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Checks the file after a kill and returns K, the number of complete trials.
int verify_store(const std::string& path) {
  {
    RawDb raw(path);
    EXPECT_EQ(raw.text("PRAGMA integrity_check"), "ok");
    EXPECT_TRUE(raw.rows("PRAGMA foreign_key_check").empty());
  }
  StudyStore store(path);
  std::int64_t session_id = 0, subject_id = 0;
  for (const auto& s : store.sessions()) {
    if (s.job_key == crash::kJobKey) session_id = s.id, subject_id = s.subject_id;
  }
  RawDb raw(path);
  if (session_id == 0) {
    EXPECT_EQ(raw.count("trials"), 0);
    EXPECT_EQ(raw.count("controller_state"), 0);
    return 0;
  }

  // Complete trials 1..K, nothing else, and no row that belongs to no complete trial.
  const std::vector<int> done = store.completed_indices(session_id);
  const int K = static_cast<int>(done.size());
  for (int i = 0; i < K; ++i) EXPECT_EQ(done[i], i + 1) << "gap or duplicate in the complete trials";
  EXPECT_EQ(raw.count("trials"), K);
  EXPECT_EQ(raw.count("signals"), K * crash::kChannels);
  EXPECT_EQ(raw.count("events"), K);

  // Every trial intact: samples, metrics and event as the writer made them.
  int intact = 0;
  for (const TrialRecord& listed : store.trials(session_id)) {
    const auto t = store.trial(listed.id);
    if (!t) continue;
    const int k = t->index;
    const crash::Gains g = crash::gains_after(k);
    bool ok = t->status == TrialStatus::kComplete && t->signals.size() == crash::kChannels &&
              t->metrics.size() == 2 && t->metrics.at("k") == k &&
              std::bit_cast<std::uint64_t>(t->metrics.at("kp0")) == std::bit_cast<std::uint64_t>(g.kp[0]) &&
              t->events.size() == 1 && t->events[0].value == k && t->events[0].joint == k % 4;
    for (int c = 0; ok && c < crash::kChannels; ++c) {
      const SignalRecord& s = t->signals[c];
      ok = s.channel == "ch" + std::to_string(c) && s.unit == "rad" && s.rate_hz == 1000.0 &&
           same_bits(s.samples, crash::samples(k, c));
    }
    EXPECT_TRUE(ok) << "trial " << k << " is not intact";
    intact += ok ? 1 : 0;
  }
  EXPECT_EQ(intact, K);

  // The stored gains are those of trial K, bit for bit.
  const auto state = store.controller_state(subject_id, crash::kRobot, crash::kStrategy);
  if (K == 0) {
    EXPECT_FALSE(state.has_value());
  } else if (state) {
    const crash::Gains g = crash::gains_after(K);
    EXPECT_EQ(state->trial_index, K);
    EXPECT_TRUE(same_bits(state->kp, g.kp) && same_bits(state->kd, g.kd)) << "stored gains are not trial " << K << "'s";
  } else {
    ADD_FAILURE() << "no controller state after " << K << " trials";
  }
  return K;
}

// The index in the last line starting with word, or 0.
int last_index(const Writer& w, const std::string& word) {
  int k = 0;
  for (const auto& l : w.lines()) {
    if (l.rfind(word + " ", 0) == 0) k = std::stoi(l.substr(word.size() + 1));
  }
  return k;
}

// Checks the run's resume line: it starts after trial K with exactly the gains of trial K.
void expect_resumed_at(const Writer& w, int K) {
  for (const auto& l : w.lines()) {
    if (l.rfind("resume ", 0) == 0) {
      EXPECT_EQ(l, "resume " + std::to_string(K) + bits_text(K == 0 ? crash::initial_gains() : crash::gains_after(K)));
    }
  }
}

TEST(StudyStoreCrash, KillNineAtRandomMomentsLosesNothingCommittedAndResumesExactly) {
  TempStudyFile file("crash");
  std::mt19937_64 rng(20240611);
  std::vector<long> commit_us = {2000};
  int K = 0, in_commit = 0, in_startup = 0, elsewhere = 0;

  for (int run = 0; run < kKills; ++run) {
    ASSERT_LT(K, crash::kTrials - 10) << "the kills left too few trials for the final run";
    Writer w(file.path(), kTrialMs);
    // Three kinds of moment, chosen at random: early (opening, schema, first trials); any point
    // of a trial after r trials; inside commit_trial after r - 1 trials.
    const int kind = static_cast<int>(rng() % 3);
    const int r = 1 + static_cast<int>(rng() % 8);
    std::sort(commit_us.begin(), commit_us.end());
    const long median_commit = commit_us[commit_us.size() / 2];
    if (kind == 0) {
      std::this_thread::sleep_for(std::chrono::microseconds(rng() % 40000));
    } else if (kind == 1) {
      ASSERT_TRUE(w.wait_until([&] { return w.count("done") >= r; }, std::chrono::seconds(20))) << w.output();
      std::this_thread::sleep_for(std::chrono::microseconds(rng() % (kTrialMs * 1000 + median_commit)));
    } else {
      ASSERT_TRUE(w.wait_until([&] { return w.count("commit") >= r; }, std::chrono::seconds(20))) << w.output();
      std::this_thread::sleep_for(std::chrono::microseconds(rng() % (median_commit / 2 + 1)));
    }
    w.kill_now();
    const int status = w.reap();
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the writer ended by itself:\n" << w.output();

    // Where the kill landed: before the resume line, inside commit_trial, or elsewhere in a trial.
    const std::string last_line = w.lines().empty() ? "" : w.lines().back();
    if (w.count("resume") == 0) ++in_startup;
    else if (last_line.rfind("commit ", 0) == 0) ++in_commit;
    else ++elsewhere;
    for (const auto& l : w.lines()) {
      if (l.rfind("done ", 0) == 0) commit_us.push_back(std::stol(l.substr(l.rfind(' ') + 1)));
    }

    expect_resumed_at(w, K);
    const int K_new = verify_store(file.path());
    ASSERT_FALSE(HasFailure()) << "after kill " << run + 1 << ", output:\n" << w.output();
    // Nothing committed is lost, and nothing is there whose commit did not start.
    EXPECT_GE(K_new, K);
    EXPECT_GE(K_new, last_index(w, "done"));
    EXPECT_LE(K_new, std::max(K, last_index(w, "commit")));
    K = K_new;
  }
  std::cout << "[ crash    ] " << kKills << " kills: " << in_startup << " before the resume line, " << in_commit
            << " inside commit_trial, " << elsewhere << " elsewhere; " << K << " trials complete" << std::endl;
  RecordProperty("kills_inside_commit", in_commit);
  EXPECT_GE(in_commit, 1) << "no kill landed inside a transaction";

  // The last run resumes at K + 1 from exactly the stored gains and finishes the 200 trials.
  Writer w(file.path(), 0);
  ASSERT_TRUE(w.wait_until([&] { return w.count("done") >= crash::kTrials - K; }, std::chrono::seconds(60)))
      << w.output();
  const int status = w.reap();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << w.output();
  expect_resumed_at(w, K);
  ASSERT_GE(w.count("commit"), 1);
  EXPECT_EQ(w.lines()[1], "commit " + std::to_string(K + 1));
  EXPECT_EQ(w.count("done"), crash::kTrials - K);
  EXPECT_EQ(verify_store(file.path()), crash::kTrials);

  // The final gains equal a run of 200 trials from scratch that was never interrupted.
  StudyStore store(file.path());
  const auto state = store.controller_state(store.subjects().at(0).id, crash::kRobot, crash::kStrategy);
  ASSERT_TRUE(state.has_value());
  EXPECT_EQ(state->trial_index, crash::kTrials);
  const crash::Gains g = crash::gains_after(crash::kTrials);
  EXPECT_TRUE(same_bits(state->kp, g.kp) && same_bits(state->kd, g.kd));
}

}  // namespace
}  // namespace armrehab::store
