#include "armrehab/store/study_store.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "store_test_util.hpp"

namespace armrehab::store {
namespace {

using testing::RawDb;
using testing::TempStudyFile;

// Expects f to throw std::runtime_error whose message contains every one of parts.
template <typename F>
void expect_error(F f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one mentioning " << *parts.begin();
  } catch (const std::runtime_error& e) {
    for (const std::string& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// A subject and a session in a new store; returns {subject id, session id}.
std::pair<std::int64_t, std::int64_t> subject_and_session(StudyStore& store, const std::string& key = "S1/EEB") {
  SubjectRecord subject;
  subject.name = "S1";
  subject.body_mass = 72.5;
  subject.height = 1.78;
  subject.parameters_json = R"({"impairment": {"weakness": 0.3}})";
  const std::int64_t subject_id = store.ensure_subject(subject);
  SessionRecord session;
  session.subject_id = subject_id;
  session.job_key = key;
  session.robot = "able";
  session.controller = "aan";
  session.condition = "EEB";
  session.config_yaml = "trials: 10\n";
  session.software_version = "0.1.0";
  session.seed = 42;
  return {subject_id, store.ensure_session(session)};
}

TrialRecord small_trial(std::int64_t session_id, int index, TrialStatus status = TrialStatus::kComplete) {
  TrialRecord t;
  t.session_id = session_id;
  t.index = index;
  t.phase = "active";
  t.condition = "EEB";
  t.t_start = 10.0 * index;
  t.t_end = 10.0 * index + 8.5;
  t.status = status;
  t.metrics = {{"rmse", 0.01 * index}};
  for (int c = 0; c < 3; ++c) {
    SignalRecord s;
    s.channel = "q" + std::to_string(c);
    s.unit = "rad";
    s.rate_hz = 1000;
    for (int i = 0; i < 50; ++i) s.samples.push_back(index + 0.001 * i + c);
    t.signals.push_back(s);
  }
  t.events.push_back({4.25, "enabled", "protective_stop", "velocity_limit", 1, 2.5, 2.0});
  return t;
}

// ---------------------------------------------------------------------------------------------
// Schema and migrations

TEST(StudyStoreSchema, NewFileHasCurrentVersionWalAndEveryTable) {
  TempStudyFile file("schema_new");
  {
    StudyStore store(file.path());
    EXPECT_EQ(store.schema_version(), kSchemaVersion);
    EXPECT_EQ(store.path(), file.path());
    EXPECT_EQ(store.meta("format"), "armrehab-study");
    store.set_meta("name", "aan");
    store.set_meta("name", "aan-emu");
    EXPECT_EQ(store.meta("name"), "aan-emu");
    EXPECT_EQ(store.meta("missing"), std::nullopt);
  }
  RawDb raw(file.path());
  EXPECT_EQ(raw.text("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(raw.text("PRAGMA user_version"), "2");
  EXPECT_EQ(raw.text("PRAGMA page_size"), "65536");
  EXPECT_EQ(raw.text("PRAGMA application_id"), "1095912786");
  std::set<std::string> tables;
  for (const auto& r : raw.rows("SELECT name FROM sqlite_master WHERE type = 'table'")) tables.insert(r[0]);
  EXPECT_EQ(tables, (std::set<std::string>{"meta", "subjects", "sessions", "trials", "signals", "controller_state",
                                           "events", "claims"}));
  // Reopening a current file changes nothing.
  StudyStore again(file.path());
  EXPECT_EQ(again.schema_version(), kSchemaVersion);
  EXPECT_EQ(again.meta("name"), "aan-emu");
}

// The layout of schema version 1, written here independently of the store's code: no events
// table, and signals without a unit.
constexpr const char* kVersion1 = R"sql(
PRAGMA application_id = 1095912786;
PRAGMA user_version = 1;
CREATE TABLE meta(key TEXT PRIMARY KEY NOT NULL, value TEXT NOT NULL);
CREATE TABLE subjects(id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE, body_mass REAL NOT NULL,
  height REAL NOT NULL, parameters_json TEXT NOT NULL DEFAULT '{}');
CREATE TABLE sessions(id INTEGER PRIMARY KEY, subject_id INTEGER NOT NULL REFERENCES subjects(id),
  job_key TEXT NOT NULL UNIQUE, robot TEXT NOT NULL, controller TEXT NOT NULL, condition TEXT NOT NULL,
  config_yaml TEXT NOT NULL, software_version TEXT NOT NULL, seed INTEGER NOT NULL, created_unix REAL NOT NULL);
CREATE INDEX sessions_subject ON sessions(subject_id);
CREATE TABLE trials(id INTEGER PRIMARY KEY, session_id INTEGER NOT NULL REFERENCES sessions(id),
  idx INTEGER NOT NULL CHECK (idx >= 1), phase TEXT NOT NULL, condition TEXT NOT NULL, t_start REAL NOT NULL,
  t_end REAL NOT NULL, status TEXT NOT NULL CHECK (status IN ('complete', 'aborted')),
  metrics_json TEXT NOT NULL DEFAULT '{}', UNIQUE (session_id, idx));
CREATE TABLE signals(id INTEGER PRIMARY KEY, trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
  channel TEXT NOT NULL, rate_hz REAL NOT NULL CHECK (rate_hz > 0), n INTEGER NOT NULL CHECK (n >= 0),
  dtype TEXT NOT NULL DEFAULT 'float64-le' CHECK (dtype = 'float64-le'),
  data BLOB NOT NULL CHECK (length(data) = 8 * n), UNIQUE (trial_id, channel));
CREATE TABLE controller_state(subject_id INTEGER NOT NULL REFERENCES subjects(id), robot TEXT NOT NULL,
  strategy TEXT NOT NULL, kp_json TEXT NOT NULL, kd_json TEXT NOT NULL, trial_index INTEGER NOT NULL,
  session_id INTEGER NOT NULL REFERENCES sessions(id), updated_unix REAL NOT NULL,
  PRIMARY KEY (subject_id, robot, strategy));
CREATE TABLE claims(id TEXT PRIMARY KEY NOT NULL, statement TEXT NOT NULL, source TEXT NOT NULL,
  value TEXT NOT NULL, holds INTEGER NOT NULL CHECK (holds IN (0, 1)));
INSERT INTO meta VALUES ('format', 'armrehab-study'), ('name', 'old study');
INSERT INTO subjects VALUES (1, 'S7', 64.0, 1.62, '{"weakness": 0.5}');
INSERT INTO sessions VALUES (1, 1, 'S7/free', 'emu', 'transparent', 'free', 'trials: 3', '0.0.9', 99, 1700000000.5);
INSERT INTO trials VALUES (1, 1, 1, 'active', 'free', 0.0, 5.0, 'complete', '{"rmse": 0.125}');
INSERT INTO trials VALUES (2, 1, 2, 'active', 'free', 5.0, 7.0, 'aborted', '{}');
-- 1.5, -0.0 and 2^-1074 as little-endian float64.
INSERT INTO signals VALUES (1, 1, 'q0', 1000.0, 3, 'float64-le',
  X'000000000000F83F00000000000000800100000000000000');
INSERT INTO signals VALUES (2, 2, 'q0', 1000.0, 0, 'float64-le', X'');
INSERT INTO controller_state VALUES (1, 'emu', 'aan', '[30.5, 20.25]', '[1.0, 0.5]', 1, 1, 1700000005.0);
INSERT INTO claims VALUES ('old.1', 'it works', 'Fig. 1', '0.9', 1);
)sql";

// Column layout (name, type, not null, default, primary key) of every table, by PRAGMA table_info.
std::vector<std::vector<std::string>> layout(const RawDb& db) {
  std::vector<std::vector<std::string>> out;
  for (const auto& t : db.rows("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name")) {
    for (auto row : db.rows("PRAGMA table_info(" + t[0] + ")")) {
      row.insert(row.begin(), t[0]);
      out.push_back(row);
    }
    for (auto row : db.rows("PRAGMA foreign_key_list(" + t[0] + ")")) {
      row.insert(row.begin(), t[0] + " fk");
      out.push_back(row);
    }
  }
  return out;
}

TEST(StudyStoreMigration, MigratesVersion1FileKeepingItsData) {
  TempStudyFile old_file("migrate_v1");
  RawDb(old_file.path()).exec(kVersion1);

  StudyStore store(old_file.path());
  EXPECT_EQ(store.schema_version(), 2);
  EXPECT_EQ(store.meta("name"), "old study");
  const auto subjects = store.subjects();
  ASSERT_EQ(subjects.size(), 1u);
  EXPECT_EQ(subjects[0].name, "S7");
  EXPECT_EQ(subjects[0].body_mass, 64.0);
  const auto session = store.session(1);
  ASSERT_TRUE(session.has_value());
  EXPECT_EQ(session->job_key, "S7/free");
  EXPECT_EQ(session->seed, 99u);
  EXPECT_EQ(session->created_unix, 1700000000.5);

  const auto trials = store.trials(1, true);
  ASSERT_EQ(trials.size(), 2u);
  EXPECT_EQ(trials[0].metrics.at("rmse"), 0.125);
  EXPECT_EQ(trials[1].status, TrialStatus::kAborted);
  ASSERT_EQ(trials[0].signals.size(), 1u);
  EXPECT_EQ(trials[0].signals[0].unit, "");  // a unit the old file did not know
  EXPECT_TRUE(same_bits(trials[0].signals[0].samples, {1.5, -0.0, std::numeric_limits<double>::denorm_min()}));
  EXPECT_TRUE(trials[0].events.empty());
  EXPECT_TRUE(trials[1].signals[0].samples.empty());
  EXPECT_EQ(store.completed_indices(1), std::vector<int>{1});

  const auto state = store.controller_state(1, "emu", "aan");
  ASSERT_TRUE(state.has_value());
  EXPECT_EQ(state->kp, (std::vector<double>{30.5, 20.25}));
  EXPECT_EQ(state->trial_index, 1);
  ASSERT_EQ(store.claims().size(), 1u);
  EXPECT_EQ(store.claims()[0].id, "old.1");

  // The migrated file takes what is new in version 2: an aborted trial replaced with units and events.
  TrialRecord t = small_trial(1, 2);
  t.condition = "free";
  store.commit_trial(t);
  const auto replaced = store.trials(1, true);
  ASSERT_EQ(replaced.size(), 2u);
  EXPECT_EQ(replaced[1].signals[0].unit, "rad");
  EXPECT_EQ(replaced[1].events.size(), 1u);

  // Its layout is that of a new file, column for column.
  TempStudyFile new_file("migrate_fresh");
  { StudyStore fresh(new_file.path()); }
  RawDb migrated(old_file.path()), fresh(new_file.path());
  EXPECT_EQ(layout(migrated), layout(fresh));
  EXPECT_EQ(migrated.text("PRAGMA integrity_check"), "ok");
  EXPECT_TRUE(migrated.rows("PRAGMA foreign_key_check").empty());
}

TEST(StudyStoreMigration, FailedMigrationKeepsTheVersion1FileAsItWas) {
  // A migration that fails halfway (a table named signals_v2 is in its way) commits nothing.
  TempStudyFile file("migrate_fail");
  {
    RawDb raw(file.path());
    raw.exec(kVersion1);
    raw.exec("CREATE TABLE signals_v2(x)");
  }
  expect_error([&] { StudyStore store(file.path()); }, {file.path(), "signals_v2"});
  RawDb raw(file.path());
  EXPECT_EQ(raw.text("PRAGMA user_version"), "1");
  EXPECT_EQ(raw.count("signals"), 2);
  EXPECT_TRUE(raw.rows("SELECT name FROM sqlite_master WHERE name = 'events'").empty());
}

TEST(StudyStoreMigration, RefusesNewerVersionWithoutTouchingIt) {
  TempStudyFile file("newer");
  { StudyStore store(file.path()); }
  RawDb(file.path()).exec("PRAGMA user_version = 3");
  expect_error([&] { StudyStore store(file.path()); }, {file.path(), "schema version 3", "newer", "(2)"});
  EXPECT_EQ(RawDb(file.path()).text("PRAGMA user_version"), "3");
}

TEST(StudyStoreMigration, RefusesFilesThatAreNotStudies) {
  TempStudyFile other("other_sqlite");
  RawDb(other.path()).exec("CREATE TABLE t(x)");
  expect_error([&] { StudyStore store(other.path()); }, {other.path(), "not an armrehab study"});

  TempStudyFile foreign("foreign_app");
  RawDb(foreign.path()).exec("PRAGMA application_id = 42; PRAGMA user_version = 7; CREATE TABLE t(x)");
  expect_error([&] { StudyStore store(foreign.path()); }, {foreign.path(), "application_id 42"});

  TempStudyFile text("not_sqlite");
  std::ofstream(text.path()) << "this is not a database, only some text that is long enough to be read\n";
  expect_error([&] { StudyStore store(text.path()); }, {text.path(), "not a database"});

  expect_error([] { StudyStore store("/nonexistent-dir/study.db"); }, {"/nonexistent-dir/study.db"});
}

// ---------------------------------------------------------------------------------------------
// Round trips

// Samples that exercise every kind of binary64: random bit patterns (NaNs with payloads included),
// signed zeros, denormals, the extremes and the infinities.
std::vector<double> awkward_samples(std::mt19937_64& rng, int n) {
  std::vector<double> v = {
      -0.0,
      0.0,
      std::numeric_limits<double>::denorm_min(),
      -std::numeric_limits<double>::denorm_min(),
      std::bit_cast<double>(std::uint64_t{0x000FFFFFFFFFFFFF}),  // largest denormal
      std::numeric_limits<double>::min(),
      std::numeric_limits<double>::max(),
      std::numeric_limits<double>::lowest(),
      std::numeric_limits<double>::infinity(),
      -std::numeric_limits<double>::infinity(),
      std::numeric_limits<double>::epsilon(),
      std::bit_cast<double>(std::uint64_t{0x7FF8000000000000}),  // quiet NaN
      std::bit_cast<double>(std::uint64_t{0xFFF80000DEADBEEF}),  // negative quiet NaN with payload
      std::bit_cast<double>(std::uint64_t{0x7FF0000000000001}),  // signalling NaN
  };
  while (static_cast<int>(v.size()) < n) v.push_back(std::bit_cast<double>(rng()));
  return v;
}

// The little-endian bytes of samples, built by shifts, independently of the store's encoder.
std::vector<unsigned char> le_bytes(const std::vector<double>& samples) {
  std::vector<unsigned char> out;
  for (double d : samples) {
    const auto u = std::bit_cast<std::uint64_t>(d);
    for (int b = 0; b < 8; ++b) out.push_back(static_cast<unsigned char>((u >> (8 * b)) & 0xFF));
  }
  return out;
}

TEST(StudyStoreRoundTrip, SignalsMetricsAndEventsReadBackBitForBit) {
  TempStudyFile file("round_trip");
  std::mt19937_64 rng(20240611);
  TrialRecord t;
  std::int64_t trial_id = 0;
  {
    StudyStore store(file.path());
    const auto [subject_id, session_id] = subject_and_session(store);
    (void)subject_id;
    t.session_id = session_id;
    t.index = 1;
    t.phase = "new_coordination";
    t.condition = "EEB";
    t.t_start = 1.0 / 3.0;
    t.t_end = 1e9 + 0.125;
    const char* units[] = {"rad", "rad/s", "N m", "m"};
    for (int c = 0; c < 8; ++c) {
      t.signals.push_back({"ch" + std::to_string(c), units[c % 4], 1000.0 + c / 7.0, awkward_samples(rng, 5000 + c)});
    }
    t.signals.push_back({"empty", "", 1.0, {}});
    t.metrics = {{"neg_zero", -0.0},
                 {"denorm", std::numeric_limits<double>::denorm_min()},
                 {"max", std::numeric_limits<double>::max()},
                 {"lowest", std::numeric_limits<double>::lowest()},
                 {"third", 1.0 / 3.0},
                 {"big_int", 9007199254740993.0},
                 {"integral", 3.0},
                 {"inf", std::numeric_limits<double>::infinity()},
                 {"minus_inf", -std::numeric_limits<double>::infinity()},
                 {"nan", std::numeric_limits<double>::quiet_NaN()},
                 {"name with \"quotes\" and ü", 0.1}};
    for (int i = 0; i < 200; ++i) {
      double v = std::bit_cast<double>(rng());
      if (std::isfinite(v)) t.metrics[std::to_string(i) + "_random"] = v;
    }
    t.events = {{0.5, "enabled", "protective_stop", "velocity_limit", 2, 3.25, 3.0},
                {0.75, "protective_stop", "fault", "non_finite_sensor", 0, std::nan(""), 0.0},
                {1.0, "fault", "fault", "reset_request", -1, -std::numeric_limits<double>::infinity(), -0.0}};
    trial_id = store.commit_trial(t);
  }

  StudyStore store(file.path());
  const auto back = store.trial(trial_id);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->session_id, t.session_id);
  EXPECT_EQ(back->index, 1);
  EXPECT_EQ(back->phase, "new_coordination");
  EXPECT_EQ(back->status, TrialStatus::kComplete);
  EXPECT_TRUE(same_bits(back->t_start, t.t_start));
  EXPECT_TRUE(same_bits(back->t_end, t.t_end));
  ASSERT_EQ(back->signals.size(), t.signals.size());
  RawDb raw(file.path());
  for (std::size_t c = 0; c < t.signals.size(); ++c) {
    const SignalRecord& a = t.signals[c];
    const SignalRecord& b = back->signals[c];
    EXPECT_EQ(b.channel, a.channel);
    EXPECT_EQ(b.unit, a.unit);
    EXPECT_TRUE(same_bits(b.rate_hz, a.rate_hz));
    EXPECT_TRUE(same_bits(b.samples, a.samples)) << a.channel;
    // The stored bytes are little-endian float64, whatever the host.
    EXPECT_EQ(raw.blob("SELECT data FROM signals WHERE channel = '" + a.channel + "'"), le_bytes(a.samples));
  }
  EXPECT_EQ(raw.text("SELECT DISTINCT dtype FROM signals"), "float64-le");

  ASSERT_EQ(back->metrics.size(), t.metrics.size());
  for (const auto& [name, v] : t.metrics) {
    ASSERT_TRUE(back->metrics.count(name)) << name;
    if (std::isnan(v)) {
      EXPECT_TRUE(std::isnan(back->metrics.at(name))) << name;
    } else {
      EXPECT_TRUE(same_bits(back->metrics.at(name), v)) << name << " " << back->metrics.at(name);
    }
  }
  // JSON has no NaN or infinity: they are the strings of docs/data.md.
  EXPECT_EQ(raw.text("SELECT json_extract(metrics_json, '$.nan') FROM trials"), "NaN");
  EXPECT_EQ(raw.text("SELECT json_extract(metrics_json, '$.minus_inf') FROM trials"), "-Infinity");

  ASSERT_EQ(back->events.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const EventRecord& a = t.events[i];
    const EventRecord& b = back->events[i];
    EXPECT_EQ(b.t, a.t);
    EXPECT_EQ(b.from, a.from);
    EXPECT_EQ(b.to, a.to);
    EXPECT_EQ(b.cause, a.cause);
    EXPECT_EQ(b.joint, a.joint);
    // A REAL column keeps every double but the sign of a zero (SQLite stores a whole REAL as an
    // integer) and a NaN's payload (stored as NULL, read back as NaN); see docs/data.md.
    if (std::isnan(a.value)) EXPECT_TRUE(std::isnan(b.value)); else EXPECT_TRUE(same_bits(b.value, a.value));
    EXPECT_EQ(b.limit, a.limit);
  }

  // trials() gives the same, without signals unless asked.
  const auto listed = store.trials(t.session_id);
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_TRUE(listed[0].signals.empty());
  EXPECT_EQ(listed[0].events.size(), 3u);
  EXPECT_TRUE(same_bits(store.trials(t.session_id, true)[0].signals[3].samples, t.signals[3].samples));
}

TEST(StudyStoreRoundTrip, SubjectsSessionsAndLargeSeedsReadBack) {
  TempStudyFile file("records");
  StudyStore store(file.path());
  const auto [subject_id, session_id] = subject_and_session(store);
  SessionRecord s2;
  s2.subject_id = subject_id;
  s2.job_key = "S1/free";
  s2.robot = "emu";
  s2.controller = "transparent";
  s2.condition = "free";
  s2.seed = std::numeric_limits<std::uint64_t>::max() - 5;  // above 2^63: stored as a negative int64
  s2.created_unix = 1718000000.25;
  const std::int64_t id2 = store.ensure_session(s2);
  EXPECT_NE(id2, session_id);
  const auto sessions = store.sessions();
  ASSERT_EQ(sessions.size(), 2u);
  EXPECT_EQ(sessions[0].config_yaml, "trials: 10\n");
  EXPECT_EQ(sessions[0].software_version, "0.1.0");
  EXPECT_GT(sessions[0].created_unix, 1.6e9);  // filled in with the time of creation
  EXPECT_EQ(sessions[1].seed, s2.seed);
  EXPECT_EQ(sessions[1].created_unix, 1718000000.25);
  EXPECT_EQ(store.ensure_session(s2), id2);
  EXPECT_EQ(store.session(12345), std::nullopt);
  const auto subjects = store.subjects();
  ASSERT_EQ(subjects.size(), 1u);
  EXPECT_EQ(subjects[0].id, subject_id);
  EXPECT_EQ(subjects[0].height, 1.78);
  EXPECT_EQ(subjects[0].parameters_json, R"({"impairment": {"weakness": 0.3}})");
}

// ---------------------------------------------------------------------------------------------
// Trials: no duplicate, no silent overwrite, no partial rows

TEST(StudyStoreTrials, RejectsADuplicateCompleteTrialAndKeepsTheFirst) {
  TempStudyFile file("duplicate");
  StudyStore store(file.path());
  const auto [subject_id, session_id] = subject_and_session(store);
  (void)subject_id;
  const std::int64_t first = store.commit_trial(small_trial(session_id, 1));
  TrialRecord again = small_trial(session_id, 1);
  again.signals[0].samples.assign(10, 99.0);
  expect_error([&] { store.commit_trial(again); }, {file.path(), "trial 1", "already complete"});
  // An aborted trial cannot take a complete one's place either.
  expect_error([&] { store.commit_trial(small_trial(session_id, 1, TrialStatus::kAborted)); }, {"already complete"});
  const auto trials = store.trials(session_id, true);
  ASSERT_EQ(trials.size(), 1u);
  EXPECT_EQ(trials[0].id, first);
  EXPECT_TRUE(same_bits(trials[0].signals[0].samples, small_trial(session_id, 1).signals[0].samples));
  RawDb raw(file.path());
  EXPECT_EQ(raw.count("signals"), 3);
  EXPECT_EQ(raw.count("events"), 1);
}

TEST(StudyStoreTrials, ReplacesAnAbortedTrialWithItsRows) {
  TempStudyFile file("aborted");
  StudyStore store(file.path());
  const auto [subject_id, session_id] = subject_and_session(store);
  (void)subject_id;
  store.commit_trial(small_trial(session_id, 1));
  TrialRecord aborted = small_trial(session_id, 2, TrialStatus::kAborted);
  aborted.signals.push_back({"extra", "N", 100, {1, 2, 3}});
  aborted.events.push_back({1.0, "enabled", "fault", "estop_request", -1, 0, 0});
  store.commit_trial(aborted);
  EXPECT_EQ(store.completed_indices(session_id), std::vector<int>{1});
  // Aborted again, then complete: each replaces the last, leaving no rows of the old one.
  store.commit_trial(aborted);
  TrialRecord complete = small_trial(session_id, 2);
  complete.signals.resize(1);
  complete.events.clear();
  const std::int64_t id = store.commit_trial(complete);
  EXPECT_EQ(store.completed_indices(session_id), (std::vector<int>{1, 2}));
  const auto trials = store.trials(session_id, true);
  ASSERT_EQ(trials.size(), 2u);
  EXPECT_EQ(trials[1].id, id);
  EXPECT_EQ(trials[1].status, TrialStatus::kComplete);
  EXPECT_EQ(trials[1].signals.size(), 1u);
  EXPECT_TRUE(trials[1].events.empty());
  RawDb raw(file.path());
  EXPECT_EQ(raw.count("trials"), 2);
  EXPECT_EQ(raw.count("signals"), 3 + 1);
  EXPECT_EQ(raw.count("events"), 1);
}

TEST(StudyStoreTrials, AFailureMidwayLeavesNoPartialRows) {
  TempStudyFile file("partial");
  StudyStore store(file.path());
  const auto [subject_id, session_id] = subject_and_session(store);
  RawDb raw(file.path());
  auto expect_nothing_written = [&] {
    EXPECT_EQ(raw.count("trials"), 0);
    EXPECT_EQ(raw.count("signals"), 0);
    EXPECT_EQ(raw.count("events"), 0);
    EXPECT_EQ(raw.count("controller_state"), 0);
    EXPECT_TRUE(store.completed_indices(session_id).empty());
  };
  ControllerState state{subject_id, "able", "aan", {1, 2}, {3, 4}, 1, session_id};

  // The third signal repeats the first's channel: SQLite refuses it after two signals went in.
  TrialRecord dup = small_trial(session_id, 1);
  dup.signals.push_back(dup.signals[0]);
  expect_error([&] { store.commit_trial(dup, &state); }, {file.path(), "UNIQUE constraint failed"});
  expect_nothing_written();

  // Refused before writing: a sample rate that is not finite, a non-finite gain, a stranger's state.
  TrialRecord bad_rate = small_trial(session_id, 1);
  bad_rate.signals[1].rate_hz = std::nan("");
  expect_error([&] { store.commit_trial(bad_rate, &state); }, {"signal 'q1'", "rate_hz = nan", "(0, inf)"});
  ControllerState bad_gain = state;
  bad_gain.kd[1] = std::numeric_limits<double>::infinity();
  expect_error([&] { store.commit_trial(small_trial(session_id, 1), &bad_gain); }, {"kd[1] = inf"});
  ControllerState stranger = state;
  stranger.subject_id = subject_id + 1;
  expect_error([&] { store.commit_trial(small_trial(session_id, 1), &stranger); }, {"controller state is for subject"});
  expect_error([&] { store.commit_trial(small_trial(session_id + 7, 1)); }, {"does not exist"});
  TrialRecord bad_index = small_trial(session_id, 0);
  expect_error([&] { store.commit_trial(bad_index); }, {"index = 0", "[1, inf)"});
  expect_nothing_written();

  // A failing replacement of an aborted trial keeps the aborted trial and its rows.
  store.commit_trial(small_trial(session_id, 1, TrialStatus::kAborted));
  expect_error([&] { store.commit_trial(dup); }, {"UNIQUE constraint failed"});
  ASSERT_EQ(store.trials(session_id).size(), 1u);
  EXPECT_EQ(store.trials(session_id)[0].status, TrialStatus::kAborted);
  EXPECT_EQ(raw.count("signals"), 3);
  EXPECT_EQ(raw.count("events"), 1);
  EXPECT_EQ(raw.text("PRAGMA integrity_check"), "ok");
}

// ---------------------------------------------------------------------------------------------
// Controller state, claims, subjects and sessions

TEST(StudyStoreControllerState, UpsertsPerSubjectRobotAndStrategy) {
  TempStudyFile file("controller_state");
  StudyStore store(file.path());
  const auto [subject_id, session_id] = subject_and_session(store);
  EXPECT_EQ(store.controller_state(subject_id, "able", "aan"), std::nullopt);

  const std::vector<double> kp1 = {1.0 / 3.0, 0.1, -0.0, 5e-324, 1.7976931348623157e308};
  ControllerState s{subject_id, "able", "aan", kp1, {0.2, 0.3}, 1, session_id};
  store.commit_trial(small_trial(session_id, 1), &s);
  auto back = store.controller_state(subject_id, "able", "aan");
  ASSERT_TRUE(back.has_value());
  EXPECT_TRUE(same_bits(back->kp, kp1));
  EXPECT_TRUE(same_bits(back->kd, {0.2, 0.3}));
  EXPECT_EQ(back->trial_index, 1);
  EXPECT_EQ(back->session_id, session_id);

  // The next trial's state replaces it; zeros mean the trial's subject, session and index.
  ControllerState s2{0, "able", "aan", {2.5, 3.5}, {}, 0, 0};
  store.commit_trial(small_trial(session_id, 2), &s2);
  back = store.controller_state(subject_id, "able", "aan");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->kp, (std::vector<double>{2.5, 3.5}));
  EXPECT_TRUE(back->kd.empty());
  EXPECT_EQ(back->trial_index, 2);
  EXPECT_EQ(back->session_id, session_id);

  // Another strategy is another row.
  ControllerState other{subject_id, "able", "fixed", {9}, {1}, 3, session_id};
  store.commit_trial(small_trial(session_id, 3), &other);
  EXPECT_EQ(store.controller_state(subject_id, "able", "aan")->kp, (std::vector<double>{2.5, 3.5}));
  EXPECT_EQ(store.controller_state(subject_id, "able", "fixed")->kp, std::vector<double>{9});
  EXPECT_EQ(store.controller_state(subject_id, "emu", "aan"), std::nullopt);
  EXPECT_EQ(RawDb(file.path()).count("controller_state"), 2);
}

TEST(StudyStoreClaims, ReplaceSwapsAllOrNone) {
  TempStudyFile file("claims");
  StudyStore store(file.path());
  EXPECT_TRUE(store.claims().empty());
  store.replace_claims({{"aan.2", "gains decay", "Fig. 3", "0.8", true}, {"aan.1", "error falls", "Fig. 2", "12 %", false}});
  auto claims = store.claims();
  ASSERT_EQ(claims.size(), 2u);
  EXPECT_EQ(claims[0].id, "aan.2");  // in the order given
  EXPECT_EQ(claims[0].source, "Fig. 3");
  EXPECT_TRUE(claims[0].holds);
  EXPECT_EQ(claims[1].value, "12 %");
  EXPECT_FALSE(claims[1].holds);

  store.replace_claims({{"emu.1", "lower effort", "Table 2", "-30 %", true}});
  ASSERT_EQ(store.claims().size(), 1u);
  EXPECT_EQ(store.claims()[0].id, "emu.1");

  // A duplicate id fails the whole swap: the old claims stay.
  expect_error([&] { store.replace_claims({{"x", "a", "b", "c", true}, {"x", "d", "e", "f", false}}); },
               {"replace_claims", "UNIQUE"});
  ASSERT_EQ(store.claims().size(), 1u);
  EXPECT_EQ(store.claims()[0].id, "emu.1");
  store.replace_claims({});
  EXPECT_TRUE(store.claims().empty());
}

TEST(StudyStoreRecords, ReturnsTheExistingSubjectAndRejectsAConflictingOne) {
  TempStudyFile file("subjects");
  StudyStore store(file.path());
  SubjectRecord s{0, "S1", 70.0, 1.75, R"({"weakness": 0.3, "side": "left"})"};
  const std::int64_t id = store.ensure_subject(s);
  EXPECT_EQ(store.ensure_subject(s), id);
  // The same parameters written differently are the same subject.
  SubjectRecord same = s;
  same.parameters_json = "{ \"side\" : \"left\",\n \"weakness\": 0.3 }";
  EXPECT_EQ(store.ensure_subject(same), id);

  SubjectRecord heavier = s;
  heavier.body_mass = 70.5;
  expect_error([&] { store.ensure_subject(heavier); }, {file.path(), "subject 'S1' exists", "70.5"});
  SubjectRecord weaker = s;
  weaker.parameters_json = R"({"weakness": 0.4, "side": "left"})";
  expect_error([&] { store.ensure_subject(weaker); }, {"subject 'S1' exists"});
  SubjectRecord bad = s;
  bad.name = "S2";
  bad.parameters_json = "[1, 2]";
  expect_error([&] { store.ensure_subject(bad); }, {"parameters_json must be a JSON object"});
  bad.parameters_json = "{";
  expect_error([&] { store.ensure_subject(bad); }, {"parameters_json is not valid JSON"});
  bad.parameters_json = "";
  bad.height = std::nan("");
  expect_error([&] { store.ensure_subject(bad); }, {"height = nan m"});
  ASSERT_EQ(store.subjects().size(), 1u);
  EXPECT_EQ(store.subjects()[0].body_mass, 70.0);
}

TEST(StudyStoreRecords, ReturnsTheExistingSessionAndRejectsAConflictingOne) {
  TempStudyFile file("sessions");
  StudyStore store(file.path());
  const auto [subject_id, session_id] = subject_and_session(store);
  SessionRecord s = *store.session(session_id);
  EXPECT_EQ(store.ensure_session(s), session_id);
  // A resumed run of a newer build keeps the session and its original snapshot.
  SessionRecord rebuilt = s;
  rebuilt.software_version = "0.2.0";
  EXPECT_EQ(store.ensure_session(rebuilt), session_id);
  EXPECT_EQ(store.session(session_id)->software_version, "0.1.0");

  for (int field = 0; field < 5; ++field) {
    SessionRecord c = s;
    if (field == 0) c.robot = "emu";
    if (field == 1) c.controller = "transparent";
    if (field == 2) c.condition = "free";
    if (field == 3) c.seed = 43;
    if (field == 4) c.subject_id = subject_id + 1;
    expect_error([&] { store.ensure_session(c); }, {file.path(), "session 'S1/EEB' exists"});
  }
  SessionRecord orphan = s;
  orphan.job_key = "S9/EEB";
  orphan.subject_id = subject_id + 1;
  expect_error([&] { store.ensure_session(orphan); }, {"subject id", "does not exist"});
  EXPECT_EQ(store.sessions().size(), 1u);
}

TEST(StudyStoreThreads, WorkersShareOneStoreOrOpenTheirOwn) {
  // Four threads: two share one StudyStore, two open their own connection to the same file.
  TempStudyFile file("threads");
  StudyStore shared(file.path());
  std::vector<std::int64_t> sessions;
  for (int j = 0; j < 4; ++j) sessions.push_back(subject_and_session(shared, "S1/job" + std::to_string(j)).second);
  constexpr int kTrials = 25;
  std::vector<std::thread> workers;
  for (int j = 0; j < 4; ++j) {
    workers.emplace_back([&, j] {
      std::unique_ptr<StudyStore> own;
      if (j >= 2) own = std::make_unique<StudyStore>(file.path());
      StudyStore& store = j >= 2 ? *own : shared;
      for (int k = 1; k <= kTrials; ++k) store.commit_trial(small_trial(sessions[j], k));
    });
  }
  for (auto& w : workers) w.join();
  std::vector<int> all(kTrials);
  for (int k = 0; k < kTrials; ++k) all[k] = k + 1;
  for (int j = 0; j < 4; ++j) EXPECT_EQ(shared.completed_indices(sessions[j]), all);
  EXPECT_EQ(RawDb(file.path()).count("signals"), 4 * kTrials * 3);
}

}  // namespace
}  // namespace armrehab::store
