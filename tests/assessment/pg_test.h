// The store's tests on PostgreSQL: with IRSIM_TEST_PG_HOST set (ctest's pg. tests, the socket
// folder of the cluster tests/assessment/pg_cluster.sh started), a fixture's database is a fresh
// database on that server instead of a file. Each is created from a template (PostgreSQL copies
// it in milliseconds) and dropped when the test ends.
#pragma once

#include <gtest/gtest.h>
#include <libpq-fe.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <string>

namespace assesstest {

/// The test cluster's socket folder; "" when the tests run on SQLite files.
inline std::string PgHost() {
  const char* h = std::getenv("IRSIM_TEST_PG_HOST");
  return h ? h : "";
}
inline bool OnPg() { return !PgHost().empty(); }

/// The connection URI of database `db` on the test cluster as `user` (the socket folder
/// percent-encoded as the host, so the string needs no shell quoting).
inline std::string PgUri(const std::string& db, const std::string& user = "postgres") {
  std::string host;
  for (char c : PgHost()) host += c == '/' ? std::string("%2F") : std::string(1, c);
  return "postgresql://" + user + "@" + host + ":5432/" + db;
}

/// Runs `sql` on the cluster's database `db` (its maintenance database by default) as the
/// superuser; "" or the server's message.
inline std::string PgAdmin(const std::string& sql, const std::string& db = "postgres") {
  PGconn* c = PQconnectdb(PgUri(db).c_str());
  std::string err;
  if (PQstatus(c) != CONNECTION_OK) err = PQerrorMessage(c);
  else {
    PQsetNoticeProcessor(c, [](void*, const char*) {}, nullptr);  // "does not exist, skipping"
    PGresult* r = PQexec(c, sql.c_str());
    if (PQresultStatus(r) != PGRES_COMMAND_OK && PQresultStatus(r) != PGRES_TUPLES_OK) err = PQresultErrorMessage(r);
    PQclear(r);
  }
  PQfinish(c);
  return err;
}

/// A new database name, unique on the cluster (pid and a counter).
inline std::string PgNewName(const std::string& stem = "t") {
  static std::atomic<int> n{0};
  return stem + "_" + std::to_string(::getpid()) + "_" + std::to_string(n++);
}

/// A fresh database (empty, or a copy of `tmpl`), dropped on destruction.
class PgDatabase {
 public:
  explicit PgDatabase(const std::string& tmpl = "") : name_(PgNewName()) { Create(tmpl); }
  ~PgDatabase() { PgAdmin("DROP DATABASE IF EXISTS " + name_ + " WITH (FORCE)"); }
  PgDatabase(const PgDatabase&) = delete;
  PgDatabase& operator=(const PgDatabase&) = delete;
  /// Replaces the database with a copy of `tmpl` ("" = empty).
  void Create(const std::string& tmpl) {
    PgAdmin("DROP DATABASE IF EXISTS " + name_ + " WITH (FORCE)");
    const std::string err = PgAdmin("CREATE DATABASE " + name_ + (tmpl.empty() ? "" : " TEMPLATE " + tmpl) +
                                    " STRATEGY FILE_COPY");
    EXPECT_EQ(err, "") << "creating the test database " << name_ << " on " << PgHost();
  }
  const std::string& name() const { return name_; }
  std::string uri() const { return PgUri(name_); }

 private:
  std::string name_;
};

}  // namespace assesstest
