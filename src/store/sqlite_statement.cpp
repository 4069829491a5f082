#include "sqlite_statement.hpp"

#include <stdexcept>

namespace armrehab::store::detail {

void throw_sqlite(sqlite3* db, const char* what) {
  throw std::runtime_error(std::string(what) + ": " + sqlite3_errmsg(db));
}

void exec(sqlite3* db, const char* sql) {
  char* message = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string text = message != nullptr ? message : sqlite3_errmsg(db);
    sqlite3_free(message);
    throw std::runtime_error(text);
  }
}

Statement::Statement(sqlite3* db, const char* sql) : db_(db) {
  if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
    sqlite3_finalize(stmt_);
    throw_sqlite(db, "prepare");
  }
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement& Statement::bind(int i, double v) {
  if (sqlite3_bind_double(stmt_, i, v) != SQLITE_OK) throw_sqlite(db_, "bind");
  return *this;
}

Statement& Statement::bind(int i, std::int64_t v) {
  if (sqlite3_bind_int64(stmt_, i, v) != SQLITE_OK) throw_sqlite(db_, "bind");
  return *this;
}

Statement& Statement::bind(int i, const std::string& v) {
  if (sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT) != SQLITE_OK) {
    throw_sqlite(db_, "bind");
  }
  return *this;
}

Statement& Statement::bind_null(int i) {
  if (sqlite3_bind_null(stmt_, i) != SQLITE_OK) throw_sqlite(db_, "bind");
  return *this;
}

Statement& Statement::bind_blob(int i, const void* data, std::size_t n) {
  // sqlite3_bind_blob with a null pointer binds NULL, not an empty blob.
  const int rc = n == 0 ? sqlite3_bind_zeroblob(stmt_, i, 0)
                        : sqlite3_bind_blob64(stmt_, i, data, n, SQLITE_STATIC);
  if (rc != SQLITE_OK) throw_sqlite(db_, "bind");
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  throw_sqlite(db_, "step");
}

void Statement::run() {
  if (step()) throw std::runtime_error("step: statement returned a row");
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::string Statement::column_text(int c) const {
  const auto* text = sqlite3_column_text(stmt_, c);
  if (text == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(sqlite3_column_bytes(stmt_, c)));
}

const unsigned char* Statement::column_blob(int c) const {
  return static_cast<const unsigned char*>(sqlite3_column_blob(stmt_, c));
}

std::size_t Statement::column_bytes(int c) const {
  return static_cast<std::size_t>(sqlite3_column_bytes(stmt_, c));
}

void BlobReader::read(std::int64_t rowid, void* out, std::size_t n) {
  const int rc = blob_ == nullptr ? sqlite3_blob_open(db_, "main", table_, column_, rowid, 0, &blob_)
                                  : sqlite3_blob_reopen(blob_, rowid);
  if (rc != SQLITE_OK) throw_sqlite(db_, "blob open");
  if (static_cast<std::size_t>(sqlite3_blob_bytes(blob_)) != n) {
    throw std::runtime_error("blob of row " + std::to_string(rowid) + " has " +
                             std::to_string(sqlite3_blob_bytes(blob_)) + " bytes, expected " + std::to_string(n));
  }
  if (n > 0 && sqlite3_blob_read(blob_, out, static_cast<int>(n), 0) != SQLITE_OK) throw_sqlite(db_, "blob read");
}

Transaction::Transaction(sqlite3* db) : db_(db) {
  exec(db, "BEGIN IMMEDIATE");
  open_ = true;
}

Transaction::~Transaction() {
  // A failed COMMIT may already have ended the transaction; roll back only one still open.
  if (open_ && sqlite3_get_autocommit(db_) == 0) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  exec(db_, "COMMIT");
  open_ = false;
}

}  // namespace armrehab::store::detail
