// The three jigsaw games over one board, and their score (docs/jigsaw.md).
//
// Assemble counts a release over the assembly that does not snap as a wrong attempt, so trying
// every piece at every place costs what it gains. Name counts every wrong name or wrong piece.
// Route counts every click that is not the next segment from the access vessel toward the
// target; the route game is always played on the finest level, where a piece is one segment.
#include <algorithm>
#include <cmath>

#include "sim/jigsaw.h"
#include "sim/rng.h"

namespace sim {

double JigsawParSeconds(JigsawMode mode) {
  switch (mode) {
    case JigsawMode::Assemble: return 20;
    case JigsawMode::Name: return 8;
    case JigsawMode::Route: return 5;
  }
  return 10;
}

double JigsawScore(JigsawMode mode, const JigsawTally& t, double elapsed_s) {
  if (t.items <= 0) return 0;
  const double par = JigsawParSeconds(mode) * t.items;
  const double late = std::clamp(10.0 * (elapsed_s / par - 1.0), 0.0, 20.0);
  const double s = 100.0 * t.done / t.items - 5.0 * t.wrong - 10.0 * t.hints - late;
  return std::clamp(s, 0.0, 100.0);
}

namespace {
// a seeded permutation of 0..n-1 (Fisher-Yates on sim::Rng: no std distributions)
std::vector<int> Shuffled(int n, Rng& rng) {
  std::vector<int> v(n);
  for (int i = 0; i < n; ++i) v[i] = i;
  for (int i = n - 1; i > 0; --i) std::swap(v[i], v[static_cast<int>(rng.Uniform() * (i + 1)) % (i + 1)]);
  return v;
}
constexpr int kRouteTargets = 4;
}  // namespace

JigsawGame::JigsawGame(std::shared_ptr<const JigsawPuzzle> puzzle, JigsawMode mode, uint64_t seed)
    : puzzle_(puzzle), mode_(mode), board_(JigsawBoard::Create(puzzle, seed)) {
  const int n = static_cast<int>(puzzle->pieces.size());
  named_.assign(n, 0);
  Rng rng(seed, 0x9a3e);
  switch (mode) {
    case JigsawMode::Assemble: tally_.items = n; break;
    case JigsawMode::Name:
      board_->PlaceAll();
      tally_.items = n;
      prompt_order_ = Shuffled(n, rng);
      break;
    case JigsawMode::Route: {
      board_->PlaceAll();
      // targets: the region's ends (segments no region segment continues), in a seeded order
      std::vector<int> ends;
      for (int s : puzzle->region_segments) {
        bool has_child = false;
        for (int c : puzzle->region_segments) has_child |= puzzle->segment_parent[c] == s;
        if (!has_child) ends.push_back(s);
      }
      for (int k : Shuffled(static_cast<int>(ends.size()), rng))
        if (static_cast<int>(route_targets_.size()) < kRouteTargets) route_targets_.push_back(ends[k]);
      for (size_t i = 0; i < route_targets_.size(); ++i) {
        route_ = i;
        tally_.items += static_cast<int>(RouteAnswer().size());
      }
      route_ = 0;
      break;
    }
  }
}

// [SECTION] assemble

JigsawOutcome JigsawGame::MovePiece(int piece, const JigsawPose& target) {
  if (piece < 0 || piece >= static_cast<int>(named_.size())) return {false, false, "no such piece"};
  if (board_->placed(piece)) return {false, false, "already placed"};
  return board_->Move(piece, target) ? JigsawOutcome{true, false, "moved"} : JigsawOutcome{false, false, "blocked"};
}

JigsawOutcome JigsawGame::PutPiece(int piece, const JigsawPose& pose) {
  if (piece < 0 || piece >= static_cast<int>(named_.size())) return {false, false, "no such piece"};
  if (board_->placed(piece)) return {false, false, "already placed"};
  if (!board_->Put(piece, pose)) return {false, false, "blocked"};
  return DropPiece(piece);
}

JigsawOutcome JigsawGame::DropPiece(int piece) {
  if (piece < 0 || piece >= static_cast<int>(named_.size())) return {false, false, "no such piece"};
  const DropOutcome o = board_->Drop(piece);
  JigsawOutcome out{o == DropOutcome::Snapped, o == DropOutcome::Wrong, DropOutcomeName(o)};
  if (mode_ == JigsawMode::Assemble && o == DropOutcome::Snapped) ++tally_.done;
  if (mode_ == JigsawMode::Assemble && o == DropOutcome::Wrong) ++tally_.wrong;
  return out;
}

// [SECTION] name

JigsawOutcome JigsawGame::NamePiece(int piece, const std::string& name) {
  if (piece < 0 || piece >= static_cast<int>(named_.size())) return {false, false, "no such piece"};
  if (named_[piece]) return {false, false, "already named"};
  if (puzzle_->pieces[piece].name != name) {
    ++tally_.wrong;
    return {false, true, "wrong name"};
  }
  named_[piece] = 1;
  ++tally_.done;
  NextPrompt();
  return {true, false, "right"};
}

void JigsawGame::NextPrompt() {
  while (prompt_ < prompt_order_.size() && named_[prompt_order_[prompt_]]) ++prompt_;
}

const std::string& JigsawGame::Prompt() const {
  if (mode_ != JigsawMode::Name || prompt_ >= prompt_order_.size()) return empty_;
  return puzzle_->pieces[prompt_order_[prompt_]].name;
}

JigsawOutcome JigsawGame::FindPiece(int piece) {
  if (piece < 0 || piece >= static_cast<int>(named_.size())) return {false, false, "no such piece"};
  if (Prompt().empty()) return {false, false, "nothing asked"};
  if (piece != prompt_order_[prompt_]) {
    ++tally_.wrong;
    return {false, true, "wrong piece"};
  }
  named_[piece] = 1;
  ++tally_.done;
  NextPrompt();
  return {true, false, "right"};
}

// [SECTION] route

const std::string& JigsawGame::RouteTarget() const {
  if (mode_ != JigsawMode::Route || route_ >= route_targets_.size()) return empty_;
  return puzzle_->segment_names[route_targets_[route_]];
}

std::vector<int> JigsawGame::RouteAnswer() const {
  std::vector<int> path;
  if (route_ >= route_targets_.size()) return path;
  // up the parents while in the region: the access vessel is the first region segment
  for (int s = route_targets_[route_]; s >= 0 && puzzle_->segment_piece[s] >= 0; s = puzzle_->segment_parent[s])
    path.push_back(s);
  std::reverse(path.begin(), path.end());
  return path;
}

JigsawOutcome JigsawGame::ClickSegment(int segment) {
  if (segment < 0 || segment >= static_cast<int>(puzzle_->segment_names.size())) return {false, false, "no such segment"};
  if (RouteTarget().empty()) return {false, false, "no route asked"};
  const std::vector<int> answer = RouteAnswer();
  if (answer[route_so_far_.size()] != segment) {
    ++tally_.wrong;
    return {false, true, "not next"};
  }
  route_so_far_.push_back(segment);
  ++tally_.done;
  if (route_so_far_.size() == answer.size()) {
    route_so_far_.clear();
    ++route_;
    return {true, false, "reached"};
  }
  return {true, false, "right"};
}

int JigsawGame::Hint(int piece) {
  if (piece < 0 || piece >= static_cast<int>(named_.size())) return -1;
  ++tally_.hints;
  return puzzle_->pieces[piece].parent;
}

}  // namespace sim
