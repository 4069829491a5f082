#pragma once
// The study file's schema, private to the store: creation of the current version and the
// migrations from older ones. docs/data.md describes every table and column.

#include <sqlite3.h>

namespace armrehab::store::detail {

// PRAGMA application_id of a study file: "ARMR" in ASCII.
inline constexpr int kApplicationId = 0x41524D52;

// Reads PRAGMA user_version and PRAGMA application_id.
int user_version(sqlite3* db);
int application_id(sqlite3* db);

// Throws std::runtime_error if a file of this schema version is newer than this code.
void check_not_newer(int version);

// Inside an open write transaction: creates the current schema in an empty file, or migrates a
// file of an older version step by step to kSchemaVersion, then sets user_version. Throws
// std::runtime_error for a file that is not an armrehab study or is newer than this code.
void create_or_migrate(sqlite3* db);

}  // namespace armrehab::store::detail
