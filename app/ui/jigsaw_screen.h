// The anatomy jigsaw screen: choose a region, mode and level; the region's pieces are cut off the
// UI thread (the first time an anatomy's wall is meshed, 12-24 s, with a progress bar) and drawn
// in 3D. Assemble: drag a piece in the view plane (left button), wheel for depth, right-drag to
// turn it, drag the background to orbit. Name: click a piece and choose its name, or find the
// piece a name asks for. Route: click the segments from the access vessel to the target in
// order. Hints, a timer and the score (sim/jigsaw.h) are shown; the model decides everything.
#pragma once

#include <array>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "render/jigsaw_view.h"
#include "sim/jigsaw.h"

namespace app {

class JigsawScreen {
 public:
  JigsawScreen();
  ~JigsawScreen();
  /// Draws the screen filling the ImGui display; `now_s` is the application's clock.
  void Draw(double now_s);
  /// Cuts the chosen region off the UI thread; the game starts when it is ready.
  void Start(sim::JigsawRegion region, sim::JigsawMode mode, int level, uint64_t seed);
  bool loading() const { return pending_.valid(); }
  /// The game in play (null before one starts).
  const sim::JigsawGame* game() const { return game_.get(); }
  /// A finished game not yet stored: the result's inputs, taken once.
  struct Finished {
    std::string anatomy;
    double elapsed_s = 0;
  };
  std::optional<Finished> TakeFinished();
  /// Set by the caller after storing (shown under the score).
  std::string stored_note;

  // for the UI driver and the snapshot: where things are on screen (pixels, whole window)
  /// A point on the surface of piece `name` (at its pose) that a click there picks; false if
  /// there is no such piece or none of its surface is in view. "frame" names the frame.
  bool PieceAnchor(const std::string& name, float* x, float* y) const;
  /// Where that point is when the piece is at home.
  bool HomeAnchor(const std::string& name, float* x, float* y) const;
  const std::string& status() const { return status_; }
  const std::string& error() const { return error_; }

 private:
  void DrawSetup();
  void DrawGamePanel(double now_s);
  void DrawView();
  void HandleMouse(float x0, float y0, float w, float h);
  void OnPress(float px, float py);
  void OnClickPiece(int piece);
  int PieceByName(const std::string& name) const;
  std::vector<std::array<float, 3>> Colours() const;
  int AnchorVertex(int piece) const;

  // setup
  int region_ = 0, mode_ = 0, level_ = 1;
  int seed_ = 1;
  // loading
  std::future<std::string> pending_;  ///< "" when cut, else why not
  std::shared_ptr<const sim::JigsawPuzzle> next_;
  std::string loading_what_;
  double load_started_s_ = -1;
  // the game
  std::unique_ptr<sim::JigsawGame> game_;
  std::string anatomy_;
  std::unique_ptr<JigsawRenderer> renderer_;
  JigsawCamera camera_;
  double start_s_ = -1, now_s_ = 0, end_s_ = -1;
  bool finished_taken_ = false;
  int selected_ = -1, hint_of_ = -1, hint_parent_ = -2;
  bool reverse_ = false;  ///< name game: find the piece a name asks for
  // the mouse on the view
  float view_x_ = 0, view_y_ = 0, view_w_ = 0, view_h_ = 0;
  int drag_ = -1, turn_ = -1;
  bool blocked_ = false;  ///< the drag in hand was stopped by a placed piece
  bool orbit_ = false;
  float last_x_ = 0, last_y_ = 0;
  double grab_depth_ = 0;
  std::string status_, error_;
  std::vector<int> route_clicked_;
};

}  // namespace app
