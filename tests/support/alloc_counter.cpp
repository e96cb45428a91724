// The replacement global operator new that counts (alloc_counter.h). A test reads the count
// before and after the path it checks; each test that uses it also checks that the counter
// counts (an explicit ::operator new call, which the compiler may not elide).
#include "alloc_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<long> g_marked_allocations{0};
thread_local bool t_marked = false;
}  // namespace

namespace simtest {
long Allocations() { return g_allocations.load(std::memory_order_relaxed); }
void MarkThisThread() { t_marked = true; }
long MarkedThreadAllocations() { return g_marked_allocations.load(std::memory_order_relaxed); }
}  // namespace simtest

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (t_marked) g_marked_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
