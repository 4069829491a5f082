#include "armrehab/store/study_store.hpp"

#include <sqlite3.h>

#include <bit>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <utility>

#include "codec.hpp"
#include "schema.hpp"
#include "sqlite_statement.hpp"

namespace armrehab::store {
namespace {

using detail::Statement;
using detail::Transaction;

constexpr int kBusyTimeoutMs = 30000;  // a writer waits this long for another to finish

double now_unix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Shortest text that reads back to the same double, for error messages.
std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

const char* status_text(TrialStatus s) { return s == TrialStatus::kComplete ? "complete" : "aborted"; }

TrialStatus status_from_text(const std::string& s) {
  if (s == "complete") return TrialStatus::kComplete;
  if (s == "aborted") return TrialStatus::kAborted;
  throw std::runtime_error("trial status '" + s + "' is not complete or aborted");
}

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

void require_finite(double v, const std::string& name) {
  require(std::isfinite(v), name + " = " + num(v) + " is not finite");
}

// Runs f under the store's mutex; any error becomes a std::runtime_error naming the file and the
// operation. A Transaction inside f has rolled back by the time this rethrows.
template <class F>
auto guarded(std::mutex& mutex, const std::string& path, const std::string& op, F&& f) {
  std::lock_guard<std::mutex> lock(mutex);
  try {
    return f();
  } catch (const std::exception& e) {
    throw std::runtime_error("study store " + path + ": " + op + ": " + e.what());
  }
}

struct DbCloser {
  void operator()(sqlite3* db) const { sqlite3_close_v2(db); }
};
using DbPtr = std::unique_ptr<sqlite3, DbCloser>;

std::string query_text(sqlite3* db, const char* sql) {
  Statement s(db, sql);
  if (!s.step()) throw std::runtime_error(std::string(sql) + " returned nothing");
  return s.column_text(0);
}

// Opens the file, checks what it is before changing anything, then sets the connection up and
// brings the schema to kSchemaVersion in one write transaction.
DbPtr open_study(const std::string& path) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  DbPtr db(raw);
  if (rc != SQLITE_OK) {
    throw std::runtime_error(raw != nullptr ? sqlite3_errmsg(raw) : "out of memory");
  }
  sqlite3_extended_result_codes(db.get(), 1);
  sqlite3_busy_timeout(db.get(), kBusyTimeoutMs);

  // Another application's file, or a newer study, is refused before anything (even the journal
  // mode) is written to it.
  const int app = detail::application_id(db.get());
  if (app != 0 && app != detail::kApplicationId) {
    throw std::runtime_error("application_id " + std::to_string(app) + " is not an armrehab study's");
  }
  detail::check_not_newer(detail::user_version(db.get()));

  // A new file gets 64 KiB pages: a signal's samples fill whole pages, with half the CPU time of
  // 4 KiB pages per trial (bench/store_bench.cpp). An existing file keeps its page size.
  detail::exec(db.get(), "PRAGMA page_size = 65536");
  // WAL: a commit appends to the log and is durable once the log is synced; readers never block
  // the writer. synchronous=FULL syncs the log at every commit, so a committed trial survives a
  // power loss too, not only a killed process.
  const std::string mode = query_text(db.get(), "PRAGMA journal_mode = WAL");
  if (mode != "wal" && !(path == ":memory:" && mode == "memory")) {
    throw std::runtime_error("cannot enable WAL journal mode (got '" + mode + "')");
  }
  detail::exec(db.get(), "PRAGMA synchronous = FULL");
  detail::exec(db.get(), "PRAGMA foreign_keys = ON");

