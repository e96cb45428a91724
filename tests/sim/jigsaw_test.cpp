// The jigsaw's piece model (sim/src/jigsaw): cutting into closed pieces that cover the region,
// snapping, collision along a move, picking, and the three games' tallies and score.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>

#include "jigsaw_scene.h"
#include "sim/jigsaw.h"

namespace {

using sim::JigsawMode;
using sim::JigsawRegion;

// every edge in exactly two triangles, the two traversing it in opposite directions
::testing::AssertionResult ClosedAndOriented(const sim::TriMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [e, n] : directed) {
    if (n != 1) return ::testing::AssertionFailure() << "edge " << e.first << "-" << e.second << " used " << n << " times one way";
    auto back = directed.find({e.second, e.first});
    if (back == directed.end() || back->second != 1)
      return ::testing::AssertionFailure() << "edge " << e.first << "-" << e.second << " has no twin";
  }
  return ::testing::AssertionSuccess();
}

std::shared_ptr<const sim::JigsawPuzzle> Cut(JigsawRegion region, int level) {
  static std::map<std::pair<int, int>, std::shared_ptr<const sim::JigsawPuzzle>> cuts;
  auto& slot = cuts[{int(region), level}];
  if (slot) return slot;
  const auto& scene = simtest::JigsawSceneFor(region);
  auto pz = sim::CutJigsaw(scene.tree, scene.wall, region, level);
  if (!pz) {
    std::fprintf(stderr, "%s\n", pz.error().message.c_str());
    std::abort();
  }
  return slot = std::make_shared<const sim::JigsawPuzzle>(std::move(pz.value()));
}

TEST(Jigsaw, EveryPieceIsClosedAndTogetherTheyCoverTheRegion) {
  for (JigsawRegion region : {JigsawRegion::Coronary, JigsawRegion::Arch, JigsawRegion::Willis}) {
    const auto& scene = simtest::JigsawSceneFor(region);
    for (int level = 1; level <= sim::JigsawLevels(region); ++level) {
      SCOPED_TRACE(std::string(sim::JigsawRegionName(region)) + " level " + std::to_string(level));
      const auto pz = Cut(region, level);
      std::vector<int> owner(scene.wall.triangles.size(), 0);
      for (const auto& p : pz->pieces) {
        EXPECT_TRUE(ClosedAndOriented(p.mesh)) << p.name;
        const sim::MeshReport r = sim::InspectMesh(p.mesh);
        EXPECT_GT(r.volume, 0) << p.name << ": faces point outward";
        for (int t : p.wall_source) ++owner[t];
      }
      EXPECT_TRUE(ClosedAndOriented(pz->frame.mesh));
      for (int t : pz->frame.wall_source) ++owner[t];
      // every region-labelled triangle in exactly one piece; none in two
      int region_tris = 0;
      for (size_t t = 0; t < owner.size(); ++t) {
        EXPECT_LE(owner[t], 1);
        const int s = scene.wall.triangle_segment[t];
        if (s >= 0 && pz->segment_piece[s] >= 0) {
          ++region_tris;
          EXPECT_EQ(owner[t], 1) << "triangle " << t << " of " << pz->segment_names[s] << " is in no piece";
        }
      }
      EXPECT_GT(region_tris, 1000);
    }
  }
}

TEST(Jigsaw, LevelsGoFromFewLargePiecesToEverySegment) {
  const int levels = sim::JigsawLevels(JigsawRegion::Coronary);
  ASSERT_EQ(levels, 3);
  EXPECT_EQ(Cut(JigsawRegion::Coronary, 1)->pieces.size(), 3u);
  EXPECT_EQ(Cut(JigsawRegion::Coronary, 3)->pieces.size(), 19u);
  const auto& scene = simtest::JigsawSceneFor(JigsawRegion::Coronary);
  auto bad = sim::CutJigsaw(scene.tree, scene.wall, JigsawRegion::Coronary, 4);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("levels 1 to 3"), std::string::npos) << bad.error().message;
  auto other = sim::CutJigsaw(scene.tree, scene.wall, JigsawRegion::Willis, 1);
  ASSERT_FALSE(other);
  EXPECT_NE(other.error().message.find("no segment"), std::string::npos) << other.error().message;
}

// the piece holding a segment by name
int PieceOf(const sim::JigsawPuzzle& pz, const std::string& segment) {
  for (size_t s = 0; s < pz.segment_names.size(); ++s)
    if (pz.segment_names[s] == segment) return pz.segment_piece[s];
  return -1;
}

