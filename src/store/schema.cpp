#include "schema.hpp"

#include <chrono>
#include <stdexcept>
#include <string>

#include "armrehab/store/study_store.hpp"
#include "sqlite_statement.hpp"

namespace armrehab::store::detail {
namespace {

// Version 2 (kSchemaVersion). Units: body_mass [kg], height [m], times [s], rate_hz [Hz].
constexpr const char* kMetaSubjectsSessionsTrials = R"sql(
CREATE TABLE meta(
  key   TEXT PRIMARY KEY NOT NULL,
  value TEXT NOT NULL);
CREATE TABLE subjects(
  id              INTEGER PRIMARY KEY,
  name            TEXT NOT NULL UNIQUE,
  body_mass       REAL NOT NULL,
  height          REAL NOT NULL,
  parameters_json TEXT NOT NULL DEFAULT '{}');
CREATE TABLE sessions(
  id               INTEGER PRIMARY KEY,
  subject_id       INTEGER NOT NULL REFERENCES subjects(id),
  job_key          TEXT NOT NULL UNIQUE,
  robot            TEXT NOT NULL,
  controller       TEXT NOT NULL,
  condition        TEXT NOT NULL,
  config_yaml      TEXT NOT NULL,
  software_version TEXT NOT NULL,
  seed             INTEGER NOT NULL,
  created_unix     REAL NOT NULL);
CREATE INDEX sessions_subject ON sessions(subject_id);
CREATE TABLE trials(
  id           INTEGER PRIMARY KEY,
  session_id   INTEGER NOT NULL REFERENCES sessions(id),
  idx          INTEGER NOT NULL CHECK (idx >= 1),
  phase        TEXT NOT NULL,
  condition    TEXT NOT NULL,
  t_start      REAL NOT NULL,
  t_end        REAL NOT NULL,
  status       TEXT NOT NULL CHECK (status IN ('complete', 'aborted')),
  metrics_json TEXT NOT NULL DEFAULT '{}',
  UNIQUE (session_id, idx));
)sql";

// The signals table of version 2, created under a given name so that the migration can build it
// beside the old one.
std::string signals_table_v2(const std::string& name) {
  return "CREATE TABLE " + name + R"sql((
  id       INTEGER PRIMARY KEY,
  trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
  channel  TEXT NOT NULL,
  unit     TEXT NOT NULL DEFAULT '',
  rate_hz  REAL NOT NULL CHECK (rate_hz > 0),
  n        INTEGER NOT NULL CHECK (n >= 0),
  dtype    TEXT NOT NULL DEFAULT 'float64-le' CHECK (dtype = 'float64-le'),
  data     BLOB NOT NULL CHECK (length(data) = 8 * n),
  UNIQUE (trial_id, channel));
)sql";
}

constexpr const char* kControllerStateClaims = R"sql(
CREATE TABLE controller_state(
  subject_id   INTEGER NOT NULL REFERENCES subjects(id),
  robot        TEXT NOT NULL,
  strategy     TEXT NOT NULL,
  kp_json      TEXT NOT NULL,
  kd_json      TEXT NOT NULL,
  trial_index  INTEGER NOT NULL,
  session_id   INTEGER NOT NULL REFERENCES sessions(id),
  updated_unix REAL NOT NULL,
  PRIMARY KEY (subject_id, robot, strategy));
CREATE TABLE claims(
  id        TEXT PRIMARY KEY NOT NULL,
  statement TEXT NOT NULL,
  source    TEXT NOT NULL,
  value     TEXT NOT NULL,
  holds     INTEGER NOT NULL CHECK (holds IN (0, 1)));
)sql";

// New in version 2: safety events of a trial.
constexpr const char* kEvents = R"sql(
CREATE TABLE events(
  id         INTEGER PRIMARY KEY,
  trial_id   INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
  t          REAL NOT NULL,
  from_state TEXT NOT NULL,
  to_state   TEXT NOT NULL,
  cause      TEXT NOT NULL,
  joint      INTEGER NOT NULL,
  value      REAL,
  "limit"    REAL);
CREATE INDEX events_trial ON events(trial_id);
)sql";

int pragma_int(sqlite3* db, const char* sql) {
  Statement s(db, sql);
  if (!s.step()) throw std::runtime_error(std::string(sql) + " returned nothing");
  return static_cast<int>(s.column_int64(0));
}

int table_count(sqlite3* db) {
  return pragma_int(db, "SELECT count(*) FROM sqlite_master WHERE type = 'table'");
}

void create_current(sqlite3* db) {
  exec(db, kMetaSubjectsSessionsTrials);
  exec(db, signals_table_v2("signals").c_str());
  exec(db, kControllerStateClaims);
  exec(db, kEvents);
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  Statement meta(db, "INSERT INTO meta(key, value) VALUES (?, ?)");
  meta.bind(1, std::string("format")).bind(2, std::string("armrehab-study")).run();
  meta.reset();
  meta.bind(1, std::string("created_unix")).bind(2, std::to_string(now)).run();
}

// Version 1 -> 2: signals gain a unit (existing rows get ''), and the events table is added.
// signals is rebuilt rather than altered so that a migrated file has the column order of a new one.
void migrate_1_to_2(sqlite3* db) {
  exec(db, signals_table_v2("signals_v2").c_str());
  exec(db, R"sql(
INSERT INTO signals_v2(id, trial_id, channel, unit, rate_hz, n, dtype, data)
  SELECT id, trial_id, channel, '', rate_hz, n, dtype, data FROM signals;
DROP TABLE signals;
ALTER TABLE signals_v2 RENAME TO signals;
)sql");
  exec(db, kEvents);
}

struct Migration {
  int from;
  void (*apply)(sqlite3*);
};
constexpr Migration kMigrations[] = {{1, migrate_1_to_2}};

}  // namespace

int user_version(sqlite3* db) { return pragma_int(db, "PRAGMA user_version"); }
int application_id(sqlite3* db) { return pragma_int(db, "PRAGMA application_id"); }

void check_not_newer(int version) {
  if (version > kSchemaVersion) {
    throw std::runtime_error("schema version " + std::to_string(version) +
                             " is newer than this armrehab supports (" + std::to_string(kSchemaVersion) +
                             "); open it with a newer armrehab");
  }
}

void create_or_migrate(sqlite3* db) {
  const int found = user_version(db);
  check_not_newer(found);
  if (found == kSchemaVersion) return;
  if (found == 0) {
    if (table_count(db) != 0) {
      throw std::runtime_error("an SQLite database with tables but no schema version: not an armrehab study");
    }
    create_current(db);
  } else {
    // Apply each step in turn; the caller's transaction makes the whole chain one commit.
    int version = found;
    for (const Migration& m : kMigrations) {
      if (m.from == version) {
        m.apply(db);
        ++version;
      }
    }
    if (version != kSchemaVersion) {
      throw std::runtime_error("no migration from schema version " + std::to_string(version));
    }
    Statement check(db, "PRAGMA foreign_key_check");
    if (check.step()) {
      throw std::runtime_error("migration from schema version " + std::to_string(found) +
                               " left a foreign-key violation in table " + check.column_text(0));
    }
  }
  // The version and the application id live in the file header and are part of this transaction.
  exec(db, ("PRAGMA application_id = " + std::to_string(kApplicationId)).c_str());
  exec(db, ("PRAGMA user_version = " + std::to_string(kSchemaVersion)).c_str());
}

}  // namespace armrehab::store::detail
