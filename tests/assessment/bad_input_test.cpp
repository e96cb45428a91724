// Bad input to the store (issue 16): a corrupt or foreign file, a newer schema, a locked
// database, a full disk during a write, a truncated or edited replay record, a report on a
// cohort that does not exist. Each gets a clear message and nothing stored is lost or changed.
#include <gmock/gmock.h>

#include <fstream>
#include <sstream>

#include "store_fixture.h"

using namespace assess;
using assesstest::kPw;
using assesstest::StoreTest;
using ::testing::HasSubstr;

namespace {

using simtest::ReadFile;

void Exec(sqlite3* db, const char* q) { ASSERT_EQ(sqlite3_exec(db, q, nullptr, nullptr, nullptr), SQLITE_OK) << q; }

}  // namespace

TEST_F(StoreTest, AFileThatIsNotADatabaseIsRefusedAndLeftAlone) {
  const std::string text = "trainee,score\ntom,80\n" + std::string(2000, 'x');
  std::ofstream(path_) << text;
  auto s = Store::Open(path_);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error().message, HasSubstr(path_));
  EXPECT_THAT(s.error().message, HasSubstr("not an SQLite database"));
  EXPECT_EQ(ReadFile(path_), text);
  // create=true does not overwrite it either
  OpenOptions o;
  o.create = true;
  EXPECT_FALSE(Store::Open(path_, o).ok());
  EXPECT_EQ(ReadFile(path_), text);
}

TEST_F(StoreTest, AnotherProgramsSqliteFileIsRefusedAndLeftAlone) {
  sqlite3* db = Raw();
  Exec(db, "CREATE TABLE photos(id INTEGER PRIMARY KEY, path TEXT); INSERT INTO photos(path) VALUES('a.jpg')");
  sqlite3_close(db);
  const std::string before = ReadFile(path_);
  auto s = Store::Open(path_);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error().message, HasSubstr("not an IR Trainer one"));
  EXPECT_EQ(ReadFile(path_), before);
}

TEST_F(StoreTest, ACorruptDatabaseIsRefusedAndNotChanged) {
  {
    auto s = OpenCohorts();
    auto tom = As(s, "tom");
    for (int i = 0; i < 40; ++i) Attempt(s, tom, i);
  }
  // checkpoint the WAL into the file, then overwrite the middle of it (pages of the tables)
  sqlite3* db = Raw();
  Exec(db, "PRAGMA wal_checkpoint(TRUNCATE)");
  sqlite3_close(db);
  std::string bytes = ReadFile(path_);
  ASSERT_GT(bytes.size(), 8192u);
  for (size_t i = 4096 + 100; i < bytes.size() - 4096; i += 7) bytes[i] = static_cast<char>(0xA5);
  std::ofstream(path_, std::ios::binary) << bytes;
  auto s = Store::Open(path_);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error().message, HasSubstr("corrupt"));
  EXPECT_THAT(s.error().message, HasSubstr(path_));
  EXPECT_EQ(ReadFile(path_), bytes);
  // `db check` opens without the check and reports the damage
  OpenOptions o;
  o.check = false;
  auto c = Store::Open(path_, o);
  if (c.ok()) {
    auto r = c->Check();
    if (r.ok()) {
      EXPECT_FALSE(r->integrity_ok);
    } else {
      EXPECT_THAT(r.error().message, HasSubstr("corrupt"));
    }
  }
}

TEST_F(StoreTest, ANewerSchemaIsRefusedAndNotChanged) {
  { auto s = OpenCohorts(); }
  sqlite3* db = Raw();
  Exec(db, ("PRAGMA user_version = " + std::to_string(SchemaVersion() + 1)).c_str());
  Exec(db, "PRAGMA wal_checkpoint(TRUNCATE)");
  sqlite3_close(db);
  const std::string before = ReadFile(path_);
  auto s = Store::Open(path_);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error().message, HasSubstr("schema version " + std::to_string(SchemaVersion() + 1) +
                                           " is newer than this build's " + std::to_string(SchemaVersion())));
  EXPECT_EQ(ReadFile(path_), before);
}

TEST_F(StoreTest, ALockedDatabaseWaitsThenSaysSoAndLosesNothing) {
  OpenOptions o;
  o.busy_timeout_ms = 200;
  auto s = OpenCohorts(o);
  auto tom = As(s, "tom");
  const int64_t id = Attempt(s, tom, 77);
  // another process holds the write lock
  sqlite3* db = Raw();
  Exec(db, "BEGIN EXCLUSIVE");
  auto r = s.BeginAttempt(tom, "pci.engage_lmca", 1, 5);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("locked by another process (waited 200 ms)"));
  Exec(db, "ROLLBACK");
  sqlite3_close(db);
  // after the lock: the stored attempt is intact, and writing works again
  EXPECT_DOUBLE_EQ(s.GetAttempt(tom, id)->row.score, 77);
  EXPECT_TRUE(s.BeginAttempt(tom, "pci.engage_lmca", 1, 6).ok());
  EXPECT_EQ(s.ListAttempts(tom, {})->size(), 2u);
}

