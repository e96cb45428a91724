// The anatomy jigsaw's model: a region's wall mesh cut at its labelled segments into closed 3D
// pieces, their poses on a board (scatter, drag, snap), collision between piece meshes (FCL,
// private to sim/src/jigsaw), and the three games played on them (assemble, name, route) with
// their score. The screen and `irsim jigsaw` only feed actions in and draw what this holds.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "sim/anatomy_desc.h"
#include "sim/mesh.h"
#include "sim/status.h"
#include "sim/types.h"

namespace sim {

// [SECTION] regions and levels ---------------------------------------------------------------

enum class JigsawRegion { Coronary, Arch, Willis };
enum class JigsawMode { Assemble, Name, Route };

/// "coronary", "arch", "willis".
const char* JigsawRegionName(JigsawRegion region);
Result<JigsawRegion> ParseJigsawRegion(const std::string& text);
/// "assemble", "name", "route".
const char* JigsawModeName(JigsawMode mode);
Result<JigsawMode> ParseJigsawMode(const std::string& text);
/// Levels of a region: 1 has a few large pieces (named groups of segments), the last one every
/// segment of the region as its own piece.
int JigsawLevels(JigsawRegion region);

// [SECTION] pieces -----------------------------------------------------------------------------

/// A rigid pose: x_world = rotation * x_local + position.
struct JigsawPose {
  Vec3 position;                                        ///< unit: m
  std::array<Real, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< row-major, orthonormal
};
Vec3 Apply(const JigsawPose& pose, const Vec3& local);
/// The rotation by |v| radians about v.
std::array<Real, 9> RotationFromVector(const Vec3& v);
/// a * b.
std::array<Real, 9> Compose(const std::array<Real, 9>& a, const std::array<Real, 9>& b);
/// Angle of the rotation a^T b (unit: rad).
Real RotationAngle(const std::array<Real, 9>& a, const std::array<Real, 9>& b);

/// One piece: a closed mesh of the wall of its segments, capped where it was cut.
struct JigsawPiece {
  std::string name;           ///< the group's name, or the segment's name
  std::vector<int> segments;  ///< tree segment indices, proximal first
  TriMesh mesh;               ///< closed, outward; vertices relative to `home` (unit: m)
  int wall_triangles = 0;     ///< mesh.triangles[0 .. wall_triangles) are wall, the rest caps
  std::vector<int> wall_source;  ///< per wall triangle, its index in the wall mesh
  Vec3 home;                  ///< where its centre belongs (unit: m)
  Vec3 box_lo, box_hi;        ///< bounds of mesh (local, unit: m)
  Real length = 0;            ///< centreline length of its segments (unit: m)
  Real extent = 0;            ///< longest side of its bounds (unit: m): the snap's length
  Real min_radius = 0;        ///< thinnest radius of its segments (unit: m)
  int parent = -1;            ///< piece holding the parent of its first segment; -1: the frame
};

/// A region cut at one level. Immutable; shared by the board and the renderer.
struct JigsawPuzzle {
  JigsawRegion region = JigsawRegion::Coronary;
  int level = 1;
  std::vector<JigsawPiece> pieces;
  JigsawPiece frame;                       ///< the trunk that stays in place (closed as well)
  std::vector<std::string> segment_names;  ///< the tree's, by index
  std::vector<int> segment_parent;         ///< the tree's, by index
  std::vector<int> segment_piece;          ///< piece of each tree segment; -1 frame/none
  std::vector<int> region_segments;        ///< the region's segments, tree order
};

/// Cuts `wall` (the anatomy's wall mesh with triangle_segment labels) into the pieces of
/// `region` at `level` (1 .. JigsawLevels). Every piece and the frame are closed manifolds
/// (every edge in exactly two triangles) and together hold every wall triangle labelled with a
/// region segment. InvalidArgument when the tree lacks the region's segments or the level does
/// not exist.
Result<JigsawPuzzle> CutJigsaw(const VesselTreeDesc& tree, const TriMesh& wall, JigsawRegion region, int level);

// [SECTION] board ------------------------------------------------------------------------------

/// How close a piece must be to snap: within kJigsawSnapFraction of its length (its longest
/// extent, JigsawPiece::extent; at least kJigsawSnapMinM) and within kJigsawSnapAngle of its home
/// orientation. Inside that reach a piece is not stopped by its neighbours (their caps touch it at
/// home).
constexpr Real kJigsawSnapFraction = 0.1;
constexpr Real kJigsawSnapMinM = 2e-3;
constexpr Real kJigsawSnapAngle = 20 * kDeg;

enum class DropOutcome {
  Snapped,    ///< in its place: placed, no longer movable
  Wrong,      ///< released over the assembly but not in its place (counted)
  Aside,      ///< released away from the assembly (not counted)
  Placed,     ///< the piece was already placed
};
const char* DropOutcomeName(DropOutcome outcome);

/// Poses of a puzzle's pieces, and what may move where. Placed pieces and the frame are
/// obstacles: a move stops where the moving piece would first cut into one (FCL triangle-mesh
/// collision along the path, in steps finer than the thinner piece).
class JigsawBoard {
 public:
  /// Scatters the pieces on a ring around the assembly in the coronal (x-z) plane from `seed`:
  /// at level 1 upright and at their home depth, at middle levels turned about the front view's
  /// axis (y), at the finest level turned about any axis and at any depth.
  static std::unique_ptr<JigsawBoard> Create(std::shared_ptr<const JigsawPuzzle> puzzle, uint64_t seed);
  ~JigsawBoard();
  JigsawBoard(const JigsawBoard&) = delete;
  JigsawBoard& operator=(const JigsawBoard&) = delete;

