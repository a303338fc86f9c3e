#include "service/job_store.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <sstream>
#include <system_error>
#include <type_traits>
#include <utility>

#include <sqlite3.h>

namespace quadtune {

namespace fs = std::filesystem;

namespace {

constexpr std::array<std::string_view, 5> kStatusNames = {"queued", "running", "done", "failed",
                                                          "cancelled"};

// Status is stored as its name so that `sqlite3 jobs.sqlite3 "SELECT ..."` is readable.
constexpr std::string_view kSchema = R"sql(
CREATE TABLE jobs (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  name TEXT NOT NULL,
  job_toml TEXT NOT NULL,
  status TEXT NOT NULL
    CHECK (status IN ('queued', 'running', 'done', 'failed', 'cancelled')),
  priority INTEGER NOT NULL DEFAULT 0,
  created_at REAL NOT NULL,
  started_at REAL NOT NULL DEFAULT 0,
  finished_at REAL NOT NULL DEFAULT 0,
  attempts INTEGER NOT NULL DEFAULT 0,
  progress_evaluations INTEGER NOT NULL DEFAULT 0,
  best_cost REAL,
  progress_updated_at REAL NOT NULL DEFAULT 0,
  result_dir TEXT NOT NULL DEFAULT '',
  error TEXT NOT NULL DEFAULT '',
  worker_id TEXT NOT NULL DEFAULT '',
  lease_expires_at REAL NOT NULL DEFAULT 0,
  cancel_requested INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX jobs_queue ON jobs (status, priority DESC, created_at, id);
)sql";

constexpr std::string_view kColumns =
    "id, name, job_toml, status, priority, created_at, started_at, finished_at, attempts, "
    "progress_evaluations, best_cost, progress_updated_at, result_dir, error, worker_id, "
    "lease_expires_at, cancel_requested, job_file, base_dir, planned_evaluations, eta_s";

// Added after version 1 shipped; open() adds whichever are missing (ALTER TABLE ADD COLUMN).
struct AddedColumn {
  std::string_view name, definition;
};
constexpr std::array<AddedColumn, 4> kAddedColumns = {{
    {"job_file", "TEXT NOT NULL DEFAULT ''"},
    {"base_dir", "TEXT NOT NULL DEFAULT ''"},
    {"planned_evaluations", "INTEGER NOT NULL DEFAULT 0"},
    {"eta_s", "REAL"},
}};

// Added after version 1 shipped, like the columns above: open() creates it when missing.
constexpr std::string_view kReportsTable = R"sql(
CREATE TABLE IF NOT EXISTS reports (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  title TEXT NOT NULL,
  path TEXT NOT NULL,
  created_at REAL NOT NULL
);
)sql";

[[noreturn]] void throw_store_error(const sqlite::Error& e, const fs::path& file) {
  const std::string where = file.string() + ": ";
  if (e.is_busy()) {
    throw JobStoreLocked(where + "the job store is locked by another process; try again");
  }
  switch (e.primary_code()) {
    case SQLITE_NOTADB:
      throw JobStoreError(where + "not a quadtune job store (file is not a database)");
    case SQLITE_CORRUPT:
      throw JobStoreError(where + "the job store is damaged (" + e.sqlite_message() +
                          "); restore it from a backup (see docs/service.md)");
    case SQLITE_CANTOPEN: {
      // e.what() is "<path>: unable to open database file (<OS reason>)".
      const std::string detail = std::string(e.what()).substr(where.size());
      throw JobStoreError(where + "cannot open the job store: " + detail);
    }
    default: throw JobStoreError(e.what());
  }
}

JobRecord read_record(const sqlite::Statement& row, const fs::path& file) {
  JobRecord r;
  r.id = row.column_int64(0);
  r.name = row.column_text(1);
  r.job_toml = row.column_text(2);
  const std::string status = row.column_text(3);
  const auto parsed = parse_job_status(status);
  if (!parsed) {
    throw JobStoreError(file.string() + ": job " + std::to_string(r.id) + " has unknown status '" +
                        status + "'");
  }
  r.status = *parsed;
  r.priority = row.column_int(4);
  r.created_at = row.column_double(5);
  r.started_at = row.column_double(6);
  r.finished_at = row.column_double(7);
  r.attempts = row.column_int(8);
  r.progress_evaluations = static_cast<long>(row.column_int64(9));
  r.best_cost = row.column_optional_double(10);
  r.progress_updated_at = row.column_double(11);
  r.result_dir = row.column_text(12);
  r.error = row.column_text(13);
  r.worker_id = row.column_text(14);
  r.lease_expires_at = row.column_double(15);
  r.cancel_requested = row.column_int(16) != 0;
  r.job_file = row.column_text(17);
  r.base_dir = row.column_text(18);
  r.planned_evaluations = static_cast<long>(row.column_int64(19));
  r.eta_s = row.column_optional_double(20);
  return r;
}

void check_lease(const char* what, const std::string& worker_id, double lease_seconds) {
  if (worker_id.empty()) throw std::invalid_argument(std::string(what) + ": worker_id is empty");
  if (!(lease_seconds > 0.0) || !std::isfinite(lease_seconds)) {
    std::ostringstream msg;
    msg << what << ": lease_seconds = " << lease_seconds << ": must be positive and finite";
    throw std::invalid_argument(msg.str());
  }
}

std::string job_label(std::int64_t id) { return "job " + std::to_string(id); }

}  // namespace