TEST_F(StoreTest, AFullDiskDuringAWriteStoresNothingOfItAndKeepsTheRest) {
  OpenOptions o;
  o.max_bytes = 256 * 1024;  // a quota: PRAGMA max_page_count, the same SQLITE_FULL a full disk gives
  auto s = OpenCohorts(o);
  auto tom = As(s, "tom");
  const int64_t kept = Attempt(s, tom, 66);
  auto id = s.BeginAttempt(tom, "pci.engage_lmca", 1, 0);
  ASSERT_TRUE(id.ok());
  ASSERT_TRUE(s.JournalAttempt(tom, *id, Journal{1000, std::string(1000, 'a'), {{"m", 1, ""}}}).ok());
  // a journal bigger than the quota
  auto full = s.JournalAttempt(tom, *id, Journal{2000, std::string(400 * 1024, 'b'), {{"m", 2, ""}}});
  ASSERT_FALSE(full.ok());
  EXPECT_THAT(full.error().message, HasSubstr("full"));
  EXPECT_THAT(full.error().message, HasSubstr("262144 bytes"));
  // the previous journal and the finished attempt are intact
  EXPECT_EQ(*s.ReadRecord(tom, *id), std::string(1000, 'a'));
  EXPECT_DOUBLE_EQ(s.GetAttempt(tom, *id)->metrics[0].value, 1);
  EXPECT_EQ(*s.ReadRecord(tom, kept), "replay:tom:66.000000");
  EXPECT_EQ(s.Check()->integrity, "ok");
  // a write that fits still works
  EXPECT_TRUE(s.JournalAttempt(tom, *id, Journal{3000, std::string(2000, 'c'), {}}).ok());
}

TEST_F(StoreTest, AFullTmpfsDuringAWriteStoresNothingOfItAndKeepsTheRest) {
  // a real full file system: a 1 MiB tmpfs (needs root to mount; the quota test above covers the rest)
  const std::string mnt = dir_ + "/small";
  std::filesystem::create_directory(mnt);
  if (geteuid() != 0 || system(("mount -t tmpfs -o size=1m tmpfs " + mnt + " 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (not root or no permission)";
  {
    OpenOptions o;
    o.create = true;
    auto s = Store::Open(mnt + "/t.db", o);
    ASSERT_TRUE(s.ok()) << s.error().message;
    auto root = s->SetupAdmin("root", kPw, 0);
    ExerciseDesc e{"pci.x", 1, "x", "PCI", 1, "s", 70, 90, 3, {}};
    ASSERT_TRUE(s->AddExercise(*root, e).ok());
    auto id = s->BeginAttempt(*root, "pci.x", 1, 0);
    ASSERT_TRUE(s->JournalAttempt(*root, *id, Journal{1, "first", {}}).ok());
    Status st = sim::Ok{};
    for (int i = 0; i < 20 && st.ok(); ++i)
      st = s->JournalAttempt(*root, *id, Journal{2, std::string(300 * 1024, 'z'), {}});
    // either the WAL or the file hits the limit; the message says the disk is full
    EXPECT_FALSE(st.ok());
    if (!st.ok()) {
      EXPECT_THAT(st.error().message, ::testing::AnyOf(HasSubstr("full"), HasSubstr("refused")));
    }
  }
  {
    auto s = Store::Open(mnt + "/t.db");
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_EQ(s->Check()->integrity, "ok");
  }
  EXPECT_EQ(system(("umount " + mnt).c_str()), 0);
}

TEST_F(StoreTest, ATruncatedOrEditedReplayRecordIsRefusedAndTheRestKept) {
  auto s = OpenCohorts();
  auto tom = As(s, "tom");
  const int64_t a = Attempt(s, tom, 80), b = Attempt(s, tom, 81), c = Attempt(s, tom, 82);
  sqlite3* db = Raw();
  Exec(db, ("UPDATE replay_records SET data = substr(data, 1, 5) WHERE attempt_id = " + std::to_string(a)).c_str());
  Exec(db, ("UPDATE replay_records SET data = CAST(replace(data, 'tom', 'ann') AS BLOB) WHERE attempt_id = " +
            std::to_string(b)).c_str());
  sqlite3_close(db);
  auto ra = s.ReadRecord(tom, a);
  ASSERT_FALSE(ra.ok());
  EXPECT_THAT(ra.error().message, HasSubstr("replay record of attempt " + std::to_string(a) + " is truncated: 5 bytes"));
  auto rb = s.ReadRecord(tom, b);
  ASSERT_FALSE(rb.ok());
  EXPECT_THAT(rb.error().message, HasSubstr("fails its SHA-256 checksum"));
  // the attempts' other data still reads, flagged; the good record is untouched
  auto d = s.GetAttempt(tom, a);
  ASSERT_TRUE(d.ok());
  EXPECT_FALSE(d->record_ok);
  EXPECT_THAT(d->record_problem, HasSubstr("truncated"));
  EXPECT_DOUBLE_EQ(d->row.score, 80);
  EXPECT_EQ(*s.ReadRecord(tom, c), "replay:tom:82.000000");
  EXPECT_EQ(s.Check()->records_bad, 2);
}

TEST_F(StoreTest, AReportOnAMissingCohortNamesIt) {
  auto s = OpenCohorts();
  auto r = s.ReadCohort(admin_, "Z", 0, 0, "csv");
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("no cohort named 'Z'"));
}