  const JigsawPuzzle& puzzle() const { return *puzzle_; }
  const JigsawPose& pose(int piece) const { return poses_[piece]; }
  bool placed(int piece) const { return placed_[piece] != 0; }
  int placed_count() const;
  /// Bounds of the assembled tree with the frame (unit: m).
  const Aabb& assembly_box() const { return assembly_; }

  /// Moves `piece` toward `target` along the straight path (positions and rotation blended);
  /// stops at the last pose that cuts into no placed piece or the frame. True when it reached
  /// the target. A placed piece does not move.
  bool Move(int piece, const JigsawPose& target);
  /// Lifts the piece and puts it down at `pose` (no path): refused (false) where it would cut
  /// into a placed piece or the frame, unless within its snap tolerance of home.
  bool Put(int piece, const JigsawPose& pose);
  /// Releases the piece where it is: snaps it home when close enough.
  DropOutcome Drop(int piece);
  /// Places every piece at home (the assembled tree, for the name and route games).
  void PlaceAll();
  /// True when the piece at `pose` would cut into a placed piece or the frame.
  bool Collides(int piece, const JigsawPose& pose) const;
  /// Smallest distance from the piece to the placed pieces and the frame (unit: m; 0 touching).
  Real Clearance(int piece) const;
  /// The piece whose surface a ray meets first (-1: none; -2: the frame); `t` its distance.
  int Pick(const Vec3& origin, const Vec3& direction, Real* t = nullptr) const;
  /// Bounds of a piece at its pose (unit: m).
  Aabb WorldBox(int piece, const JigsawPose& pose) const;

 private:
  JigsawBoard() = default;
  struct Collision;  // FCL models, in board.cpp
  std::shared_ptr<const JigsawPuzzle> puzzle_;
  std::vector<JigsawPose> poses_;
  std::vector<char> placed_;
  Aabb assembly_;
  std::unique_ptr<Collision> collision_;
};

// [SECTION] games and score --------------------------------------------------------------------

/// What one action did.
struct JigsawOutcome {
  bool ok = false;       ///< a correct placement, name, pick or route step
  bool counted = false;  ///< a wrong attempt that the score counts
  std::string what;      ///< "snapped", "wrong", "aside", "blocked", "right", "not next", ...
};

/// Totals that the score is a function of.
struct JigsawTally {
  int items = 0;    ///< pieces to place or name, or route steps to click
  int done = 0;     ///< of them done right
  int wrong = 0;    ///< wrong attempts
  int hints = 0;
};

/// Score in [0, 100] (docs/jigsaw.md): 100 * done / items, minus 5 per wrong attempt and 10 per
/// hint, minus up to 20 for time beyond the par of the mode (par_s per item: 20 assemble, 8
/// name, 5 route): 10 * (t / par - 1) clamped to [0, 20].
double JigsawScore(JigsawMode mode, const JigsawTally& tally, double elapsed_s);
/// Seconds per item the mode's time par allows.
double JigsawParSeconds(JigsawMode mode);

/// One game: the board and the mode's state. Deterministic from (puzzle, mode, seed, actions).
class JigsawGame {
 public:
  JigsawGame(std::shared_ptr<const JigsawPuzzle> puzzle, JigsawMode mode, uint64_t seed);
  JigsawMode mode() const { return mode_; }
  JigsawBoard& board() { return *board_; }
  const JigsawBoard& board() const { return *board_; }
  const JigsawPuzzle& puzzle() const { return board_->puzzle(); }
  const JigsawTally& tally() const { return tally_; }
  bool finished() const { return tally_.done >= tally_.items; }

  // assemble
  /// Moves a piece toward a pose (stopped by placed pieces: ok false, what "blocked").
  JigsawOutcome MovePiece(int piece, const JigsawPose& target);
  /// Lifts a piece to a pose (refused, "blocked", inside a placed piece) and releases it there.
  JigsawOutcome PutPiece(int piece, const JigsawPose& pose);
  /// Releases a piece where it is.
  JigsawOutcome DropPiece(int piece);

  // name
  /// Names a piece (by one of the puzzle's piece names).
  JigsawOutcome NamePiece(int piece, const std::string& name);
  /// The name the reverse game asks for ("" when every piece is named).
  const std::string& Prompt() const;
  /// Answers the prompt by clicking a piece.
  JigsawOutcome FindPiece(int piece);
  bool named(int piece) const { return named_[piece] != 0; }

  // route
  /// The segment the route leads to ("" when every route is done), and the steps so far.
  const std::string& RouteTarget() const;
  const std::vector<int>& RouteSoFar() const { return route_so_far_; }
  /// The whole route to the current target: segment indices from the access vessel.
  std::vector<int> RouteAnswer() const;
  /// Clicks a segment (tree index): right when it is the route's next segment.
  JigsawOutcome ClickSegment(int segment);

  /// Shows the parent of a piece (returns it; -1 the frame); costs a hint.
  int Hint(int piece);

 private:
  void NextPrompt();
  std::shared_ptr<const JigsawPuzzle> puzzle_;
  JigsawMode mode_;
  std::unique_ptr<JigsawBoard> board_;
  JigsawTally tally_;
  std::vector<char> named_;
  std::vector<int> prompt_order_;
  size_t prompt_ = 0;
  std::vector<int> route_targets_;
  size_t route_ = 0;
  std::vector<int> route_so_far_;
  std::string empty_;
};

}  // namespace sim
