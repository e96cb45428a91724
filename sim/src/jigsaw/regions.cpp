// The jigsaw's regions and levels: which segments of a shipped anatomy are pieces, which stay in
// place as the frame, and the named groups that make the easier levels. Segment names are the
// generator's (sim/src/anatomy/generators.cpp); a tree lacking a region's pieces is refused.
#include "jigsaw/regions.h"

namespace sim {

namespace {

using Groups = std::vector<JigsawGroup>;

const JigsawRegionTable kCoronary = {
    {"aortic root"},
    {"left main", "LAD proximal", "LAD mid", "LAD distal", "D1", "D2", "S1", "S2", "LCx proximal", "LCx distal",
     "OM1", "OM2", "RCA proximal", "RCA mid", "RCA distal", "conus branch", "acute marginal", "PDA",
     "posterolateral"},
    {
        Groups{{"left main and LAD with its branches",
                {"left main", "LAD proximal", "LAD mid", "LAD distal", "D1", "D2", "S1", "S2"}},
               {"circumflex with its marginals", {"LCx proximal", "LCx distal", "OM1", "OM2"}},
               {"right coronary artery with its branches",
                {"RCA proximal", "RCA mid", "RCA distal", "conus branch", "acute marginal", "PDA", "posterolateral"}}},
        Groups{{"LAD", {"LAD proximal", "LAD mid", "LAD distal"}},
               {"LCx", {"LCx proximal", "LCx distal"}},
               {"RCA", {"RCA proximal", "RCA mid", "RCA distal"}}},
    },
};

const JigsawRegionTable kArch = {
    {"aortic arch"},
    {"brachiocephalic trunk", "right subclavian", "right common carotid", "right ICA cervical", "right ECA",
     "right vertebral", "left common carotid", "left ICA cervical", "left ECA", "left subclavian", "left vertebral"},
    {
        Groups{{"brachiocephalic trunk with its branches",
                {"brachiocephalic trunk", "right subclavian", "right common carotid", "right ICA cervical", "right ECA",
                 "right vertebral"}},
               {"left common carotid with its branches", {"left common carotid", "left ICA cervical", "left ECA"}},
               {"left subclavian with the left vertebral", {"left subclavian", "left vertebral"}}},
        Groups{{"right carotid bifurcation", {"right common carotid", "right ICA cervical", "right ECA"}},
               {"left carotid bifurcation", {"left common carotid", "left ICA cervical", "left ECA"}}},
    },
};

const JigsawRegionTable kWillis = {
    {"left ICA cervical", "right ICA cervical", "left vertebral", "right vertebral"},
    {"left ICA petrous", "left ICA cavernous", "left ICA terminus", "left M1", "left M2 superior", "left M2 inferior",
     "left A1", "left A2", "left PCom", "right ICA petrous", "right ICA cavernous", "right ICA terminus", "right M1",
     "right M2 superior", "right M2 inferior", "right A1", "right A2", "right PCom", "ACom",
     "left vertebral intracranial", "right vertebral intracranial", "basilar", "left P1", "left P2", "right P1",
     "right P2"},
    {
        Groups{{"left internal carotid with the left MCA and PCom",
                {"left ICA petrous", "left ICA cavernous", "left ICA terminus", "left M1", "left M2 superior",
                 "left M2 inferior", "left PCom"}},
               {"right internal carotid with the right MCA and PCom",
                {"right ICA petrous", "right ICA cavernous", "right ICA terminus", "right M1", "right M2 superior",
                 "right M2 inferior", "right PCom"}},
               {"anterior cerebral arteries with the ACom", {"left A1", "left A2", "right A1", "right A2", "ACom"}},
               {"vertebrobasilar system with the PCAs",
                {"left vertebral intracranial", "right vertebral intracranial", "basilar", "left P1", "left P2",
                 "right P1", "right P2"}}},
        Groups{{"left ICA", {"left ICA petrous", "left ICA cavernous", "left ICA terminus"}},
               {"left MCA", {"left M1", "left M2 superior", "left M2 inferior"}},
               {"left ACA", {"left A1", "left A2"}},
               {"left PCA", {"left P1", "left P2"}},
               {"right ICA", {"right ICA petrous", "right ICA cavernous", "right ICA terminus"}},
               {"right MCA", {"right M1", "right M2 superior", "right M2 inferior"}},
               {"right ACA", {"right A1", "right A2"}},
               {"right PCA", {"right P1", "right P2"}}},
    },
};

}  // namespace

const JigsawRegionTable& RegionTable(JigsawRegion region) {
  switch (region) {
    case JigsawRegion::Coronary: return kCoronary;
    case JigsawRegion::Arch: return kArch;
    case JigsawRegion::Willis: return kWillis;
  }
  return kCoronary;
}

const char* JigsawRegionName(JigsawRegion region) {
  switch (region) {
    case JigsawRegion::Coronary: return "coronary";
    case JigsawRegion::Arch: return "arch";
    case JigsawRegion::Willis: return "willis";
  }
  return "?";
}

Result<JigsawRegion> ParseJigsawRegion(const std::string& text) {
  for (JigsawRegion r : {JigsawRegion::Coronary, JigsawRegion::Arch, JigsawRegion::Willis})
    if (text == JigsawRegionName(r)) return r;
  return MakeError(ErrorCode::InvalidArgument, "unknown jigsaw region '" + text + "' (coronary, arch or willis)");
}

const char* JigsawModeName(JigsawMode mode) {
  switch (mode) {
    case JigsawMode::Assemble: return "assemble";
    case JigsawMode::Name: return "name";
    case JigsawMode::Route: return "route";
  }
  return "?";
}

Result<JigsawMode> ParseJigsawMode(const std::string& text) {
  for (JigsawMode m : {JigsawMode::Assemble, JigsawMode::Name, JigsawMode::Route})
    if (text == JigsawModeName(m)) return m;
  return MakeError(ErrorCode::InvalidArgument, "unknown jigsaw mode '" + text + "' (assemble, name or route)");
}

// the coarse levels of the table, then every segment alone
int JigsawLevels(JigsawRegion region) { return static_cast<int>(RegionTable(region).levels.size()) + 1; }

}  // namespace sim
