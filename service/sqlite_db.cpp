#include "service/sqlite_db.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <utility>

#include <sqlite3.h>

namespace quadtune::sqlite {

namespace {

// For open and I/O failures SQLite's message ("unable to open database file") does not say
// why; the OS error does.
std::string describe(sqlite3* db, int rc, const std::string& message) {
  const int primary = rc & 0xff;
  if (db != nullptr && (primary == SQLITE_CANTOPEN || primary == SQLITE_IOERR)) {
    const int os_error = sqlite3_system_errno(db);
    if (os_error != 0) return message + " (" + std::strerror(os_error) + ")";
  }
  return message;
}

Error make_error(sqlite3* db, int rc, const std::filesystem::path& path) {
  // sqlite3_errmsg describes the most recent failure on the connection, which is rc's.
  std::string message = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  std::string what = path.string() + ": " + describe(db, rc, message);
  return Error(rc, std::move(message), path, std::move(what));
}

}  // namespace

Error::Error(int code, std::string sqlite_message, std::filesystem::path path, std::string what)
    : std::runtime_error(std::move(what)),
      code_(code),
      sqlite_message_(std::move(sqlite_message)),
      path_(std::move(path)) {}

bool Error::is_busy() const {
  return primary_code() == SQLITE_BUSY || primary_code() == SQLITE_LOCKED;
}

// --- Db ----------------------------------------------------------------------------------

void Db::Closer::operator()(sqlite3* db) const noexcept {
  // close_v2 defers the close until outstanding statements are finalized instead of failing.
  sqlite3_close_v2(db);
}

Db::Db(std::unique_ptr<sqlite3, Closer> db, std::filesystem::path path)
    : db_(std::move(db)), path_(std::move(path)) {}

Db Db::open(const std::filesystem::path& file, OpenMode mode) {
  int flags = 0;
  switch (mode) {
    case OpenMode::ReadOnly: flags = SQLITE_OPEN_READONLY; break;
    case OpenMode::ReadWrite: flags = SQLITE_OPEN_READWRITE; break;
    case OpenMode::ReadWriteCreate: flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE; break;
  }
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(file.c_str(), &raw, flags, nullptr);
  // SQLite allocates a handle even on failure (except out of memory); it holds the message.
  std::unique_ptr<sqlite3, Closer> handle(raw);
  if (rc != SQLITE_OK) throw make_error(handle.get(), rc, file);
  sqlite3_extended_result_codes(handle.get(), 1);
  Db db(std::move(handle), file);
  db.set_busy_timeout(kDefaultBusyTimeout);
  return db;
}

void Db::set_busy_timeout(std::chrono::milliseconds timeout) {
  const auto ms = std::min<std::chrono::milliseconds::rep>(
      timeout.count(), std::numeric_limits<int>::max());
  check(sqlite3_busy_timeout(db_.get(), static_cast<int>(ms)));
}

void Db::exec(std::string_view sql) {
  const std::string text(sql);  // sqlite3_exec wants a terminated string
  char* message = nullptr;
  const int rc = sqlite3_exec(db_.get(), text.c_str(), nullptr, nullptr, &message);
  sqlite3_free(message);  // the same text is still available from sqlite3_errmsg
  check(rc);
}

Statement Db::prepare(std::string_view sql) {
  sqlite3_stmt* stmt = nullptr;
  const int rc = sqlite3_prepare_v2(db_.get(), sql.data(), static_cast<int>(sql.size()), &stmt,
                                    nullptr);
  if (rc != SQLITE_OK) {
    sqlite3_finalize(stmt);
    fail(rc);
  }
  return Statement(stmt, *this);
}

std::int64_t Db::changes() const { return sqlite3_changes64(db_.get()); }
std::int64_t Db::last_insert_rowid() const { return sqlite3_last_insert_rowid(db_.get()); }
bool Db::is_read_only() const { return sqlite3_db_readonly(db_.get(), "main") == 1; }
bool Db::in_transaction() const { return sqlite3_get_autocommit(db_.get()) == 0; }

void Db::check(int rc) const {
  if (rc != SQLITE_OK) fail(rc);
}

void Db::fail(int rc) const { throw make_error(db_.get(), rc, path_); }

// --- Statement ---------------------------------------------------------------------------

void Statement::Finalizer::operator()(sqlite3_stmt* stmt) const noexcept {
  sqlite3_finalize(stmt);
}

Statement::Statement(sqlite3_stmt* stmt, const Db& db)
    : stmt_(stmt), db_(db.handle()), path_(db.path()) {}

void Statement::fail(int rc) const { throw make_error(db_, rc, path_); }

void Statement::check_bind(int rc) const {
  if (rc != SQLITE_OK) fail(rc);
}

Statement& Statement::bind(int index, int value) {
  check_bind(sqlite3_bind_int(stmt_.get(), index, value));
  return *this;
}

Statement& Statement::bind(int index, std::int64_t value) {
  check_bind(sqlite3_bind_int64(stmt_.get(), index, value));
  return *this;
}

Statement& Statement::bind(int index, double value) {
  check_bind(sqlite3_bind_double(stmt_.get(), index, value));
  return *this;
}

Statement& Statement::bind(int index, std::string_view value) {
  check_bind(sqlite3_bind_text64(stmt_.get(), index, value.data(), value.size(),
                                 SQLITE_TRANSIENT, SQLITE_UTF8));
  return *this;
}

Statement& Statement::bind(int index, std::nullptr_t) {
  check_bind(sqlite3_bind_null(stmt_.get(), index));
  return *this;
}

Statement& Statement::bind(int index, const std::optional<double>& value) {
  return value ? bind(index, *value) : bind(index, nullptr);
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_.get());
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  Error error = make_error(db_, rc, path_);
  // Leave the statement reusable (and release its read lock) before reporting.
  sqlite3_reset(stmt_.get());
  throw error;
}