  Transaction tx(db.get());
  detail::create_or_migrate(db.get());
  tx.commit();
  return db;
}

// Opens an existing study for reading only: checks what it is and changes nothing.
DbPtr open_study_read_only(const std::string& path) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr);
  DbPtr db(raw);
  if (rc != SQLITE_OK) {
    throw std::runtime_error(raw != nullptr ? sqlite3_errmsg(raw) : "out of memory");
  }
  sqlite3_extended_result_codes(db.get(), 1);
  sqlite3_busy_timeout(db.get(), kBusyTimeoutMs);
  if (detail::application_id(db.get()) != detail::kApplicationId) {
    throw std::runtime_error("not an armrehab study (application_id " +
                             std::to_string(detail::application_id(db.get())) + ")");
  }
  const int version = detail::user_version(db.get());
  detail::check_not_newer(version);
  if (version != kSchemaVersion) {
    throw std::runtime_error("schema version " + std::to_string(version) +
                             " needs a migration to " + std::to_string(kSchemaVersion) +
                             "; open it once read-write");
  }
  return db;
}

std::vector<EventRecord> load_events(Statement& s, std::int64_t trial_id) {
  s.reset();
  s.bind(1, trial_id);
  std::vector<EventRecord> out;
  while (s.step()) {
    EventRecord e;
    e.t = s.column_double(0);
    e.from = s.column_text(1);
    e.to = s.column_text(2);
    e.cause = s.column_text(3);
    e.joint = static_cast<int>(s.column_int64(4));
    // NULL is how SQLite stores a NaN.
    e.value = s.is_null(5) ? std::nan("") : s.column_double(5);
    e.limit = s.is_null(6) ? std::nan("") : s.column_double(6);
    out.push_back(std::move(e));
  }
  return out;
}

// The signals of a trial; the samples go from the file straight into each vector.
std::vector<SignalRecord> load_signals(Statement& s, detail::BlobReader& blobs, std::int64_t trial_id) {
  s.reset();
  s.bind(1, trial_id);
  std::vector<SignalRecord> out;
  while (s.step()) {
    SignalRecord sig;
    const std::int64_t rowid = s.column_int64(0);
    sig.channel = s.column_text(1);
    sig.unit = s.column_text(2);
    sig.rate_hz = s.column_double(3);
    const std::int64_t n = s.column_int64(4);
    const std::string dtype = s.column_text(5);
    const std::int64_t bytes = s.column_int64(6);
    if (dtype != "float64-le") {
      throw std::runtime_error("signal '" + sig.channel + "' of trial " + std::to_string(trial_id) +
                               " has dtype '" + dtype + "', expected float64-le");
    }
    if (n < 0 || bytes != n * 8) {
      throw std::runtime_error("signal '" + sig.channel + "' of trial " + std::to_string(trial_id) + " has " +
                               std::to_string(bytes) + " bytes for n = " + std::to_string(n));
    }
    sig.samples.resize(static_cast<std::size_t>(n));
    blobs.read(rowid, sig.samples.data(), static_cast<std::size_t>(bytes));
    detail::float64_le_to_native(sig.samples.data(), sig.samples.size());
    out.push_back(std::move(sig));
  }
  return out;
}

constexpr const char* kSelectTrial =
    "SELECT id, session_id, idx, phase, condition, t_start, t_end, status, metrics_json FROM trials ";
constexpr const char* kSelectEvents =
    "SELECT t, from_state, to_state, cause, joint, value, \"limit\" FROM events WHERE trial_id = ? ORDER BY id";
// length(data) of a blob is read from the row header, without loading the samples.
constexpr const char* kSelectSignals =
    "SELECT id, channel, unit, rate_hz, n, dtype, length(data) FROM signals WHERE trial_id = ? ORDER BY id";

TrialRecord read_trial_row(const Statement& s) {
  TrialRecord t;
  t.id = s.column_int64(0);
  t.session_id = s.column_int64(1);
  t.index = static_cast<int>(s.column_int64(2));
  t.phase = s.column_text(3);
  t.condition = s.column_text(4);
  t.t_start = s.column_double(5);
  t.t_end = s.column_double(6);
  t.status = status_from_text(s.column_text(7));
  t.metrics = detail::metrics_from_json(s.column_text(8));
  return t;
}

