// The anatomy atlas screen: browse the shipped anatomies and their lesion presets, see each as a
// projection angiogram (AP or lateral, whole tree or the procedure region) with its segments.
#pragma once

#include <future>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sim/anatomy.h"

namespace app {

class AtlasScreen {
 public:
  AtlasScreen();
  /// Selects an anatomy ("NAME" or "NAME:PRESET"); builds its mesh and pictures. False with a
  /// message shown in the screen when it does not load.
  bool Select(const std::string& name);
  /// Starts building an anatomy's mesh off the UI thread (seconds, the first time): Draw shows
  /// the progress until it is built, then selects it. The window never freezes for it.
  void Request(const std::string& name);
  /// An anatomy requested and still being built.
  bool loading() const { return pending_.valid(); }
  /// Draws the screen filling the ImGui display.
  void Draw();
  const std::string& status() const { return status_; }
  /// Why the last requested anatomy did not load (empty when it did); TakeError clears it.
  std::string TakeError() { return std::exchange(error_, {}); }

 private:
  void RenderPicture();
  void DrawLoading();

  std::vector<std::string> names_;
  std::string selected_, preset_;
  sim::VesselTreeDesc tree_;
  std::shared_ptr<const sim::Anatomy> anatomy_;
  sim::TriMesh mesh_;
  bool lateral_ = false, region_ = true;
  unsigned texture_ = 0;
  int tex_w_ = 0, tex_h_ = 0;
  std::string status_;
  std::string error_;
  std::string pending_name_;
  std::future<bool> pending_;  ///< the requested anatomy's build (true: loaded)
};

}  // namespace app
