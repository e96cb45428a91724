// The exercises on imported real anatomies (issue 27, ids real-*): their anatomies' walls are in
// the shared data folder (never in the repository). `exercises list` shows them out of the
// curriculum with that requirement; without the data, running one is refused naming the file and
// the folder looked in. (Their expert, novice and gaming runs are the shipped-exercise tests of
// exercise_scripts_test.cpp, which skip them where the data is absent.)
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "cli_run.h"
#include "session/exercise_session.h"

using apptest::CliRun;
using apptest::Irsim;

namespace {

// the exercise's expert script, beside its file
std::string Expert(const std::string& id) {
  auto e = app::FindExercise(id);
  if (!e.ok()) return "";
  std::string p = e.value().path;
  return p.substr(0, p.size() - 5) + ".expert.txt";
}

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// IRSIM_SHARED_DATA set for one scope (the lookup takes it as given, found or not)
class SharedDataAt {
 public:
  explicit SharedDataAt(const char* dir) {
    if (const char* old = std::getenv("IRSIM_SHARED_DATA")) old_ = old, had_ = true;
    setenv("IRSIM_SHARED_DATA", dir, 1);
  }
  ~SharedDataAt() {
    if (had_) setenv("IRSIM_SHARED_DATA", old_.c_str(), 1);
    else unsetenv("IRSIM_SHARED_DATA");
  }

 private:
  std::string old_;
  bool had_ = false;
};

TEST(RealExercises, ListedOutOfTheCurriculumWithTheirRequirement) {
  const CliRun list = Irsim("exercises list");
  ASSERT_EQ(list.code, 0) << list.all();
  const size_t optional = list.out.find("in no curriculum (optional practice)");
  ASSERT_NE(optional, std::string::npos) << list.out;
  for (const char* id : {"real-neuro-steve-carotid", "real-pci-vmtk-iliac"}) {
    const size_t at = list.out.find(id);
    ASSERT_NE(at, std::string::npos) << id;
    EXPECT_GT(at, optional) << id << " is in a curriculum's stage";
    EXPECT_TRUE(Has(list.out.substr(at, list.out.find('\n', at) - at), "[needs the shared real data: ")) << list.out;
  }
  SharedDataAt nowhere("/nonexistent/irsim-shared");
  const CliRun absent = Irsim("exercises list");
  EXPECT_TRUE(Has(absent.out, "Left carotid angiography on a real arch (stEVE, imported)  [needs the shared real data: absent, running it is refused]"))
      << absent.out;
}

TEST(RealExercises, WithoutTheSharedDataARunIsRefused) {
  SharedDataAt nowhere("/nonexistent/irsim-shared");
  const CliRun r = Irsim("run --exercise real-neuro-steve-carotid --script " + Expert("real-neuro-steve-carotid"));
  EXPECT_EQ(r.code, 1) << r.all();
  EXPECT_TRUE(Has(r.err, "anatomy 'stEVE arch to Willis': its wall (\"wall\": \"shared:real/neuro_arch2cow_stEVE_bench/vessel_architecture_collision.obj\")"))
      << r.all();
  EXPECT_TRUE(Has(r.err, "/nonexistent/irsim-shared/real/neuro_arch2cow_stEVE_bench/vessel_architecture_collision.obj does not exist "
                         "(shared data folder /nonexistent/irsim-shared, from $IRSIM_SHARED_DATA): this anatomy needs the shared real data"))
      << r.all();
  const CliRun pci = Irsim("run --exercise real-pci-vmtk-iliac --script " + Expert("real-pci-vmtk-iliac"));
  EXPECT_EQ(pci.code, 1) << pci.all();
  EXPECT_TRUE(Has(pci.err, "this anatomy needs the shared real data")) << pci.all();
}

}  // namespace