constexpr const char* kSelectSession =
    "SELECT id, subject_id, job_key, robot, controller, condition, config_yaml, software_version, seed, "
    "created_unix FROM sessions ";

SessionRecord read_session_row(const Statement& s) {
  SessionRecord r;
  r.id = s.column_int64(0);
  r.subject_id = s.column_int64(1);
  r.job_key = s.column_text(2);
  r.robot = s.column_text(3);
  r.controller = s.column_text(4);
  r.condition = s.column_text(5);
  r.config_yaml = s.column_text(6);
  r.software_version = s.column_text(7);
  r.seed = static_cast<std::uint64_t>(s.column_int64(8));  // stored as two's-complement int64
  r.created_unix = s.column_double(9);
  return r;
}

void validate(const TrialRecord& trial, const ControllerState* state) {
  require(trial.session_id > 0, "session_id = " + std::to_string(trial.session_id) + " is outside [1, inf)");
  require(trial.index >= 1, "index = " + std::to_string(trial.index) + " is outside [1, inf)");
  require_finite(trial.t_start, "t_start");
  require_finite(trial.t_end, "t_end");
  require(trial.t_end >= trial.t_start,
          "t_end = " + num(trial.t_end) + " is before t_start = " + num(trial.t_start));
  for (const SignalRecord& s : trial.signals) {
    require(!s.channel.empty(), "a signal has an empty channel name");
    require(std::isfinite(s.rate_hz) && s.rate_hz > 0,
            "signal '" + s.channel + "': rate_hz = " + num(s.rate_hz) + " is outside (0, inf)");
  }
  for (std::size_t i = 0; i < trial.events.size(); ++i) {
    require_finite(trial.events[i].t, "events[" + std::to_string(i) + "].t");
  }
  if (state != nullptr) {
    require(!state->robot.empty() && !state->strategy.empty(), "controller state needs a robot and a strategy");
    for (std::size_t i = 0; i < state->kp.size(); ++i) require_finite(state->kp[i], "kp[" + std::to_string(i) + "]");
    for (std::size_t i = 0; i < state->kd.size(); ++i) require_finite(state->kd[i], "kd[" + std::to_string(i) + "]");
    require(state->trial_index >= 0, "controller state trial_index = " + std::to_string(state->trial_index) +
                                         " is outside [0, inf)");
  }
}

}  // namespace

StudyStore::StudyStore(const std::string& path, OpenMode mode) : path_(path) {
  try {
    db_ = (mode == OpenMode::kReadOnly ? open_study_read_only(path) : open_study(path)).release();
  } catch (const std::exception& e) {
    throw std::runtime_error("study store " + path + ": " + e.what());
  }
}

StudyStore::~StudyStore() { sqlite3_close_v2(db_); }

int StudyStore::schema_version() const {
  return guarded(mutex_, path_, "schema_version", [&] { return detail::user_version(db_); });
}

void StudyStore::set_meta(const std::string& key, const std::string& value) {
  guarded(mutex_, path_, "set_meta(" + key + ")", [&] {
    Statement s(db_, "INSERT INTO meta(key, value) VALUES (?, ?) ON CONFLICT(key) DO UPDATE SET value = excluded.value");
    s.bind(1, key).bind(2, value).run();
  });
}

std::optional<std::string> StudyStore::meta(const std::string& key) const {
  return guarded(mutex_, path_, "meta(" + key + ")", [&]() -> std::optional<std::string> {
    Statement s(db_, "SELECT value FROM meta WHERE key = ?");
    s.bind(1, key);
    if (!s.step()) return std::nullopt;
    return s.column_text(0);
  });
}

