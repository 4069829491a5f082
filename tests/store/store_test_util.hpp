#pragma once
// Helpers for the store tests: a study file in the test's temporary directory that is removed
// with its WAL and shared-memory files, and raw SQLite access that bypasses StudyStore.

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace armrehab::store::testing {

class TempStudyFile {
 public:
  explicit TempStudyFile(const std::string& name)
      : path_((std::filesystem::path(::testing::TempDir()) /
               ("armrehab_" + name + "_" + std::to_string(::getpid()) + ".db"))
                  .string()) {
    remove();
  }
  ~TempStudyFile() { remove(); }
  TempStudyFile(const TempStudyFile&) = delete;
  TempStudyFile& operator=(const TempStudyFile&) = delete;
  const std::string& path() const { return path_; }

  void remove() const {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(path_ + suffix);
  }

 private:
  std::string path_;
};

// A raw connection, for writing old layouts and checking rows behind StudyStore's back.
class RawDb {
 public:
  explicit RawDb(const std::string& path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
      const std::string message = sqlite3_errmsg(db_);
      sqlite3_close(db_);
      throw std::runtime_error("open " + path + ": " + message);
    }
    sqlite3_busy_timeout(db_, 10000);
  }
  ~RawDb() { sqlite3_close(db_); }
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;
  sqlite3* get() const { return db_; }

  void exec(const std::string& sql) const {
    char* message = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
      const std::string text = message != nullptr ? message : "?";
      sqlite3_free(message);
      throw std::runtime_error(text + " in: " + sql);
    }
  }

  // Every row of a query, each column as text ("NULL" for NULL).
  std::vector<std::vector<std::string>> rows(const std::string& sql) const {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) {
      throw std::runtime_error(std::string(sqlite3_errmsg(db_)) + " in: " + sql);
    }
    std::vector<std::vector<std::string>> out;
    int rc = 0;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
      std::vector<std::string> row;
      for (int c = 0; c < sqlite3_column_count(s); ++c) {
        const auto* text = sqlite3_column_text(s, c);
        row.push_back(text != nullptr ? reinterpret_cast<const char*>(text) : "NULL");
      }
      out.push_back(std::move(row));
    }
    const std::string message = sqlite3_errmsg(db_);
    sqlite3_finalize(s);
    if (rc != SQLITE_DONE) throw std::runtime_error(message + " in: " + sql);
    return out;
  }

  std::string text(const std::string& sql) const {
    const auto r = rows(sql);
    if (r.empty() || r[0].empty()) throw std::runtime_error("no row from: " + sql);
    return r[0][0];
  }
  long count(const std::string& table) const { return std::stol(text("SELECT count(*) FROM " + table)); }

  // The blob of one cell, by a query returning one row and one column.
  std::vector<unsigned char> blob(const std::string& sql) const {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr) != SQLITE_OK || sqlite3_step(s) != SQLITE_ROW) {
      sqlite3_finalize(s);
      throw std::runtime_error("no blob from: " + sql);
    }
    const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(s, 0));
    std::vector<unsigned char> out(p, p + sqlite3_column_bytes(s, 0));
    sqlite3_finalize(s);
    return out;
  }

 private:
  sqlite3* db_ = nullptr;
};

}  // namespace armrehab::store::testing
