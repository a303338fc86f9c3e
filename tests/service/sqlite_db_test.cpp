#include "service/sqlite_db.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <sqlite3.h>

namespace fs = std::filesystem;
using namespace quadtune::sqlite;
using namespace std::chrono_literals;

namespace {

class SqliteDbTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "quadtune_sqlite_db_test_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path file(const char* name = "test.sqlite3") const { return dir_ / name; }

  fs::path dir_;
};

TEST_F(SqliteDbTest, BindsAndReadsEveryColumnType) {
  Db db = Db::open(file());
  db.exec("CREATE TABLE t (i INTEGER, big INTEGER, d REAL, s TEXT, n REAL, o REAL)");
  auto ins = db.prepare("INSERT INTO t VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  const std::string text("with\0nul", 8);
  ins.bind(1, 42).bind(2, std::int64_t{1} << 40).bind(3, 2.5).bind(4, text).bind(5, nullptr);
  ins.bind(6, std::optional<double>(-1.25));
  ins.run();
  EXPECT_EQ(db.changes(), 1);
  EXPECT_EQ(db.last_insert_rowid(), 1);

  auto q = db.prepare("SELECT i, big, d, s, n, o FROM t");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_count(), 6);
  EXPECT_EQ(q.column_int(0), 42);
  EXPECT_EQ(q.column_int64(1), std::int64_t{1} << 40);
  EXPECT_EQ(q.column_double(2), 2.5);
  EXPECT_EQ(q.column_text(3), text);
  EXPECT_TRUE(q.column_is_null(4));
  EXPECT_EQ(q.column_text(4), "");
  EXPECT_EQ(q.column_optional_double(4), std::nullopt);
  EXPECT_EQ(q.column_optional_double(5), -1.25);
  EXPECT_FALSE(q.step());
}

TEST_F(SqliteDbTest, ResetStatementRunsAgainWithNewBindings) {
  Db db = Db::open(file());
  db.exec("CREATE TABLE t (x INTEGER)");
  auto ins = db.prepare("INSERT INTO t VALUES (?1)");
  for (int x : {1, 2, 3}) {
    ins.reset();
    ins.bind(1, x).run();
  }
  auto q = db.prepare("SELECT sum(x) FROM t");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_int(0), 6);
}

TEST_F(SqliteDbTest, TransactionRollsBackUnlessCommitted) {
  Db db = Db::open(file());
  db.exec("CREATE TABLE t (x INTEGER)");
  {
    Transaction tx(db);
    EXPECT_TRUE(db.in_transaction());
    db.exec("INSERT INTO t VALUES (1)");
  }
  EXPECT_FALSE(db.in_transaction());
  auto q = db.prepare("SELECT count(*) FROM t");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_int(0), 0);
}

TEST_F(SqliteDbTest, CommittedTransactionSurvivesReopening) {
  {
    Db db = Db::open(file());
    db.exec("CREATE TABLE t (x INTEGER)");
    Transaction tx(db);
    db.exec("INSERT INTO t VALUES (7)");
    tx.commit();
  }
  Db db = Db::open(file(), OpenMode::ReadOnly);
  EXPECT_TRUE(db.is_read_only());
  auto q = db.prepare("SELECT x FROM t");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_int(0), 7);
}

TEST_F(SqliteDbTest, ErrorCarriesPathAndSqliteMessage) {
  Db db = Db::open(file());
  try {
    db.prepare("SELEC 1");
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.primary_code(), SQLITE_ERROR);
    EXPECT_EQ(e.sqlite_message(), "near \"SELEC\": syntax error");
    EXPECT_EQ(e.path(), file());
    EXPECT_EQ(std::string(e.what()), file().string() + ": near \"SELEC\": syntax error");
  }
}

TEST_F(SqliteDbTest, ConstraintViolationInStepIsAnError) {
  Db db = Db::open(file());
  db.exec("CREATE TABLE t (x INTEGER PRIMARY KEY)");
  db.exec("INSERT INTO t VALUES (1)");
  auto ins = db.prepare("INSERT INTO t VALUES (1)");
  try {
    ins.run();
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.primary_code(), SQLITE_CONSTRAINT);
    EXPECT_EQ(std::string(e.what()), file().string() + ": UNIQUE constraint failed: t.x");
  }
}

TEST_F(SqliteDbTest, OpeningMissingFileWithoutCreateNamesTheFileAndTheReason) {
  try {
    Db::open(file("absent.sqlite3"), OpenMode::ReadWrite);
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.primary_code(), SQLITE_CANTOPEN);
    EXPECT_EQ(std::string(e.what()), file("absent.sqlite3").string() +
                                         ": unable to open database file (No such file or "
                                         "directory)");
  }
  EXPECT_FALSE(fs::exists(file("absent.sqlite3")));
}

TEST_F(SqliteDbTest, GarbageFileIsReportedAsNotADatabase) {
  {
    std::ofstream out(file("garbage.sqlite3"), std::ios::binary);
    for (int i = 0; i < 200; ++i) out << "this is not a database, just some text\n";
  }
  Db db = Db::open(file("garbage.sqlite3"));  // the header is read lazily
  try {
    db.exec("SELECT count(*) FROM sqlite_schema");
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.primary_code(), SQLITE_NOTADB);
    EXPECT_EQ(std::string(e.what()), file("garbage.sqlite3").string() + ": file is not a database");
  }
}

TEST_F(SqliteDbTest, ImmediateTransactionTimesOutWhileAnotherConnectionHoldsTheLock) {
  Db holder = Db::open(file());
  holder.exec("PRAGMA journal_mode = WAL; CREATE TABLE t (x INTEGER)");
  Db waiter = Db::open(file());
  waiter.set_busy_timeout(50ms);
  Transaction hold(holder, TransactionMode::Exclusive);
  try {
    Transaction tx(waiter);
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_TRUE(e.is_busy());
    EXPECT_EQ(std::string(e.what()), file().string() + ": database is locked");
  }
  EXPECT_FALSE(waiter.in_transaction());
  // In WAL mode a writer does not block readers.
  auto q = waiter.prepare("SELECT count(*) FROM t");
  EXPECT_TRUE(q.step());
}

TEST_F(SqliteDbTest, MovedConnectionKeepsWorking) {
  Db a = Db::open(file());
  a.exec("CREATE TABLE t (x INTEGER)");
  Db b = std::move(a);
  b.exec("INSERT INTO t VALUES (3)");
  EXPECT_EQ(b.path(), file());
  auto q = b.prepare("SELECT x FROM t");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_int(0), 3);
}

}  // namespace