void Statement::run() {
  while (step()) {
  }
}

void Statement::reset() {
  // The error of a failed step was already thrown by step(); reset only rewinds.
  sqlite3_reset(stmt_.get());
}

int Statement::column_count() const { return sqlite3_column_count(stmt_.get()); }

bool Statement::column_is_null(int column) const {
  return sqlite3_column_type(stmt_.get(), column) == SQLITE_NULL;
}

std::int64_t Statement::column_int64(int column) const {
  return sqlite3_column_int64(stmt_.get(), column);
}

int Statement::column_int(int column) const { return sqlite3_column_int(stmt_.get(), column); }

double Statement::column_double(int column) const {
  return sqlite3_column_double(stmt_.get(), column);
}

std::string Statement::column_text(int column) const {
  const auto* text = sqlite3_column_text(stmt_.get(), column);
  if (text == nullptr) return {};
  const int bytes = sqlite3_column_bytes(stmt_.get(), column);
  return std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(bytes));
}

std::optional<double> Statement::column_optional_double(int column) const {
  if (column_is_null(column)) return std::nullopt;
  return column_double(column);
}

// --- Transaction -------------------------------------------------------------------------

Transaction::Transaction(Db& db, TransactionMode mode) : db_(db) {
  switch (mode) {
    case TransactionMode::Deferred: db_.exec("BEGIN DEFERRED"); break;
    case TransactionMode::Immediate: db_.exec("BEGIN IMMEDIATE"); break;
    case TransactionMode::Exclusive: db_.exec("BEGIN EXCLUSIVE"); break;
  }
}

Transaction::~Transaction() {
  if (!active_) return;
  // Some errors (disk full, I/O) make SQLite roll back by itself; a second ROLLBACK would fail.
  if (db_.in_transaction()) sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  db_.exec("COMMIT");
  active_ = false;
}

void Transaction::rollback() {
  active_ = false;
  if (db_.in_transaction()) db_.exec("ROLLBACK");
}

}  // namespace quadtune::sqlite
