#pragma once
// Thin RAII layer over the SQLite C API. sqlite3.h stays in sqlite.cpp; callers see only these
// classes. Destructors never throw: a failed rollback or finalize is logged and swallowed.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace adh::store {

class DbError : public std::runtime_error {
 public:
  DbError(const std::string& what, int code) : std::runtime_error(what), code_(code) {}
  int code() const noexcept { return code_; }
  // The disk is full (SQLITE_FULL), or the file cannot be written at all (I/O error, read-only,
  // cannot open): the store is not broken by the request, it cannot take any write for now.
  bool storage_unavailable() const noexcept;
  bool disk_full() const noexcept;
  // The file is damaged (SQLITE_CORRUPT, SQLITE_NOTADB), or a stored JSON text no longer parses.
  bool damaged() const noexcept;
  static constexpr int kDamagedText = 11;  // SQLITE_CORRUPT, for text that fails to parse

 private:
  int code_;
};

class Connection {
 public:
  enum class Mode { read_write, read_only };
  Connection(const std::string& path, Mode mode);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  void exec(std::string_view sql);  // one or more statements, no results
  std::int64_t last_insert_rowid() const;
  int changes() const;
  sqlite3* raw() const noexcept { return db_; }

 private:
  sqlite3* db_ = nullptr;
};

class Statement {
 public:
  Statement(Connection& db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Bind by 1-based index. std::nullopt binds NULL.
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view value);
  Statement& bind(int index, std::nullopt_t);
  Statement& bind(int index, const std::optional<double>& value);
  Statement& bind(int index, const std::optional<std::string>& value);

  bool step();   // true while a row is available
  void run();    // step once, expecting no row
  void reset();

  bool is_null(int col) const;
  std::int64_t get_int(int col) const;
  double get_double(int col) const;
  std::string get_text(int col) const;
  std::optional<double> get_opt_double(int col) const;
  std::optional<std::string> get_opt_text(int col) const;

 private:
  Connection& db_;
  sqlite3_stmt* stmt_ = nullptr;
};

// BEGIN IMMEDIATE on construction, ROLLBACK on destruction unless commit() ran.
class Transaction {
 public:
  explicit Transaction(Connection& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Connection& db_;
  bool done_ = false;
};

// Copies the whole database of `from` into `to` through SQLite's online backup API
// (sqlite3_backup_*), as one step: one read transaction on `from`, so the copy is the database as
// it stood at one commit, while other connections (a serving daemon) keep reading and writing.
// In WAL mode that read transaction blocks no writer. Throws DbError.
void backup_database(Connection& from, Connection& to);

}  // namespace adh::store
