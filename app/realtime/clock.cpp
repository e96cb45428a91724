#include "realtime/clock.h"

#include <cerrno>
#include <ctime>

namespace app::rt {

int64_t NowNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void SleepUntil(int64_t deadline_ns, int64_t spin_ns) {
  const int64_t wake = deadline_ns - (spin_ns > 0 ? spin_ns : 0);
  if (NowNs() < wake) {
    timespec ts{static_cast<time_t>(wake / 1000000000), static_cast<long>(wake % 1000000000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  while (NowNs() < deadline_ns) {
  }
}

}  // namespace app::rt
