#include "jigsaw_scene.h"

#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <set>

#include "content.h"
#include "sim/anatomy.h"

namespace simtest {

namespace {
// the region's frame and pieces (the table is private to sim/: read it through a cut's names)
std::set<std::string> RegionNames(sim::JigsawRegion region) {
  switch (region) {
    case sim::JigsawRegion::Coronary:
      return {"aortic root", "left main", "LAD proximal", "LAD mid", "LAD distal", "D1", "D2", "S1", "S2",
              "LCx proximal", "LCx distal", "OM1", "OM2", "RCA proximal", "RCA mid", "RCA distal", "conus branch",
              "acute marginal", "PDA", "posterolateral"};
    case sim::JigsawRegion::Arch:
      return {"aortic arch", "brachiocephalic trunk", "right subclavian", "right common carotid",
              "right ICA cervical", "right ECA", "right vertebral", "left common carotid", "left ICA cervical",
              "left ECA", "left subclavian", "left vertebral"};
    case sim::JigsawRegion::Willis: break;
  }
  return {"left ICA cervical", "right ICA cervical", "left vertebral", "right vertebral", "left ICA petrous",
          "left ICA cavernous", "left ICA terminus", "left M1", "left M2 superior", "left M2 inferior", "left A1",
          "left A2", "left PCom", "right ICA petrous", "right ICA cavernous", "right ICA terminus", "right M1",
          "right M2 superior", "right M2 inferior", "right A1", "right A2", "right PCom", "ACom",
          "left vertebral intracranial", "right vertebral intracranial", "basilar", "left P1", "left P2", "right P1",
          "right P2"};
}
}  // namespace

sim::VesselTreeDesc JigsawSubtree(const std::string& anatomy, sim::JigsawRegion region) {
  auto full = sim::LoadAnatomyFile(AnatomyPath(anatomy));
  if (!full) {
    std::fprintf(stderr, "%s\n", full.error().message.c_str());
    std::abort();
  }
  const std::set<std::string> keep = RegionNames(region);
  sim::VesselTreeDesc t = full.value();
  t.segments.clear();
  t.lesions.clear();
  t.presets.clear();
  for (const auto& s : full->segments)
    if (keep.count(s.name)) t.segments.push_back(s);
  for (size_t i = 0; i < t.segments.size(); ++i) {
    auto& s = t.segments[i];
    if (i == 0) s.parent.clear();
    else if (!keep.count(s.parent)) s.parent = t.segments[0].name;
  }
  return t;
}

const JigsawScene& JigsawSceneFor(sim::JigsawRegion region, double resolution) {
  static std::mutex mu;
  static std::map<std::pair<int, double>, JigsawScene> cache;
  std::lock_guard<std::mutex> lock(mu);
  auto key = std::make_pair(static_cast<int>(region), resolution);
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  JigsawScene s;
  s.tree = JigsawSubtree(region == sim::JigsawRegion::Coronary ? "pci_standard" : "neuro_type1_arch", region);
  auto anatomy = sim::Anatomy::Build(s.tree);
  if (!anatomy) {
    std::fprintf(stderr, "%s\n", anatomy.error().message.c_str());
    std::abort();
  }
  s.wall = anatomy.value()->WallMesh(resolution);
  return cache.emplace(key, std::move(s)).first->second;
}

}  // namespace simtest