std::string_view job_status_name(JobStatus status) {
  return kStatusNames.at(static_cast<std::size_t>(status));
}

std::optional<JobStatus> parse_job_status(std::string_view name) {
  for (std::size_t i = 0; i < kStatusNames.size(); ++i) {
    if (kStatusNames[i] == name) return static_cast<JobStatus>(i);
  }
  return std::nullopt;
}

bool is_terminal(JobStatus status) {
  return status == JobStatus::Done || status == JobStatus::Failed ||
         status == JobStatus::Cancelled;
}

std::optional<std::string> JobStoreOptions::validate() const {
  if (max_attempts < 1) {
    return "job_store.max_attempts = " + std::to_string(max_attempts) + ": must be at least 1";
  }
  if (busy_timeout_ms < 0) {
    return "job_store.busy_timeout_ms = " + std::to_string(busy_timeout_ms) +
           ": must be at least 0";
  }
  return std::nullopt;
}

// --- opening -----------------------------------------------------------------------------

JobStore::JobStore(fs::path file, sqlite::Db db, JobStoreOptions options)
    : file_(std::move(file)), db_(std::move(db)), options_(std::move(options)) {}

JobStore JobStore::open(const fs::path& file, bool create, JobStoreOptions options) {
  if (auto problem = options.validate()) throw std::invalid_argument(*problem);
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    if (!create) {
      throw JobStoreError(file.string() + ": no job store here (nothing has been submitted yet)");
    }
    const fs::path dir = file.parent_path();
    if (!dir.empty()) {
      fs::create_directories(dir, ec);
      if (ec) {
        throw JobStoreError(file.string() + ": cannot create the directory " + dir.string() +
                            ": " + ec.message());
      }
    }
  }
  try {
    auto db = sqlite::Db::open(file, create ? sqlite::OpenMode::ReadWriteCreate
                                            : sqlite::OpenMode::ReadWrite);
    db.set_busy_timeout(std::chrono::milliseconds(options.busy_timeout_ms));
    JobStore store(file, std::move(db), std::move(options));
    store.initialize_schema();
    return store;
  } catch (const sqlite::Error& e) {
    throw_store_error(e, file);
  }
}