TEST(Jigsaw, APieceSnapsHomeWhenCloseAndNotWhenFar) {
  sim::JigsawGame game(Cut(JigsawRegion::Coronary, 3), JigsawMode::Assemble, 7);
  const int lm = PieceOf(game.puzzle(), "D1");  // away from the frame, free to turn near home
  const sim::JigsawPiece& p = game.puzzle().pieces[lm];
  // scattered outside the assembly, turned
  EXPECT_GT(sim::Distance(game.board().pose(lm).position, p.home), 10e-3);
  // far from home, upright: released over nothing, not counted, not placed
  sim::JigsawPose far{p.home + sim::Vec3{0, 0, 0.3}};
  auto o = game.PutPiece(lm, far);
  EXPECT_FALSE(o.ok);
  EXPECT_EQ(o.what, "aside");
  EXPECT_FALSE(game.board().placed(lm));
  // near home but turned 40 degrees: not snapped
  sim::JigsawPose turned{p.home + sim::Vec3{0, 0, 0.4e-3}, sim::RotationFromVector({0, 0, 40 * sim::kDeg})};
  o = game.PutPiece(lm, turned);
  EXPECT_EQ(o.what, "wrong");
  EXPECT_TRUE(o.counted);
  // within a tenth of its length and 10 degrees: snapped exactly home
  sim::JigsawPose close{p.home + sim::Vec3{0.08 * p.extent, 0, 0}, sim::RotationFromVector({0, 10 * sim::kDeg, 0})};
  o = game.PutPiece(lm, close);
  EXPECT_TRUE(o.ok) << o.what;
  EXPECT_TRUE(game.board().placed(lm));
  EXPECT_EQ(sim::Distance(game.board().pose(lm).position, p.home), 0);
  EXPECT_EQ(game.tally().done, 1);
  EXPECT_EQ(game.tally().wrong, 1);
}

TEST(Jigsaw, APieceCannotPassThroughAPlacedOne) {
  const auto pz = Cut(JigsawRegion::Coronary, 3);
  const int obstacle = PieceOf(*pz, "LAD distal"), mover = PieceOf(*pz, "S2");
  // the mover's centre is pushed through the obstacle's home, across the line from the frame
  // to it, 40 mm each side
  const sim::Vec3 at = pz->pieces[obstacle].home;
  const sim::Vec3 out = sim::Normalized(at - pz->frame.home);
  const sim::Vec3 across = sim::Normalized(sim::Cross(out, sim::Vec3{0, 0, 1}));
  const sim::JigsawPose start{at - across * 40e-3}, beyond{at + across * 40e-3};
  // without the obstacle placed the push goes through
  {
    sim::JigsawGame open(pz, JigsawMode::Assemble, 7);
    ASSERT_TRUE(open.board().Put(mover, start));
    EXPECT_TRUE(open.MovePiece(mover, beyond).ok);
  }
  sim::JigsawGame game(pz, JigsawMode::Assemble, 7);
  sim::JigsawBoard& b = game.board();
  ASSERT_TRUE(b.Put(mover, start));
  ASSERT_TRUE(game.PutPiece(obstacle, sim::JigsawPose{at}).ok);
  const auto o = game.MovePiece(mover, beyond);
  EXPECT_FALSE(o.ok);
  EXPECT_EQ(o.what, "blocked");
  const sim::JigsawPose stopped = b.pose(mover);
  EXPECT_GT(sim::Distance(stopped.position, start.position), 1e-3) << "it moved up to the obstacle";
  EXPECT_GT(sim::Distance(stopped.position, beyond.position), 20e-3) << "it did not get through";
  EXPECT_FALSE(b.Collides(mover, stopped));
  EXPECT_LT(b.Clearance(mover), 1.5e-3);
}

TEST(Jigsaw, APickHitsTheNearestPiece) {
  sim::JigsawGame game(Cut(JigsawRegion::Coronary, 3), JigsawMode::Name, 1);
  const int d1 = PieceOf(game.puzzle(), "D1");
  const sim::Vec3 c = game.puzzle().pieces[d1].home;
  // from in front (anterior is -y), straight at a point of the D1 wall
  const sim::Vec3 on = game.puzzle().pieces[d1].mesh.vertices[0] + c;
  sim::Real t = 0;
  EXPECT_EQ(game.board().Pick(on + sim::Vec3{0, -0.2, 0}, {0, 1, 0}, &t), d1);
  EXPECT_NEAR(t, 0.2, 2e-3);
  EXPECT_EQ(game.board().Pick(c + sim::Vec3{1, 1, 1}, {1, 0, 0}), -1);
}

