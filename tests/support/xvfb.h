// A display for the tests that open a real GLFW window: the one in $DISPLAY, else an Xvfb
// (Debian's xvfb package, installed by scripts/setup.sh) started on a free display number and
// stopped when the test program ends. CI has no display: the window tests run there on Xvfb,
// never skipped; when neither a display nor Xvfb is available the test fails with the reason.
#pragma once

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

namespace testsupport {

class Xvfb {
 public:
  /// "" when a display is there (DISPLAY set, or an Xvfb started now), else why not.
  static std::string EnsureDisplay() {
    static Xvfb x;
    return x.problem_;
  }
  ~Xvfb() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int st = 0;
      ::waitpid(pid_, &st, 0);
    }
  }

 private:
  static bool Exists(const std::string& p) {
    struct stat s;
    return ::stat(p.c_str(), &s) == 0;
  }
  Xvfb() {
    if (const char* d = std::getenv("DISPLAY"); d && *d) return;
    // the first number with neither a lock file nor a socket
    int n = 90;
    while (n < 200 && (Exists("/tmp/.X" + std::to_string(n) + "-lock") || Exists("/tmp/.X11-unix/X" + std::to_string(n)))) ++n;
    const std::string display = ":" + std::to_string(n);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::execlp("Xvfb", "Xvfb", display.c_str(), "-screen", "0", "1600x1000x24", "-nolisten", "tcp", "-noreset",
               static_cast<char*>(nullptr));
      ::_exit(127);
    }
    if (pid_ < 0) {
      problem_ = "cannot fork to start Xvfb";
      return;
    }
    // ready when its socket appears (at most 10 s); gone early: not installed or refused
    const auto t0 = std::chrono::steady_clock::now();
    const std::string socket = "/tmp/.X11-unix/X" + std::to_string(n);
    while (!Exists(socket)) {
      int st = 0;
      if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        pid_ = 0;
        problem_ = "no DISPLAY and Xvfb " + display + " did not start (exit " + std::to_string(WEXITSTATUS(st)) +
                   "; install the xvfb package: scripts/setup.sh)";
        return;
      }
      if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(10)) {
        problem_ = "Xvfb " + display + " did not open its socket within 10 s";
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ::setenv("DISPLAY", display.c_str(), 1);
  }
  pid_t pid_ = 0;
  std::string problem_;
};

}  // namespace testsupport