std::map<std::string, std::string> StudyStore::all_meta() const {
  return guarded(mutex_, path_, "all_meta", [&] {
    Statement s(db_, "SELECT key, value FROM meta ORDER BY key");
    std::map<std::string, std::string> out;
    while (s.step()) out[s.column_text(0)] = s.column_text(1);
    return out;
  });
}

void StudyStore::skip_sync() {
  guarded(mutex_, path_, "skip_sync", [&] { detail::exec(db_, "PRAGMA synchronous = OFF"); });
}

std::int64_t StudyStore::ensure_subject(const SubjectRecord& subject) {
  return guarded(mutex_, path_, "ensure_subject(" + subject.name + ")", [&]() -> std::int64_t {
    require(!subject.name.empty(), "subject name is empty");
    require(std::isfinite(subject.body_mass) && subject.body_mass >= 0,
            "body_mass = " + num(subject.body_mass) + " kg is outside [0, inf)");
    require(std::isfinite(subject.height) && subject.height >= 0,
            "height = " + num(subject.height) + " m is outside [0, inf)");
    const std::string params = subject.parameters_json.empty() ? "{}" : subject.parameters_json;
    detail::check_json_object(params, "parameters_json");

    // Look up and insert in one write transaction, so two processes cannot both insert.
    Transaction tx(db_);
    Statement find(db_, "SELECT id, body_mass, height, parameters_json FROM subjects WHERE name = ?");
    find.bind(1, subject.name);
    if (find.step()) {
      const double mass = find.column_double(1), height = find.column_double(2);
      const std::string stored = find.column_text(3);
      if (mass != subject.body_mass || height != subject.height || !detail::json_equal(stored, params)) {
        throw std::runtime_error("subject '" + subject.name + "' exists with body_mass " + num(mass) +
                                 " kg, height " + num(height) + " m, parameters " + stored + "; given " +
                                 num(subject.body_mass) + " kg, " + num(subject.height) + " m, " + params +
                                 " (a subject is never overwritten)");
      }
      return find.column_int64(0);
    }
    Statement insert(db_, "INSERT INTO subjects(name, body_mass, height, parameters_json) VALUES (?, ?, ?, ?)");
    insert.bind(1, subject.name).bind(2, subject.body_mass).bind(3, subject.height).bind(4, params).run();
    const std::int64_t id = sqlite3_last_insert_rowid(db_);
    tx.commit();
    return id;
  });
}

std::vector<SubjectRecord> StudyStore::subjects() const {
  return guarded(mutex_, path_, "subjects", [&] {
    Statement s(db_, "SELECT id, name, body_mass, height, parameters_json FROM subjects ORDER BY id");
    std::vector<SubjectRecord> out;
    while (s.step()) {
      out.push_back({s.column_int64(0), s.column_text(1), s.column_double(2), s.column_double(3), s.column_text(4)});
    }
    return out;
  });
}

