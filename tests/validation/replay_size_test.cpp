// Issue 15 in full (validation label): a 10-minute scripted attempt's record is at most 2 MB and
// decodes to the same frames. ctest runs its first 2 minutes (tests/app/replay_test.cpp).
#include <gtest/gtest.h>

#include <string>

#include "assess/replay.h"
#include "cli/exercise_run.h"
#include "session/exercise_session.h"
#include "figures.h"

TEST(ReplaySize, TenMinuteAttemptWithinTwoMegabytes) {
  auto entry = app::FindExercise("pci-diagnostic-left");
  ASSERT_TRUE(entry.ok());
  assess::Exercise ex = entry.value().exercise;
  ex.limits.procedure_s = 0;  // the exercise's 300 s limit would end the attempt at half its length
  ex.limits.fluoro_s = 0;
  auto run = app::RunExercise(ex, std::string(IRSIM_SOURCE_DIR) + "/tests/app/ten_minute_attempt.txt");
  ASSERT_TRUE(run.ok()) << run.error().message;
  EXPECT_GE(run.value().summary.end_time, 600);
  const std::string bytes = assess::EncodeReplay(run.value().record);
  simtest::RecordFigures("ten_minute_attempt", "10-minute attempt: %.1f s simulated, %zu display frames, record %zu bytes, %.1f s CPU\n",
                         run.value().summary.end_time, run.value().record.frames.size(), bytes.size(), run.value().cpu_time_s);
  EXPECT_LE(bytes.size(), 2u << 20);
  auto back = assess::DecodeReplay(bytes, "ten.rec");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back.value().frames.size(), run.value().record.frames.size());
  EXPECT_GE(back.value().frames.size(), 30u * 600);
}
