// The assertion handler (sim/assert.h): one process-wide pointer, set by tests and the app.
#include "sim/assert.h"

#include <atomic>
#include <cstdio>

namespace sim {

namespace {

bool DefaultHandler(const char* condition, const char* message, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: assertion failed: %s (%s)\n", file, line, condition, message);
  return false;
}

std::atomic<AssertHandler> g_handler{&DefaultHandler};

}  // namespace

AssertHandler SetAssertHandler(AssertHandler handler) {
  return g_handler.exchange(handler ? handler : &DefaultHandler);
}

bool AssertFailed(const char* condition, const char* message, const char* file, int line) {
  return g_handler.load()(condition, message, file, line);
}

}  // namespace sim
