// The real-time loop's clock: CLOCK_MONOTONIC in nanoseconds, and a sleep to an absolute deadline
// that wakes on time. clock_nanosleep(TIMER_ABSTIME) to `spin` before the deadline (so a late
// wake-up of the scheduler does not accumulate into the next period), then a spin on the clock
// for the rest: on a shared 2-core machine the kernel wakes a sleeper 50-150 us late (a
// SCHED_FIFO one; a normal one milliseconds at the p99), the spin takes that out. Only app/ reads clocks (DESIGN.md, Threads).
#pragma once

#include <cstdint>

namespace app::rt {

/// CLOCK_MONOTONIC (unit: ns).
int64_t NowNs();
/// Sleeps until `deadline_ns` (CLOCK_MONOTONIC): in the kernel until deadline - spin_ns, then
/// spinning. Returns at once when the deadline has passed.
void SleepUntil(int64_t deadline_ns, int64_t spin_ns);

}  // namespace app::rt