std::int64_t StudyStore::ensure_session(const SessionRecord& session) {
  return guarded(mutex_, path_, "ensure_session(" + session.job_key + ")", [&]() -> std::int64_t {
    require(!session.job_key.empty(), "job_key is empty");
    require_finite(session.created_unix, "created_unix");

    Transaction tx(db_);
    Statement find(db_, (std::string(kSelectSession) + "WHERE job_key = ?").c_str());
    find.bind(1, session.job_key);
    if (find.step()) {
      const SessionRecord r = read_session_row(find);
      if (r.subject_id != session.subject_id || r.robot != session.robot || r.controller != session.controller ||
          r.condition != session.condition || r.seed != session.seed) {
        throw std::runtime_error(
            "session '" + session.job_key + "' exists with subject " + std::to_string(r.subject_id) + ", robot " +
            r.robot + ", controller " + r.controller + ", condition " + r.condition + ", seed " +
            std::to_string(r.seed) + "; given subject " + std::to_string(session.subject_id) + ", robot " +
            session.robot + ", controller " + session.controller + ", condition " + session.condition +
            ", seed " + std::to_string(session.seed) + " (a session is never overwritten)");
      }
      return r.id;
    }
    Statement subject(db_, "SELECT 1 FROM subjects WHERE id = ?");
    subject.bind(1, session.subject_id);
    require(subject.step(), "subject id " + std::to_string(session.subject_id) + " does not exist");

    Statement insert(db_,
                     "INSERT INTO sessions(subject_id, job_key, robot, controller, condition, config_yaml, "
                     "software_version, seed, created_unix) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
    insert.bind(1, session.subject_id)
        .bind(2, session.job_key)
        .bind(3, session.robot)
        .bind(4, session.controller)
        .bind(5, session.condition)
        .bind(6, session.config_yaml)
        .bind(7, session.software_version)
        .bind(8, static_cast<std::int64_t>(session.seed))
        .bind(9, session.created_unix != 0 ? session.created_unix : now_unix())
        .run();
    const std::int64_t id = sqlite3_last_insert_rowid(db_);
    tx.commit();
    return id;
  });
}

std::vector<SessionRecord> StudyStore::sessions() const {
  return guarded(mutex_, path_, "sessions", [&] {
    Statement s(db_, (std::string(kSelectSession) + "ORDER BY id").c_str());
    std::vector<SessionRecord> out;
    while (s.step()) out.push_back(read_session_row(s));
    return out;
  });
}

std::optional<SessionRecord> StudyStore::session(std::int64_t id) const {
  return guarded(mutex_, path_, "session(" + std::to_string(id) + ")", [&]() -> std::optional<SessionRecord> {
    Statement s(db_, (std::string(kSelectSession) + "WHERE id = ?").c_str());
    s.bind(1, id);
    if (!s.step()) return std::nullopt;
    return read_session_row(s);
  });
}

std::int64_t StudyStore::commit_trial(const TrialRecord& trial, const ControllerState* state) {
  const std::string op =
      "commit_trial(session " + std::to_string(trial.session_id) + ", trial " + std::to_string(trial.index) + ")";
  return guarded(mutex_, path_, op, [&]() -> std::int64_t {
    validate(trial, state);
    Transaction tx(db_);

    // The session must exist, and the state must be its subject's.
    Statement session(db_, "SELECT subject_id FROM sessions WHERE id = ?");
    session.bind(1, trial.session_id);
    require(session.step(), "session " + std::to_string(trial.session_id) + " does not exist");
    const std::int64_t subject_id = session.column_int64(0);
    if (state != nullptr && state->subject_id != 0) {
      require(state->subject_id == subject_id, "controller state is for subject " + std::to_string(state->subject_id) +
                                                   ", the session's subject is " + std::to_string(subject_id));
    }

    // A complete trial is never overwritten; an aborted one is replaced (its rows cascade).
    Statement existing(db_, "SELECT id, status FROM trials WHERE session_id = ? AND idx = ?");
    existing.bind(1, trial.session_id).bind(2, trial.index);
    if (existing.step()) {
      if (status_from_text(existing.column_text(1)) == TrialStatus::kComplete) {
        throw std::runtime_error("trial " + std::to_string(trial.index) + " of session " +
                                 std::to_string(trial.session_id) + " is already complete (trial id " +
                                 std::to_string(existing.column_int64(0)) + ")");
      }
      Statement remove(db_, "DELETE FROM trials WHERE id = ?");
      remove.bind(1, existing.column_int64(0)).run();
    }

    Statement insert(db_,
                     "INSERT INTO trials(session_id, idx, phase, condition, t_start, t_end, status, metrics_json) "
                     "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    insert.bind(1, trial.session_id)
        .bind(2, trial.index)
        .bind(3, trial.phase)
        .bind(4, trial.condition)
        .bind(5, trial.t_start)
        .bind(6, trial.t_end)
        .bind(7, std::string(status_text(trial.status)))
        .bind(8, detail::metrics_to_json(trial.metrics))
        .run();
    const std::int64_t trial_id = sqlite3_last_insert_rowid(db_);

    // Samples as little-endian float64: on a little-endian host the vector's bytes already are.
    Statement signal(db_,
                     "INSERT INTO signals(trial_id, channel, unit, rate_hz, n, dtype, data) "
                     "VALUES (?, ?, ?, ?, ?, 'float64-le', ?)");
    std::vector<unsigned char> bytes;
    for (const SignalRecord& s : trial.signals) {
      signal.reset();
      signal.bind(1, trial_id).bind(2, s.channel).bind(3, s.unit).bind(4, s.rate_hz);
      signal.bind(5, static_cast<std::int64_t>(s.samples.size()));
      if constexpr (std::endian::native == std::endian::little) {
        signal.bind_blob(6, s.samples.data(), s.samples.size() * sizeof(double));
      } else {
        bytes = detail::encode_float64_le(s.samples);
        signal.bind_blob(6, bytes.data(), bytes.size());
      }
      signal.run();
    }

    Statement event(db_,
                    "INSERT INTO events(trial_id, t, from_state, to_state, cause, joint, value, \"limit\") "
                    "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    for (const EventRecord& e : trial.events) {
      event.reset();
      event.bind(1, trial_id).bind(2, e.t).bind(3, e.from).bind(4, e.to).bind(5, e.cause).bind(6, e.joint);
      // SQLite has no NaN: it is stored as NULL and read back as NaN.
      if (std::isnan(e.value)) event.bind_null(7); else event.bind(7, e.value);
      if (std::isnan(e.limit)) event.bind_null(8); else event.bind(8, e.limit);
      event.run();
    }

    if (state != nullptr) {
      Statement upsert(db_,
                       "INSERT INTO controller_state(subject_id, robot, strategy, kp_json, kd_json, trial_index, "
                       "session_id, updated_unix) VALUES (?, ?, ?, ?, ?, ?, ?, ?) "
                       "ON CONFLICT(subject_id, robot, strategy) DO UPDATE SET kp_json = excluded.kp_json, "
                       "kd_json = excluded.kd_json, trial_index = excluded.trial_index, "
                       "session_id = excluded.session_id, updated_unix = excluded.updated_unix");
      upsert.bind(1, subject_id)
          .bind(2, state->robot)
          .bind(3, state->strategy)
          .bind(4, detail::array_to_json(state->kp))
          .bind(5, detail::array_to_json(state->kd))
          .bind(6, state->trial_index != 0 ? state->trial_index : trial.index)
          .bind(7, state->session_id != 0 ? state->session_id : trial.session_id)
          .bind(8, now_unix())
          .run();
    }
    tx.commit();
    return trial_id;
  });
}

std::vector<TrialRecord> StudyStore::trials(std::int64_t session_id, bool with_signals) const {
  return guarded(mutex_, path_, "trials(session " + std::to_string(session_id) + ")", [&] {
    // One read transaction, so that the list is a consistent snapshot while a writer commits.
    detail::exec(db_, "BEGIN");
    struct EndRead {
      sqlite3* db;
      ~EndRead() { sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr); }
    } end_read{db_};
    Statement s(db_, (std::string(kSelectTrial) + "WHERE session_id = ? ORDER BY idx").c_str());
    Statement events(db_, kSelectEvents);
    Statement signals(db_, kSelectSignals);
    detail::BlobReader blobs(db_, "signals", "data");
    s.bind(1, session_id);
    std::vector<TrialRecord> out;
    while (s.step()) {
      TrialRecord t = read_trial_row(s);
      t.events = load_events(events, t.id);
      if (with_signals) t.signals = load_signals(signals, blobs, t.id);
      out.push_back(std::move(t));
    }
    return out;
  });
}

std::optional<TrialRecord> StudyStore::trial(std::int64_t trial_id) const {
  return guarded(mutex_, path_, "trial(" + std::to_string(trial_id) + ")", [&]() -> std::optional<TrialRecord> {
    detail::exec(db_, "BEGIN");
    struct EndRead {
      sqlite3* db;
      ~EndRead() { sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr); }
    } end_read{db_};
    Statement s(db_, (std::string(kSelectTrial) + "WHERE id = ?").c_str());
    s.bind(1, trial_id);
    if (!s.step()) return std::nullopt;
    TrialRecord t = read_trial_row(s);
    Statement events(db_, kSelectEvents);
    Statement signals(db_, kSelectSignals);
    detail::BlobReader blobs(db_, "signals", "data");
    t.events = load_events(events, t.id);
    t.signals = load_signals(signals, blobs, t.id);
    return t;
  });
}

