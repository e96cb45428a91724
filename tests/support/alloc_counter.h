// Counting allocations, for the tests that prove a path allocates nothing: alloc_counter.cpp
// replaces the global operator new of the executable it is linked into (the CMake object library
// irsim_alloc_counter; linked into sim_tests, alloc_tests and app_tests only) and counts each call.
#pragma once

namespace simtest {

/// Calls of the global operator new and new[] in this process so far, from any thread.
long Allocations();
/// Marks the calling thread (e.g. a loop's thread, from its first callback): its allocations are
/// also counted apart, so a test can hold one thread to zero while others allocate.
void MarkThisThread();
/// Calls of the global operator new and new[] so far on threads that marked themselves.
long MarkedThreadAllocations();

}  // namespace simtest
