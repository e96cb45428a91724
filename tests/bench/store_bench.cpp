// Cohort reports on a 200-trainee x 100-attempt database (issue 16: CSV <= 1 s, PDF <= 3 s).
// The database is built once (assess::FillDemo, seed 1, one cohort of all 200 trainees so the
// report covers every attempt); each iteration reads the cohort through the store (access
// check, queries, audit entry) and writes the file.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "assess/demo.h"
#include "demo_content.h"
#include "assess/report.h"
#include "session/shipped.h"

namespace {

struct BenchDb {
  std::string dir, path;
  std::optional<assess::Store> store;
  assess::Actor admin;
  BenchDb() {
    char t[] = "/tmp/irsim_store_bench_XXXXXX";
    dir = mkdtemp(t);
    path = dir + "/bench.db";
    assess::OpenOptions o;
    o.create = true;
    store.emplace(std::move(assess::Store::Open(path, o)).value());
    admin = *store->SetupAdmin("admin", "bench password", 0);
    assess::DemoOptions d = testdemo::Options();
    d.trainees = 200;
    d.attempts = 100;
    d.seed = 1;
    d.cohort_size = 0;
    if (auto st = assess::FillDemo(*store, admin, d); !st) std::abort();
  }
  ~BenchDb() {
    store.reset();
    std::filesystem::remove_all(dir);
  }
};

BenchDb& Db() {
  static BenchDb db;
  return db;
}

void BM_CohortCsv200x100(benchmark::State& state) {
  auto& db = Db();
  const std::string out = db.dir + "/report.csv";
  for (auto _ : state) {
    auto d = db.store->ReadCohort(db.admin, "PCI 2026 A", 0, 0, "csv bench");
    if (!d || d->attempts.size() != 20000) state.SkipWithError("cohort read failed");
    if (!assess::WriteCohortCsv(*d, out)) state.SkipWithError("csv write failed");
  }
  state.counters["MB"] = std::filesystem::file_size(out) / 1e6;
}
BENCHMARK(BM_CohortCsv200x100)->Unit(benchmark::kMillisecond);

void BM_CohortPdf200x100(benchmark::State& state) {
  auto& db = Db();
  const std::string out = db.dir + "/report.pdf";
  for (auto _ : state) {
    auto d = db.store->ReadCohort(db.admin, "PCI 2026 A", 0, 0, "pdf bench");
    if (!d || d->attempts.size() != 20000) state.SkipWithError("cohort read failed");
    if (!assess::WriteCohortPdf(*d, out)) state.SkipWithError("pdf write failed");
  }
  state.counters["MB"] = std::filesystem::file_size(out) / 1e6;
}
BENCHMARK(BM_CohortPdf200x100)->Unit(benchmark::kMillisecond);

void BM_CohortRead200x100(benchmark::State& state) {
  auto& db = Db();
  for (auto _ : state) {
    auto d = db.store->ReadCohort(db.admin, "PCI 2026 A", 0, 0, "read bench");
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_CohortRead200x100)->Unit(benchmark::kMillisecond);

// Issue 23: a refused login costs the same for an unknown name as for a wrong password (both
// run one argon2id check), so names cannot be probed by timing. The admin exists; "nobody" not.
void BM_LoginWrongPassword(benchmark::State& state) {
  auto& db = Db();
  for (auto _ : state)
    if (db.store->Login("admin", "not the password", 0)) state.SkipWithError("login accepted");
}
BENCHMARK(BM_LoginWrongPassword)->Unit(benchmark::kMillisecond);

void BM_LoginUnknownName(benchmark::State& state) {
  auto& db = Db();
  for (auto _ : state)
    if (db.store->Login("nobody", "not the password", 0)) state.SkipWithError("login accepted");
}
BENCHMARK(BM_LoginUnknownName)->Unit(benchmark::kMillisecond);

// `irsim db init` as the command does it (app/cli/db_cmd.cpp): a new database file (schema,
// migrations), the admin (argon2id), the shipped exercises and curricula registered (their files
// validated once: LoadExercises is read per call, as each command run reads them); then opening
// that database again as every command and the window open one (ExistingDbOptions: the schema
// checked, interrupted attempts recovered, the shipped exercises compared to the registered ones),
// and opening the 200 x 100 demo database.
void BM_DbInitWithShippedExercises(benchmark::State& state) {
  char t[] = "/tmp/irsim_init_bench_XXXXXX";
  const std::string dir = mkdtemp(t);
  int n = 0;
  for (auto _ : state) {
    const std::string path = dir + "/init" + std::to_string(n++) + ".db";
    assess::OpenOptions o;
    o.create = true;
    auto s = assess::Store::Open(path, o);
    if (!s) { state.SkipWithError(s.error().message.c_str()); break; }
    auto a = s->SetupAdmin("admin", "bench password", app::WallMs());
    if (!a) { state.SkipWithError(a.error().message.c_str()); break; }
    const app::Registered r = app::RegisterShipped(*s, *a);
    if (!r.problems.empty() || r.exercises == 0) { state.SkipWithError("the shipped exercises did not register"); break; }
    state.counters["exercises"] = r.exercises;
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_DbInitWithShippedExercises)->Unit(benchmark::kMillisecond);

void BM_DbOpenAfterInit(benchmark::State& state) {
  char t[] = "/tmp/irsim_open_bench_XXXXXX";
  const std::string dir = mkdtemp(t), path = dir + "/trainees.db";
  {
    assess::OpenOptions o;
    o.create = true;
    auto s = assess::Store::Open(path, o);
    if (!s) return state.SkipWithError(s.error().message.c_str());
    auto a = s->SetupAdmin("admin", "bench password", app::WallMs());
    if (!a) return state.SkipWithError(a.error().message.c_str());
    if (!app::RegisterShipped(*s, *a).problems.empty()) return state.SkipWithError("the shipped exercises did not register");
  }
  for (auto _ : state) {
    auto s = assess::Store::Open(path, app::ExistingDbOptions());
    if (!s) state.SkipWithError(s.error().message.c_str());
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_DbOpenAfterInit)->Unit(benchmark::kMillisecond);

void BM_DbOpenDemo200x100(benchmark::State& state) {
  auto& db = Db();
  for (auto _ : state) {
    auto s = assess::Store::Open(db.path, app::ExistingDbOptions());
    if (!s) state.SkipWithError(s.error().message.c_str());
  }
}
BENCHMARK(BM_DbOpenDemo200x100)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