std::vector<int> StudyStore::completed_indices(std::int64_t session_id) const {
  return guarded(mutex_, path_, "completed_indices(session " + std::to_string(session_id) + ")", [&] {
    Statement s(db_, "SELECT idx FROM trials WHERE session_id = ? AND status = 'complete' ORDER BY idx");
    s.bind(1, session_id);
    std::vector<int> out;
    while (s.step()) out.push_back(static_cast<int>(s.column_int64(0)));
    return out;
  });
}

std::optional<ControllerState> StudyStore::controller_state(std::int64_t subject_id, const std::string& robot,
                                                            const std::string& strategy) const {
  return guarded(mutex_, path_, "controller_state(subject " + std::to_string(subject_id) + ", " + robot + ", " + strategy + ")",
                 [&]() -> std::optional<ControllerState> {
                   Statement s(db_,
                               "SELECT kp_json, kd_json, trial_index, session_id FROM controller_state "
                               "WHERE subject_id = ? AND robot = ? AND strategy = ?");
                   s.bind(1, subject_id).bind(2, robot).bind(3, strategy);
                   if (!s.step()) return std::nullopt;
                   ControllerState c;
                   c.subject_id = subject_id;
                   c.robot = robot;
                   c.strategy = strategy;
                   c.kp = detail::array_from_json(s.column_text(0));
                   c.kd = detail::array_from_json(s.column_text(1));
                   c.trial_index = static_cast<int>(s.column_int64(2));
                   c.session_id = s.column_int64(3);
                   return c;
                 });
}

