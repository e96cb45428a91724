// Crash safety (issue 16): a real child process runs an attempt, journaling its record and
// metrics, and is killed with SIGKILL mid-attempt. The next open marks the attempt incomplete,
// keeps the record up to the last journal before the kill, and the file passes integrity_check.
#include <gmock/gmock.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>

#include "store_fixture.h"

using namespace assess;
using assesstest::kPw;
using assesstest::StoreTest;

namespace {

int64_t WallMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// the record the child has journaled after `n` journals: deterministic, so the parent can check it
std::string RecordAfter(int n) {
  std::string r;
  for (int i = 0; i < n; ++i) r += "tick " + std::to_string(i) + " push 1.5 mm/s;";
  return r;
}

// the child: log in, begin, then journal every 20 ms of wall time (the store's JournalTimer at a
// shorter interval than the 1 s bound) and tell the parent each journal that committed
[[noreturn]] void Child(const std::string& path, int fd) {
  auto s = Store::Open(path);
  if (!s.ok()) _exit(3);
  auto tom = s->Login("tom", kPw, 0);
  if (!tom.ok()) _exit(4);
  auto id = s->BeginAttempt(*tom, "pci.engage_lmca", 1, WallMs());
  if (!id.ok()) _exit(5);
  JournalTimer timer(20);
  for (int n = 1;; ) {
    const int64_t now = WallMs();
    if (!timer.Due(now)) continue;
    Journal j{now, RecordAfter(n), {{"fluoro_time_s", 0.5 * n, "s"}, {"journals", double(n), ""}}};
    if (!s->JournalAttempt(*tom, *id, j).ok()) _exit(6);
    if (write(fd, &n, sizeof n) != sizeof n) _exit(7);
    ++n;
  }
}

}  // namespace

TEST_F(StoreTest, AKilledAttemptIsMarkedIncompleteWithItsRecordKept) {
  {
    auto s = OpenCohorts();
    Attempt(s, As(s, "tia"), 88);  // a finished attempt that must come through unchanged
  }
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(fds[0]);
    Child(path_, fds[1]);
  }
  close(fds[1]);
  // wait until the child has committed 10 journals, then kill it mid-attempt
  int last = 0, n = 0;
  while (last < 10 && read(fds[0], &n, sizeof n) == sizeof n) last = n;
  ASSERT_EQ(last, 10) << "the child stopped early";
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_EQ(WTERMSIG(status), SIGKILL);
  // journals committed after the last one the parent read (the pipe's backlog) count too
  while (read(fds[0], &n, sizeof n) == sizeof n) last = n;
  close(fds[0]);

  auto s = Store::Open(path_);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->recovered_attempts(), 1);
  auto root = As(*s, "root");
  auto list = s->ListAttempts(root, AttemptFilter{"tom", "", "", 0, 0});
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 1u);
  const AttemptRow& row = (*list)[0];
  EXPECT_EQ(row.status, AttemptStatus::Incomplete);
  EXPECT_FALSE(row.pass);
  EXPECT_GE(row.end_ms, row.start_ms);
  // the record is the one of the last journal that committed: `last`, or one more the child
  // committed between its write to the pipe and the kill
  auto rec = s->ReadRecord(root, row.id);
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  EXPECT_TRUE(*rec == RecordAfter(last) || *rec == RecordAfter(last + 1)) << rec->size() << " bytes";
  auto d = s->GetAttempt(root, row.id);
  ASSERT_EQ(d->metrics.size(), 2u);
  EXPECT_GE(d->metrics[1].value, last);  // "journals"
  auto c = s->Check();
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->integrity, "ok");
  EXPECT_EQ(c->attempts_incomplete, 1);
  EXPECT_EQ(c->attempts_complete, 1);
  EXPECT_EQ(c->attempts_running, 0);
  // a second open finds nothing more to recover
  auto again = Store::Open(path_);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->recovered_attempts(), 0);
}

TEST_F(StoreTest, ARunningAttemptOfALiveProcessIsNotRecovered) {
  auto s = OpenCohorts();
  auto tom = As(s, "tom");
  auto id = s.BeginAttempt(tom, "pci.engage_lmca", 1, 0);
  ASSERT_TRUE(id.ok());
  // a second connection (an instructor's screen) opening meanwhile leaves it running
  auto other = Store::Open(path_);
  ASSERT_TRUE(other.ok());
  EXPECT_EQ(other->recovered_attempts(), 0);
  EXPECT_EQ(s.GetAttempt(tom, *id)->row.status, AttemptStatus::Running);
}