JobStore JobStore::open_read_only(const fs::path& file, JobStoreOptions options) {
  if (auto problem = options.validate()) throw std::invalid_argument(*problem);
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    throw JobStoreError(file.string() + ": no job store here (nothing has been submitted yet)");
  }
  try {
    auto db = sqlite::Db::open(file, sqlite::OpenMode::ReadOnly);
    db.set_busy_timeout(std::chrono::milliseconds(options.busy_timeout_ms));
    // A second guard beside the open flag: no statement on this connection may write.
    db.exec("PRAGMA query_only = 1");
    JobStore store(file, std::move(db), std::move(options));
    const std::string where = file.string() + ": ";
    auto q = store.db_.prepare(
        "SELECT (SELECT application_id FROM pragma_application_id), "
        "(SELECT user_version FROM pragma_user_version)");
    q.step();  // reads the header: a file that is not a database fails here
    if (q.column_int64(0) != kApplicationId) {
      throw JobStoreError(where + "not a quadtune job store (an SQLite database of another kind)");
    }
    if (q.column_int64(1) > kSchemaVersion) {
      throw JobStoreError(where + "the job store has schema version " +
                          std::to_string(q.column_int64(1)) +
                          ", newer than this quadtune understands (" +
                          std::to_string(kSchemaVersion) + "); use a newer quadtune");
    }
    store.check_columns_present();
    return store;
  } catch (const sqlite::Error& e) {
    throw_store_error(e, file);
  }
}

void JobStore::check_columns_present() {
  for (const AddedColumn& c : kAddedColumns) {
    auto q = db_.prepare("SELECT count(*) FROM pragma_table_info('jobs') WHERE name = ?1");
    q.bind(1, c.name);
    q.step();
    if (q.column_int(0) == 0) {
      throw JobStoreError(file_.string() + ": the job store lacks the column " +
                          std::string(c.name) +
                          " (written by an older quadtune); run `quadtune status` once to add it");
    }
  }
}

void JobStore::initialize_schema() {
  const std::string where = file_.string() + ": ";
  if (db_.is_read_only()) {
    throw JobStoreError(where + "the job store is read-only (no write permission on the file?)");
  }
  // The first statement reads the header: a file that is not a database fails here.
  {
    auto mode = db_.prepare("PRAGMA journal_mode = WAL");
    const std::string journal = mode.step() ? mode.column_text(0) : std::string();
    if (journal != "wal") {
      throw JobStoreError(where + "cannot put the job store in WAL mode (journal_mode is '" +
                          journal + "')");
    }
  }
  // WAL with synchronous = NORMAL may lose the last commits on power loss; a submitted job
  // must survive that.
  db_.exec("PRAGMA synchronous = FULL");

  struct Header {
    std::int64_t application_id, user_version, objects;
  };
  auto read_header = [this] {
    Header h{};
    auto q = db_.prepare(
        "SELECT (SELECT application_id FROM pragma_application_id), "
        "(SELECT user_version FROM pragma_user_version), (SELECT count(*) FROM sqlite_schema)");
    q.step();
    h.application_id = q.column_int64(0);
    h.user_version = q.column_int64(1);
    h.objects = q.column_int64(2);
    return h;
  };

  Header h = read_header();
  if (h.application_id == 0 && h.user_version == 0 && h.objects == 0) {
    // Two processes may both find an empty file; the write lock decides who creates it.
    sqlite::Transaction tx(db_);
    h = read_header();
    if (h.application_id == 0 && h.user_version == 0 && h.objects == 0) {
      db_.exec(kSchema);
      db_.exec("PRAGMA application_id = " + std::to_string(kApplicationId));
      db_.exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
      tx.commit();
      h = read_header();
    }
  }
  if (h.application_id != kApplicationId) {
    throw JobStoreError(where + "not a quadtune job store (an SQLite database of another kind)");
  }
  if (h.user_version > kSchemaVersion) {
    throw JobStoreError(where + "the job store has schema version " +
                        std::to_string(h.user_version) +
                        ", newer than this quadtune understands (" +
                        std::to_string(kSchemaVersion) + "); use a newer quadtune");
  }
  if (h.user_version < 1) {
    throw JobStoreError(where + "not a quadtune job store (schema version " +
                        std::to_string(h.user_version) + ")");
  }
  add_missing_columns();
  add_missing_tables();
}

