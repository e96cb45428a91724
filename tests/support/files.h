// Files for tests and benchmarks: a whole file read into a string, and a fresh temporary folder
// that is removed with everything in it when the fixture ends. Header-only, so the test
// executables that do not link the simulation support (assessment, the CLI) share it too.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace simtest {

/// The bytes of `path` ("" when it cannot be read).
inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Writes `bytes` to `path`, replacing it.
inline void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// A new folder under /tmp, made by mkdtemp (so parallel tests never share one) and removed
/// with its contents on destruction.
class TempFolder {
 public:
  explicit TempFolder(const std::string& stem = "irsim_test") {
    std::string t = "/tmp/" + stem + "_XXXXXX";
    if (mkdtemp(t.data())) path_ = t;
    EXPECT_FALSE(path_.empty()) << "cannot make a temporary folder under /tmp";
  }
  ~TempFolder() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  /// The folder, and a file in it.
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

}  // namespace simtest
