// What a test measured goes to its Google Test properties (the XML report:
// --gtest_output=xml:FILE), not to stdout, and a GL test fails where it cannot make a context.
#pragma once

#include <gtest/gtest.h>

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace simtest {

/// Records printf-formatted figures as the current test's property `key`.
__attribute__((format(printf, 2, 3))) inline void RecordFigures(const std::string& key, const char* fmt, ...) {
  char buf[1024];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  std::string text = buf;
  while (!text.empty() && text.back() == '\n') text.pop_back();
  ::testing::Test::RecordProperty(key, text);
}

/// True where the environment says this machine has no GL (IRSIM_NO_GL set, not "0"); CI never
/// sets it, so there a render or screen test without a context fails.
inline bool NoGlDeclared() {
  const char* v = std::getenv("IRSIM_NO_GL");
  return v && *v && std::string(v) != "0";
}

}  // namespace simtest

/// In a test body or SetUp: fails without a GL context (`ok` false), or skips where IRSIM_NO_GL
/// declares the machine has none.
#define IRSIM_REQUIRE_GL(ok, why)                                                                      \
  do {                                                                                               \
    if (!(ok)) {                                                                                     \
      if (simtest::NoGlDeclared()) GTEST_SKIP() << "IRSIM_NO_GL is set: " << (why);                   \
      FAIL() << "no GL context: " << (why) << " (set IRSIM_NO_GL=1 only on a machine that has none)"; \
    }                                                                                                \
  } while (0)
