#pragma once
// The runner's ResultSink on a StudyStore: each job becomes a session of its subject, each
// finished trial one transaction with its signals, events and adapted gains. Thread-safe: the
// workers share one connection behind a mutex (a trial's simulation takes far longer than its
// write).

#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "armrehab/protocol/runner.hpp"
#include "armrehab/protocol/subjects.hpp"
#include "armrehab/store/study_store.hpp"

namespace armrehab::store {

struct StudyInfo {
  std::string name;                 // the study's name, stored in meta
  std::string config_yaml;          // snapshot stored with every session
  std::string software_version;
  std::vector<protocol::SubjectSpec> subjects;  // indexed by Job::subject
  // The sessions' hardware (protocol::identity of the study's StudyHardware): "sim" or e.g.
  // "canopen, bus sim". Kept in meta "hardware" (absent = sim); the sink refuses a store whose
  // sessions ran on other hardware, so that one store never mixes the two.
  std::string hardware = "sim";
};

// controller_state rows are keyed by (subject, robot, strategy = the job's condition). A job
// resumes only from gains stored by its own session: a study's trial 1 starts from the
// protocol's initial gains. A patient's later session can still read the last gains with
// StudyStore::controller_state().

class StudySink final : public protocol::ResultSink {
 public:
  // Throws std::runtime_error in one line when the store's sessions ran on other hardware.
  StudySink(StudyStore& store, StudyInfo info);
  std::vector<int> open_job(const protocol::Job& job) override;
  std::optional<protocol::GainState> resume_gains(const protocol::Job& job) override;
  void commit(const protocol::Job& job, const protocol::TrialOutput& trial) override;

 private:
  // Ids from the store, looked up (or added) once per subject and job.
  std::int64_t subject_id(const protocol::Job& job);
  std::int64_t session_id(const protocol::Job& job);

  StudyStore& store_;
  StudyInfo info_;
  std::mutex mutex_;
  std::map<int, std::int64_t> subject_ids_;          // by Job::subject
  std::map<std::string, std::int64_t> session_ids_;  // by Job::key
};

// Converts the runner's claims to the store's.
std::vector<Claim> to_claims(const std::vector<protocol::ClaimCheck>& checks);

}  // namespace armrehab::store
