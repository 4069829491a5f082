#pragma once
// Thin RAII wrappers over the SQLite C API, private to the store: a prepared statement whose
// binds and steps throw std::runtime_error with SQLite's message, and a BEGIN IMMEDIATE
// transaction that rolls back unless committed.

#include <sqlite3.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace armrehab::store::detail {

// Throws std::runtime_error carrying SQLite's last message on db.
[[noreturn]] void throw_sqlite(sqlite3* db, const char* what);

// Runs SQL that binds nothing and returns no rows (schema, BEGIN, COMMIT).
void exec(sqlite3* db, const char* sql);

class Statement {
 public:
  Statement(sqlite3* db, const char* sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Parameters are 1-based, as in sqlite3_bind_*.
  Statement& bind(int i, double v);
  Statement& bind(int i, std::int64_t v);
  Statement& bind(int i, int v) { return bind(i, static_cast<std::int64_t>(v)); }
  Statement& bind(int i, const std::string& v);  // copied by SQLite
  Statement& bind_null(int i);
  // The bytes must stay valid until the next step() or reset(); n == 0 binds an empty blob.
  Statement& bind_blob(int i, const void* data, std::size_t n);

  // Advances: true while a row is available, false when done.
  bool step();
  // Steps a statement that must finish without a row (INSERT, UPDATE, DELETE).
  void run();
  // Rearms the statement for new binds.
  void reset();

  // Columns are 0-based, as in sqlite3_column_*.
  bool is_null(int c) const { return sqlite3_column_type(stmt_, c) == SQLITE_NULL; }
  double column_double(int c) const { return sqlite3_column_double(stmt_, c); }
  std::int64_t column_int64(int c) const { return sqlite3_column_int64(stmt_, c); }
  std::string column_text(int c) const;
  const unsigned char* column_blob(int c) const;
  std::size_t column_bytes(int c) const;

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

// Reads whole blobs of one column straight into the caller's memory (sqlite3_blob_read), with no
// copy in between; one handle is moved from row to row.
class BlobReader {
 public:
  BlobReader(sqlite3* db, const char* table, const char* column) : db_(db), table_(table), column_(column) {}
  ~BlobReader() { sqlite3_blob_close(blob_); }
  BlobReader(const BlobReader&) = delete;
  BlobReader& operator=(const BlobReader&) = delete;
  // Reads the n bytes of the blob in row rowid into out; throws unless the blob has n bytes.
  void read(std::int64_t rowid, void* out, std::size_t n);

 private:
  sqlite3* db_;
  const char* table_;
  const char* column_;
  sqlite3_blob* blob_ = nullptr;
};

// BEGIN IMMEDIATE on construction (takes the write lock at once, waiting up to the busy timeout);
// ROLLBACK on destruction unless commit() succeeded.
class Transaction {
 public:
  explicit Transaction(sqlite3* db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  sqlite3* db_;
  bool open_ = false;
};

}  // namespace armrehab::store::detail
