// Assertions for bugs (STYLE.md §6): SIM_ASSERT for cheap checks, on unless IRSIM_NO_ASSERTS;
// SIM_VALIDATE for expensive ones, on with IRSIM_VALIDATE. A failed assertion calls the installed
// handler (tests install one that fails the test); the default prints the place and aborts.
// Physics trouble and bad input are not bugs: they are step flags and Results, never asserts.
#pragma once

namespace sim {

/// Called on a failed assertion with the condition's text, a message and the place. Returns true
/// to continue (a test records the failure), false to abort.
using AssertHandler = bool (*)(const char* condition, const char* message, const char* file, int line);

/// Installs `handler` (nullptr: the default) and returns the one it replaces.
AssertHandler SetAssertHandler(AssertHandler handler);

/// What the macros call; returns the handler's answer.
bool AssertFailed(const char* condition, const char* message, const char* file, int line);

}  // namespace sim

#ifndef IRSIM_NO_ASSERTS
#define SIM_ASSERT(cond, msg)                                                        \
  do {                                                                               \
    if (!(cond) && !::sim::AssertFailed(#cond, msg, __FILE__, __LINE__)) __builtin_trap(); \
  } while (0)
#else
#define SIM_ASSERT(cond, msg) \
  do {                        \
  } while (0)
#endif

#ifdef IRSIM_VALIDATE
#define SIM_VALIDATE(cond, msg) SIM_ASSERT(cond, msg)
#else
#define SIM_VALIDATE(cond, msg) \
  do {                          \
  } while (0)
#endif
