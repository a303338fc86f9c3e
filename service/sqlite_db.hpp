#pragma once
// A thin RAII layer over the SQLite C API: one connection (Db), one prepared statement
// (Statement), one transaction (Transaction). It adds no policy beyond "every failure is an
// exception that names the file and carries SQLite's own message and code", so that the
// job store can turn the few codes that matter (busy, not a database) into sentences.
//
// A Db is one connection and must be used by one thread at a time; a Statement must not
// outlive the Db it came from. Never carry a Db across fork(): open a new one in the child.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace quadtune::sqlite {

/// Any SQLite failure. what() is "<path>: <sqlite message>", with the OS error appended
/// for open and I/O failures ("... (Permission denied)").
class Error : public std::runtime_error {
 public:
  Error(int code, std::string sqlite_message, std::filesystem::path path, std::string what);

  /// Extended result code (SQLITE_BUSY_SNAPSHOT, SQLITE_CANTOPEN_ISDIR, ...).
  int code() const { return code_; }
  /// Primary result code: SQLITE_BUSY, SQLITE_NOTADB, ...
  int primary_code() const { return code_ & 0xff; }
  /// True for SQLITE_BUSY and SQLITE_LOCKED: another connection holds the lock for longer
  /// than the busy timeout.
  bool is_busy() const;
  const std::string& sqlite_message() const { return sqlite_message_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  int code_;
  std::string sqlite_message_;
  std::filesystem::path path_;
};

enum class OpenMode {
  ReadOnly,
  ReadWrite,        ///< the file must exist
  ReadWriteCreate,  ///< an absent file becomes an empty database (the directory must exist)
};

class Statement;

class Db {
 public:
  /// Busy timeout given to every new connection: how long a statement waits for another
  /// connection's lock before failing with SQLITE_BUSY.
  static constexpr std::chrono::milliseconds kDefaultBusyTimeout{5000};

  /// Throws Error (e.g. SQLITE_CANTOPEN) when the file cannot be opened. SQLite reads the
  /// header lazily, so a file that is not a database is only detected by the first statement.
  static Db open(const std::filesystem::path& file, OpenMode mode = OpenMode::ReadWriteCreate);

  Db(Db&&) noexcept = default;
  Db& operator=(Db&&) noexcept = default;
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  ~Db() = default;

  void set_busy_timeout(std::chrono::milliseconds timeout);

  /// Runs one or more ';'-separated statements that return no rows of interest.
  void exec(std::string_view sql);
  Statement prepare(std::string_view sql);

  /// Rows changed by the most recent INSERT/UPDATE/DELETE on this connection.
  std::int64_t changes() const;
  std::int64_t last_insert_rowid() const;
  /// True when SQLite fell back to read-only (the file is write-protected) or mode was ReadOnly.
  bool is_read_only() const;
  bool in_transaction() const;

  const std::filesystem::path& path() const { return path_; }
  sqlite3* handle() const { return db_.get(); }

  /// Throws Error built from the connection's current error state if rc is not SQLITE_OK.
  void check(int rc) const;
  [[noreturn]] void fail(int rc) const;

 private:
  struct Closer {
    void operator()(sqlite3* db) const noexcept;
  };
  Db(std::unique_ptr<sqlite3, Closer> db, std::filesystem::path path);

  std::unique_ptr<sqlite3, Closer> db_;
  std::filesystem::path path_;
};

/// A prepared statement. Parameters are 1-based (?1, ?2, ...), columns 0-based, as in SQLite.
class Statement {
 public:
  Statement(Statement&&) noexcept = default;
  Statement& operator=(Statement&&) noexcept = default;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement() = default;

  Statement& bind(int index, int value);
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view value);  ///< copied by SQLite
  Statement& bind(int index, std::nullptr_t);
  Statement& bind(int index, const std::optional<double>& value);  ///< nullopt -> NULL

  /// true: a row is available through column_*; false: the statement has finished.
  bool step();
  /// Steps to completion, ignoring any rows (for INSERT/UPDATE/DELETE).
  void run();
  /// Makes the statement runnable again; bindings are kept.
  void reset();

  int column_count() const;
  bool column_is_null(int column) const;
  std::int64_t column_int64(int column) const;
  int column_int(int column) const;
  double column_double(int column) const;
  std::string column_text(int column) const;  ///< NULL -> ""
  std::optional<double> column_optional_double(int column) const;

 private:
  friend class Db;
  struct Finalizer {
    void operator()(sqlite3_stmt* stmt) const noexcept;
  };
  Statement(sqlite3_stmt* stmt, const Db& db);
  [[noreturn]] void fail(int rc) const;
  void check_bind(int rc) const;

  std::unique_ptr<sqlite3_stmt, Finalizer> stmt_;
  sqlite3* db_;
  std::filesystem::path path_;  // for error messages; statements are short-lived
};

enum class TransactionMode {
  Deferred,   ///< takes locks on first use; a read that later writes can fail without waiting
  Immediate,  ///< takes the write lock at BEGIN, waiting up to the busy timeout
  Exclusive,  ///< as Immediate in WAL mode; in rollback-journal mode also blocks readers
};

/// BEGIN on construction, ROLLBACK on destruction unless commit() was called, so an
/// exception anywhere inside leaves the database as it was.
class Transaction {
 public:
  explicit Transaction(Db& db, TransactionMode mode = TransactionMode::Immediate);
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();

  void commit();
  void rollback();

 private:
  Db& db_;
  bool active_ = true;
};

}  // namespace quadtune::sqlite
