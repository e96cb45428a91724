// Counting allocations, for the tests that prove a path allocates nothing: alloc_counter.cpp
// replaces the global operator new of the executable it is linked into (the CMake object library
// irsim_alloc_counter; linked into sim_tests, alloc_tests and app_tests only) and counts each call.
#pragma once

namespace simtest {

/// Calls of the global operator new and new[] in this process so far, from any thread.
long Allocations();

/// Marks the calling thread as the one a test watches (e.g. the real-time loop's), or unmarks it;
/// MarkedAllocations() counts the calls made on marked threads only.
void MarkThisThread(bool marked);
long MarkedAllocations();

}  // namespace simtest