void StudyStore::replace_claims(const std::vector<Claim>& claims) {
  guarded(mutex_, path_, "replace_claims", [&] {
    Transaction tx(db_);
    detail::exec(db_, "DELETE FROM claims");
    Statement insert(db_, "INSERT INTO claims(id, statement, source, value, holds) VALUES (?, ?, ?, ?, ?)");
    for (const Claim& c : claims) {
      insert.reset();
      insert.bind(1, c.id).bind(2, c.statement).bind(3, c.source).bind(4, c.value).bind(5, c.holds ? 1 : 0).run();
    }
    tx.commit();
  });
}

std::vector<Claim> StudyStore::claims() const {
  return guarded(mutex_, path_, "claims", [&] {
    // rowid order is the order replace_claims() was given.
    Statement s(db_, "SELECT id, statement, source, value, holds FROM claims ORDER BY rowid");
    std::vector<Claim> out;
    while (s.step()) {
      out.push_back({s.column_text(0), s.column_text(1), s.column_text(2), s.column_text(3), s.column_int64(4) != 0});
    }
    return out;
  });
}

void describe_study(StudyStore& store, const std::string& description,
                    const std::map<std::string, std::string>& units) {
  store.set_meta("description", description);
  for (const auto& [metric, unit] : units) store.set_meta("metric_unit." + metric, unit);
}

void add_wall_time(StudyStore& store, double seconds) {
  const double before = std::atof(store.meta("wall_time_s").value_or("0").c_str());
  store.set_meta("wall_time_s", std::to_string(before + seconds));
}

}  // namespace armrehab::store
