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

}  // namespace

BENCHMARK_MAIN();