TEST(Jigsaw, NamingCountsRightAndWrong) {
  sim::JigsawGame game(Cut(JigsawRegion::Willis, 2), JigsawMode::Name, 3);
  const int mca = PieceOf(game.puzzle(), "left M1");
  EXPECT_EQ(game.puzzle().pieces[mca].name, "left MCA");
  EXPECT_FALSE(game.NamePiece(mca, "right MCA").ok);
  EXPECT_TRUE(game.NamePiece(mca, "left MCA").ok);
  EXPECT_EQ(game.NamePiece(mca, "left MCA").what, "already named");
  // the reverse: the prompt names a piece; a wrong piece counts, the right one answers
  const std::string asked = game.Prompt();
  ASSERT_FALSE(asked.empty());
  int right = -1;
  for (size_t i = 0; i < game.puzzle().pieces.size(); ++i)
    if (game.puzzle().pieces[i].name == asked) right = int(i);
  EXPECT_FALSE(game.FindPiece(right == 0 ? 1 : 0).ok);
  EXPECT_TRUE(game.FindPiece(right).ok);
  EXPECT_NE(game.Prompt(), asked);
  EXPECT_EQ(game.tally().done, 2);
  EXPECT_EQ(game.tally().wrong, 2);
}

TEST(Jigsaw, ARouteIsClickedFromTheAccessVesselInOrder) {
  sim::JigsawGame game(Cut(JigsawRegion::Coronary, 3), JigsawMode::Route, 5);
  ASSERT_FALSE(game.RouteTarget().empty());
  const std::vector<int> answer = game.RouteAnswer();
  ASSERT_GE(answer.size(), 2u);
  const std::string& first = game.puzzle().segment_names[answer[0]];
  EXPECT_TRUE(first == "left main" || first == "RCA proximal") << first;
  EXPECT_EQ(game.puzzle().segment_names[answer.back()], game.RouteTarget());
  // the target itself first is not the next segment
  EXPECT_FALSE(game.ClickSegment(answer.back()).ok);
  for (size_t i = 0; i < answer.size(); ++i) EXPECT_TRUE(game.ClickSegment(answer[i]).ok);
  EXPECT_EQ(game.tally().wrong, 1);
  EXPECT_EQ(game.tally().done, static_cast<int>(answer.size()));
}

// [SECTION] the score cannot be had without the skill

TEST(JigsawScore, FollowsTheFormula) {
  EXPECT_DOUBLE_EQ(sim::JigsawScore(JigsawMode::Name, {10, 10, 0, 0}, 50), 100);
  EXPECT_DOUBLE_EQ(sim::JigsawScore(JigsawMode::Name, {10, 8, 2, 1}, 50), 80 - 10 - 10);
  EXPECT_DOUBLE_EQ(sim::JigsawScore(JigsawMode::Name, {10, 10, 0, 0}, 160), 90);  // twice the par
  EXPECT_DOUBLE_EQ(sim::JigsawScore(JigsawMode::Name, {10, 10, 0, 0}, 1e6), 80);  // at most 20 off
  EXPECT_DOUBLE_EQ(sim::JigsawScore(JigsawMode::Name, {0, 0, 0, 0}, 1), 0);
}

TEST(JigsawScore, GuessingEveryNameForEveryPieceScoresLow) {
  sim::JigsawGame game(Cut(JigsawRegion::Willis, 3), JigsawMode::Name, 11);
  for (size_t i = 0; i < game.puzzle().pieces.size(); ++i)
    for (const auto& q : game.puzzle().pieces)
      if (game.NamePiece(int(i), q.name).ok) break;
  EXPECT_TRUE(game.finished());
  EXPECT_LT(sim::JigsawScore(JigsawMode::Name, game.tally(), 1), 5);
}

TEST(JigsawScore, ClickingEverySegmentUntilOneIsRightScoresLow) {
  sim::JigsawGame game(Cut(JigsawRegion::Willis, 3), JigsawMode::Route, 2);
  while (!game.RouteTarget().empty())
    for (int s : game.puzzle().region_segments)
      if (game.ClickSegment(s).ok) break;
  EXPECT_TRUE(game.finished());
  EXPECT_LT(sim::JigsawScore(JigsawMode::Route, game.tally(), 1), 5);
}

TEST(JigsawScore, DroppingAPieceOnEveryPlaceUntilItSnapsScoresLow) {
  sim::JigsawGame game(Cut(JigsawRegion::Arch, 3), JigsawMode::Assemble, 4);
  const auto& pieces = game.puzzle().pieces;
  for (size_t i = 0; i < pieces.size(); ++i)
    for (const auto& place : pieces) {
      if (game.PutPiece(int(i), sim::JigsawPose{place.home}).ok) break;
    }
  EXPECT_LT(sim::JigsawScore(JigsawMode::Assemble, game.tally(), 1), 50);
}

}  // namespace
