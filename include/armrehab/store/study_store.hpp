#pragma once
// The study store: one SQLite file per study (WAL mode, versioned schema with migrations) that
// records every study the same way, simulated or with a patient. Nothing that completed is lost:
// a trial, its signals, its safety events and the controller state after it are written in one
// transaction when the trial ends, so an interrupted trial leaves no partial rows.
// Schema and reading examples: docs/data.md.

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

struct sqlite3;

namespace armrehab::store {

inline constexpr int kSchemaVersion = 2;

// kReadOnly opens an existing study of the current schema without writing anything to it (no
// pragma, no migration): every writing call then fails with SQLite's "readonly database".
enum class OpenMode { kReadWrite, kReadOnly };

struct SubjectRecord {
  std::int64_t id = 0;          // assigned by the store
  std::string name;             // unique within the study, e.g. "S1"
  double body_mass = 0;         // [kg]
  double height = 0;            // [m]
  std::string parameters_json;  // anthropometrics and impairment parameters, a JSON object
};

struct SessionRecord {
  std::int64_t id = 0;          // assigned by the store
  std::int64_t subject_id = 0;
  std::string job_key;          // unique: identifies the job (subject x condition) for resuming
  std::string robot;            // "able", "emu", "none"
  std::string controller;       // e.g. "aan", "transparent"
  std::string condition;        // e.g. "EEB", "free"
  std::string config_yaml;      // snapshot of the study configuration
  std::string software_version;
  std::uint64_t seed = 0;
  double created_unix = 0;      // [s since epoch]
};

// One channel of one trial. Samples are stored as a blob of little-endian IEEE-754 float64.
struct SignalRecord {
  std::string channel;          // e.g. "q0", "ee_x"
  std::string unit;             // e.g. "rad", "m"
  double rate_hz = 0;           // sample rate
  std::vector<double> samples;
};

struct EventRecord {
  double t = 0;                 // [s] within the trial
  std::string from, to, cause;  // safety states and cause, snake_case
  int joint = -1;
  double value = 0, limit = 0;
};

enum class TrialStatus { kComplete, kAborted };

struct TrialRecord {
  std::int64_t id = 0;          // assigned by the store
  std::int64_t session_id = 0;
  int index = 0;                // 1-based trial index within the session
  std::string phase;            // e.g. "active", "relaxed", "new_coordination"
  std::string condition;
  double t_start = 0, t_end = 0;  // [s] session time
  TrialStatus status = TrialStatus::kComplete;
  std::map<std::string, double> metrics;  // summary metrics
  std::vector<SignalRecord> signals;
  std::vector<EventRecord> events;
};

// Adapted gains of a subject on a robot with a strategy, so a next session resumes from them.
struct ControllerState {
  std::int64_t subject_id = 0;
  std::string robot;
  std::string strategy;
  std::vector<double> kp, kd;
  int trial_index = 0;          // the trial after which they were stored
  std::int64_t session_id = 0;
};

struct Claim {
  std::string id;               // e.g. "aan.1"
  std::string statement;
  std::string source;           // e.g. "seed 000, Fig. 3"
  std::string value;            // our value, as text
  bool holds = false;
};

// One connection to a study file. The calls of one StudyStore are serialized by an internal mutex,
// so worker threads may share it; several StudyStores (threads or processes) on one file also work,
// each write waiting up to the busy timeout for the others.
class StudyStore {
 public:
  // Opens or creates path, sets WAL mode and busy timeout, creates the schema or migrates an
  // older one to kSchemaVersion inside a transaction. Throws std::runtime_error naming the path.
  // With OpenMode::kReadOnly the file must exist, be an armrehab study and have kSchemaVersion.
  explicit StudyStore(const std::string& path, OpenMode mode = OpenMode::kReadWrite);
  ~StudyStore();
  StudyStore(const StudyStore&) = delete;
  StudyStore& operator=(const StudyStore&) = delete;

  int schema_version() const;
  const std::string& path() const { return path_; }

  // Study-level key/value metadata (name, description, created).
  void set_meta(const std::string& key, const std::string& value);
  std::optional<std::string> meta(const std::string& key) const;
  std::map<std::string, std::string> all_meta() const;

  // Commits stop syncing the log to disk (synchronous = OFF): for a file rebuilt from others
  // (`store merge`), which is written under a temporary name and renamed when complete.
  void skip_sync();

  // Returns the id of the subject with this name, adding it if new. A subject that exists with
  // different body data is an error (std::runtime_error): nothing is silently overwritten.
  std::int64_t ensure_subject(const SubjectRecord& subject);
  std::vector<SubjectRecord> subjects() const;

  // Returns the id of the session with this job_key, adding it if new. An existing session with
  // a different robot, controller, condition or seed is an error.
  std::int64_t ensure_session(const SessionRecord& session);
  std::vector<SessionRecord> sessions() const;
  std::optional<SessionRecord> session(std::int64_t id) const;

  // One transaction: the trial row, its signals and events, and (if given) the controller state.
  // A trial index that is already complete in the session is an error (no duplicate, no silent
  // overwrite); an aborted trial with that index is replaced. Returns the trial id. In the state,
  // subject_id, session_id and trial_index left 0 mean the session's subject, the trial's session
  // and the trial's index.
  std::int64_t commit_trial(const TrialRecord& trial, const ControllerState* state = nullptr);

  // Trials of a session, ordered by index; signals are loaded only with with_signals.
  std::vector<TrialRecord> trials(std::int64_t session_id, bool with_signals = false) const;
  std::optional<TrialRecord> trial(std::int64_t trial_id) const;  // with signals and events
  // Indices of the complete trials of a session.
  std::vector<int> completed_indices(std::int64_t session_id) const;

  std::optional<ControllerState> controller_state(std::int64_t subject_id, const std::string& robot,
                                                  const std::string& strategy) const;

  // The claims checked for the study; replace_claims() swaps them all in one transaction.
  void replace_claims(const std::vector<Claim>& claims);
  std::vector<Claim> claims() const;

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
  mutable std::mutex mutex_;  // serializes every call on db_
};

// What every study run writes to its store's meta: the study's description and its metrics'
// units ("metric_unit.<metric>").
void describe_study(StudyStore& store, const std::string& description,
                    const std::map<std::string, std::string>& units);
// Adds a run's wall time [s] to meta "wall_time_s", the sum over every run into the store (the
// report's facts; store merge sums it over the shards).
void add_wall_time(StudyStore& store, double seconds);

// Calls fn(subject name, session, trial) for every complete trial, sessions and trials in the
// store's order.
template <class F>
void for_each_complete_trial(const StudyStore& store, F&& fn) {
  std::map<std::int64_t, std::string> names;
  for (const auto& s : store.subjects()) names[s.id] = s.name;
  for (const auto& session : store.sessions()) {
    for (const auto& t : store.trials(session.id)) {
      if (t.status == TrialStatus::kComplete) fn(names[session.subject_id], session, t);
    }
  }
}

}  // namespace armrehab::store
