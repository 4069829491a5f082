// The process that tests/store/crash_test.cpp kills with SIGKILL: a multi-trial run that resumes
// from the store. Usage: store_crash_writer STUDY.db TRIAL_MS
// It adapts gains trial by trial (crash_model.hpp), resumes from the stored controller state,
// skips completed trials, and commits each trial with the state after it. On stdout, each line
// flushed at once so that the test sees it even after a kill:
//   resume K KP... KD...   the last complete trial and the stored gains, as hex bit patterns
//   commit k               about to call commit_trial for trial k
//   done k US              commit_trial returned after US microseconds
// Exit codes: 0 all trials done, 1 an error, 2 usage, 3 the store is inconsistent.
#include <bit>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "crash_model.hpp"

namespace {

using namespace armrehab::store;

void print_bits(const std::vector<double>& v) {
  for (double d : v) std::printf(" %016" PRIx64, std::bit_cast<std::uint64_t>(d));
}

int run(const std::string& path, int trial_ms) {
  StudyStore store(path);
  SubjectRecord subject{0, crash::kSubject, 70.0, 1.75, R"({"impairment": "none"})"};
  const std::int64_t subject_id = store.ensure_subject(subject);
  SessionRecord session;
  session.subject_id = subject_id;
  session.job_key = crash::kJobKey;
  session.robot = crash::kRobot;
  session.controller = crash::kStrategy;
  session.condition = "crash";
  session.config_yaml = "trials: 200\n";
  session.software_version = "test";
  session.seed = 7;
  const std::int64_t session_id = store.ensure_session(session);

  // Resume: the complete trials must be 1..K and the stored state the one written with trial K.
  const std::vector<int> done = store.completed_indices(session_id);
  const int last = done.empty() ? 0 : done.back();
  for (int i = 0; i < static_cast<int>(done.size()); ++i) {
    if (done[i] != i + 1) {
      std::fprintf(stderr, "crash writer: complete trials are not 1..%d\n", last);
      return 3;
    }
  }
  crash::Gains g = crash::initial_gains();
  const auto state = store.controller_state(subject_id, crash::kRobot, crash::kStrategy);
  if ((state ? state->trial_index : 0) != last) {
    std::fprintf(stderr, "crash writer: stored state is of trial %d, last complete trial is %d\n",
                 state ? state->trial_index : 0, last);
    return 3;
  }
  if (state) g = {state->kp, state->kd};
  std::printf("resume %d", last);
  print_bits(g.kp);
  print_bits(g.kd);
  std::printf("\n");
  std::fflush(stdout);

  for (int k = last + 1; k <= crash::kTrials; ++k) {
    // The trial runs, then its result is committed with the adapted gains.
    std::this_thread::sleep_for(std::chrono::milliseconds(trial_ms));
    g = crash::next_gains(g, k);
    const TrialRecord trial = crash::make_trial(session_id, k, g);
    const ControllerState next{subject_id, crash::kRobot, crash::kStrategy, g.kp, g.kd, k, session_id};
    std::printf("commit %d\n", k);
    std::fflush(stdout);
    const auto t0 = std::chrono::steady_clock::now();
    store.commit_trial(trial, &next);
    const auto us = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0);
    std::printf("done %d %lld\n", k, static_cast<long long>(us.count()));
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: store_crash_writer STUDY.db TRIAL_MS\n");
    return 2;
  }
  try {
    return run(argv[1], std::atoi(argv[2]));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crash writer: %s\n", e.what());
    return 1;
  }
}