void JobStore::add_missing_tables() {
  auto q = db_.prepare("SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = 'reports'");
  q.step();
  if (q.column_int(0) != 0) return;  // the usual case: no write lock needed
  sqlite::Transaction tx(db_);
  db_.exec(kReportsTable);  // IF NOT EXISTS: another process may have created it meanwhile
  tx.commit();
}

void JobStore::add_missing_columns() {
  auto missing = [this] {
    std::vector<AddedColumn> out;
    for (const AddedColumn& c : kAddedColumns) {
      auto q = db_.prepare("SELECT count(*) FROM pragma_table_info('jobs') WHERE name = ?1");
      q.bind(1, c.name);
      q.step();
      if (q.column_int(0) == 0) out.push_back(c);
    }
    return out;
  };
  if (missing().empty()) return;  // the usual case: no write lock needed
  // Another process may be adding them too; the write lock decides, and we look again.
  sqlite::Transaction tx(db_);
  for (const AddedColumn& c : missing()) {
    db_.exec("ALTER TABLE jobs ADD COLUMN " + std::string(c.name) + " " +
             std::string(c.definition));
  }
  tx.commit();
}

// --- helpers -----------------------------------------------------------------------------

double JobStore::now() const {
  if (options_.clock) return options_.clock();
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

template <class F>
auto JobStore::guarded(F&& f) const -> decltype(f()) {
  try {
    return f();
  } catch (const sqlite::Error& e) {
    throw_store_error(e, file_);
  }
}

template <class F>
auto JobStore::write(F&& f) -> decltype(f()) {
  return guarded([&]() -> decltype(f()) {
    sqlite::Transaction tx(db_);
    if constexpr (std::is_void_v<decltype(f())>) {
      f();
      tx.commit();
    } else {
      auto result = f();
      tx.commit();
      return result;
    }
  });
}

std::optional<JobRecord> JobStore::get_locked(std::int64_t id) {
  auto q = db_.prepare("SELECT " + std::string(kColumns) + " FROM jobs WHERE id = ?1");
  q.bind(1, id);
  if (!q.step()) return std::nullopt;
  return read_record(q, file_);
}

// --- queries -----------------------------------------------------------------------------

std::int64_t JobStore::submit(std::string_view name, std::string_view job_toml, int priority) {
  return submit(name, job_toml, priority, JobSource{});
}

std::int64_t JobStore::submit(std::string_view name, std::string_view job_toml, int priority,
                              const JobSource& source) {
  return write([&] {
    auto ins = db_.prepare(
        "INSERT INTO jobs (name, job_toml, status, priority, created_at, job_file, base_dir) "
        "VALUES (?1, ?2, 'queued', ?3, ?4, ?5, ?6)");
    ins.bind(1, name).bind(2, job_toml).bind(3, priority).bind(4, now());
    ins.bind(5, std::string_view(source.file)).bind(6, std::string_view(source.base_dir));
    ins.run();
    return db_.last_insert_rowid();
  });
}

std::optional<JobRecord> JobStore::get(std::int64_t id) {
  return guarded([&] { return get_locked(id); });
}

std::vector<JobRecord> JobStore::list() {
  return guarded([&] {
    std::vector<JobRecord> jobs;
    auto q = db_.prepare("SELECT " + std::string(kColumns) + " FROM jobs ORDER BY id");
    while (q.step()) jobs.push_back(read_record(q, file_));
    return jobs;
  });
}

JobPage JobStore::list_page(const JobQuery& query) {
  return guarded([&] {
    JobPage page;
    {
      auto q = db_.prepare("SELECT status, count(*) FROM jobs GROUP BY status");
      while (q.step()) {
        if (const auto s = parse_job_status(q.column_text(0))) {
          page.counts[static_cast<std::size_t>(*s)] = static_cast<long>(q.column_int64(1));
        }
      }
    }
    if (query.status) {
      page.total = page.counts[static_cast<std::size_t>(*query.status)];
    } else {
      for (long c : page.counts) page.total += c;
    }
    // The job text can be large and the list never shows it: select '' in its place.
    std::string columns(kColumns);
    columns.replace(columns.find("job_toml"), std::string_view("job_toml").size(), "''");
    auto q = db_.prepare("SELECT " + columns +
                         " FROM jobs WHERE (?1 = '' OR status = ?1) ORDER BY id DESC "
                         "LIMIT ?2 OFFSET ?3");
    // A string, not a default string_view: SQLite binds a null pointer as NULL, not ''.
    const std::string status(query.status ? job_status_name(*query.status) : "");
    q.bind(1, std::string_view(status));
    q.bind(2, static_cast<std::int64_t>(std::max(0L, query.limit)));
    q.bind(3, static_cast<std::int64_t>(std::max(0L, query.offset)));
    while (q.step()) page.jobs.push_back(read_record(q, file_));
    return page;
  });
}

// --- study reports -----------------------------------------------------------------------

std::int64_t JobStore::register_report(std::string_view title, const fs::path& report_html) {
  return write([&] {
    auto ins = db_.prepare("INSERT INTO reports (title, path, created_at) VALUES (?1, ?2, ?3)");
    ins.bind(1, title).bind(2, std::string_view(report_html.string())).bind(3, now());
    ins.run();
    return db_.last_insert_rowid();
  });
}

namespace {
// A store opened read-only that no build with reports has written yet has no such table.
bool has_reports_table(sqlite::Db& db) {
  auto q = db.prepare("SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = 'reports'");
  q.step();
  return q.column_int(0) != 0;
}
ReportRecord read_report(const sqlite::Statement& q) {
  return {q.column_int64(0), q.column_text(1), q.column_text(2), q.column_double(3)};
}
}  // namespace

std::vector<ReportRecord> JobStore::list_reports() {
  return guarded([&] {
    std::vector<ReportRecord> out;
    if (!has_reports_table(db_)) return out;
    auto q = db_.prepare("SELECT id, title, path, created_at FROM reports ORDER BY id DESC");
    while (q.step()) out.push_back(read_report(q));
    return out;
  });
}

std::optional<ReportRecord> JobStore::get_report(std::int64_t id) {
  return guarded([&]() -> std::optional<ReportRecord> {
    if (!has_reports_table(db_)) return std::nullopt;
    auto q = db_.prepare("SELECT id, title, path, created_at FROM reports WHERE id = ?1");
    q.bind(1, id);
    if (!q.step()) return std::nullopt;
    return read_report(q);
  });
}

// --- the worker's side -------------------------------------------------------------------

int JobStore::requeue_expired_leases() {
  return write([&] { return requeue_expired_locked(now()); });
}

int JobStore::requeue_expired_locked(double t) {
  struct Expired {
    std::int64_t id;
    int attempts;
    std::string worker;
    bool cancel_requested;
  };
  std::vector<Expired> expired;
  {
    auto q = db_.prepare(
        "SELECT id, attempts, worker_id, cancel_requested FROM jobs "
        "WHERE status = 'running' AND lease_expires_at < ?1 ORDER BY id");
    q.bind(1, t);
    while (q.step()) {
      expired.push_back({q.column_int64(0), q.column_int(1), q.column_text(2),
                         q.column_int(3) != 0});
    }
  }
  for (const Expired& e : expired) {
    std::string status;
    std::string error;
    if (e.cancel_requested) {
      // The user wanted it stopped and nobody is running it any more: that is a cancel.
      status = "cancelled";
      error = "cancelled; worker " + e.worker + " stopped renewing its lease before confirming";
    } else if (e.attempts >= options_.max_attempts) {
      status = "failed";
      error = "lease expired " + std::to_string(e.attempts) +
              " times (worker died?); last worker: " + e.worker;
    } else {
      status = "queued";
      error = "lease of worker " + e.worker + " expired (attempt " + std::to_string(e.attempts) +
              " of " + std::to_string(options_.max_attempts) + "); re-queued";
    }
    auto u = db_.prepare(
        "UPDATE jobs SET status = ?2, error = ?3, lease_expires_at = 0, "
        "  finished_at = CASE WHEN ?2 = 'queued' THEN 0 ELSE ?4 END, "
        "  started_at = CASE WHEN ?2 = 'queued' THEN 0 ELSE started_at END, "
        "  worker_id = CASE WHEN ?2 = 'queued' THEN '' ELSE worker_id END "
        "WHERE id = ?1");
    u.bind(1, e.id).bind(2, status).bind(3, error).bind(4, t);
    u.run();
  }
  return static_cast<int>(expired.size());
}

std::optional<JobRecord> JobStore::claim_next(const std::string& worker_id,
                                              double lease_seconds) {
  check_lease("claim_next", worker_id, lease_seconds);
  return write([&]() -> std::optional<JobRecord> {
    const double t = now();
    requeue_expired_locked(t);
    std::int64_t id = 0;
    {
      auto pick = db_.prepare(
          "SELECT id FROM jobs WHERE status = 'queued' "
          "ORDER BY priority DESC, created_at, id LIMIT 1");
      if (!pick.step()) return std::nullopt;
      id = pick.column_int64(0);
    }
    auto u = db_.prepare(
        "UPDATE jobs SET status = 'running', attempts = attempts + 1, worker_id = ?2, "
        "  started_at = ?3, lease_expires_at = ?4, finished_at = 0, cancel_requested = 0, "
        "  progress_evaluations = 0, best_cost = NULL, progress_updated_at = 0, "
        "  planned_evaluations = 0, eta_s = NULL "
        "WHERE id = ?1");
    u.bind(1, id).bind(2, worker_id).bind(3, t).bind(4, t + lease_seconds);
    u.run();
    return get_locked(id);
  });
}

bool JobStore::renew_lease(std::int64_t id, const std::string& worker_id, double lease_seconds) {
  check_lease("renew_lease", worker_id, lease_seconds);
  return write([&] {
    auto u = db_.prepare(
        "UPDATE jobs SET lease_expires_at = ?3 "
        "WHERE id = ?1 AND status = 'running' AND worker_id = ?2");
    u.bind(1, id).bind(2, worker_id).bind(3, now() + lease_seconds);
    u.run();
    return db_.changes() == 1;
  });
}

bool JobStore::update_progress(std::int64_t id, const std::string& worker_id, long evaluations,
                               std::optional<double> best_cost) {
  return update_progress(id, worker_id, JobProgressReport{evaluations, best_cost, 0, {}});
}

bool JobStore::update_progress(std::int64_t id, const std::string& worker_id,
                               const JobProgressReport& report) {
  return write([&] {
    auto u = db_.prepare(
        "UPDATE jobs SET progress_evaluations = ?3, best_cost = ?4, progress_updated_at = ?5, "
        "  planned_evaluations = ?6, eta_s = ?7 "
        "WHERE id = ?1 AND status = 'running' AND worker_id = ?2");
    u.bind(1, id).bind(2, worker_id).bind(3, static_cast<std::int64_t>(report.evaluations));
    u.bind(4, report.best_cost).bind(5, now());
    u.bind(6, static_cast<std::int64_t>(report.planned_evaluations)).bind(7, report.eta_s);
    u.run();
    return db_.changes() == 1;
  });
}

bool JobStore::finish(std::int64_t id, const std::string& worker_id, JobStatus status,
                      const std::string& result_dir, const std::string& error) {
  if (!is_terminal(status)) {
    throw std::invalid_argument("finish: status '" + std::string(job_status_name(status)) +
                                "' is not done, failed or cancelled");
  }
  return write([&] {
    auto u = db_.prepare(
        "UPDATE jobs SET status = ?3, finished_at = ?4, error = ?5, lease_expires_at = 0, "
        "  result_dir = CASE WHEN ?6 = '' THEN result_dir ELSE ?6 END "
        "WHERE id = ?1 AND status = 'running' AND worker_id = ?2");
    u.bind(1, id).bind(2, worker_id).bind(3, job_status_name(status)).bind(4, now());
    u.bind(5, error).bind(6, result_dir);
    u.run();
    return db_.changes() == 1;
  });
}

bool JobStore::requeue(std::int64_t id, const std::string& worker_id) {
  return write([&] {
    auto u = db_.prepare(
        "UPDATE jobs SET "
        "  status = CASE WHEN cancel_requested THEN 'cancelled' ELSE 'queued' END, "
        "  finished_at = CASE WHEN cancel_requested THEN ?3 ELSE 0 END, "
        "  started_at = CASE WHEN cancel_requested THEN started_at ELSE 0 END, "
        "  worker_id = CASE WHEN cancel_requested THEN worker_id ELSE '' END, "
        "  attempts = CASE WHEN cancel_requested THEN attempts ELSE max(attempts - 1, 0) END, "
        "  progress_evaluations = CASE WHEN cancel_requested THEN progress_evaluations ELSE 0 END, "
        "  best_cost = CASE WHEN cancel_requested THEN best_cost ELSE NULL END, "
        "  progress_updated_at = CASE WHEN cancel_requested THEN progress_updated_at ELSE 0 END, "
        "  planned_evaluations = CASE WHEN cancel_requested THEN planned_evaluations ELSE 0 END, "
        "  eta_s = CASE WHEN cancel_requested THEN eta_s ELSE NULL END, "
        "  lease_expires_at = 0 "
        "WHERE id = ?1 AND status = 'running' AND worker_id = ?2");
    u.bind(1, id).bind(2, worker_id).bind(3, now());
    u.run();
    return db_.changes() == 1;
  });
}

// --- the user's side ---------------------------------------------------------------------

CancelResult JobStore::request_cancel(std::int64_t id) {
  return write([&] {
    CancelResult r;
    const auto job = get_locked(id);
    if (!job) {
      r.message = "no " + job_label(id);
      return r;
    }
    r.status = job->status;
    switch (job->status) {
      case JobStatus::Queued: {
        auto u = db_.prepare(
            "UPDATE jobs SET status = 'cancelled', finished_at = ?2, cancel_requested = 1 "
            "WHERE id = ?1");
        u.bind(1, id).bind(2, now());
        u.run();
        r.outcome = CancelOutcome::Cancelled;
        r.status = JobStatus::Cancelled;
        r.message = job_label(id) + " cancelled (it was queued)";
        break;
      }
      case JobStatus::Running: {
        auto u = db_.prepare("UPDATE jobs SET cancel_requested = 1 WHERE id = ?1");
        u.bind(1, id);
        u.run();
        r.outcome = CancelOutcome::StopRequested;
        r.message = job_label(id) + " is running on worker " + job->worker_id +
                    (job->cancel_requested ? "; cancellation was already requested"
                                           : "; it will stop after its current batch");
        break;
      }
      case JobStatus::Done:
      case JobStatus::Failed:
      case JobStatus::Cancelled:
        r.outcome = CancelOutcome::AlreadyFinished;
        r.message = job_label(id) + " has already finished (" +
                    std::string(job_status_name(job->status)) + ")";
        break;
    }
    return r;
  });
}

bool JobStore::is_cancel_requested(std::int64_t id) {
  return guarded([&] {
    auto q = db_.prepare("SELECT cancel_requested, status FROM jobs WHERE id = ?1");
    q.bind(1, id);
    if (!q.step()) throw JobStoreError(file_.string() + ": no " + job_label(id));
    return q.column_int(0) != 0 || q.column_text(1) == "cancelled";
  });
}

void JobStore::set_result_dir(std::int64_t id, const std::string& dir) {
  write([&] {
    auto u = db_.prepare("UPDATE jobs SET result_dir = ?2 WHERE id = ?1");
    u.bind(1, id).bind(2, dir);
    u.run();
    if (db_.changes() != 1) throw JobStoreError(file_.string() + ": no " + job_label(id));
  });
}

}  // namespace quadtune
