// The anatomy atlas screen: browse the shipped anatomies and their lesion presets, see each as a
// projection angiogram (AP or lateral, whole tree or the procedure region) with its segments.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/anatomy.h"

namespace app {

class AtlasScreen {
 public:
  AtlasScreen();
  /// Selects an anatomy ("NAME" or "NAME:PRESET"); builds its mesh and pictures. False with a
  /// message shown in the screen when it does not load.
  bool Select(const std::string& name);
  /// Draws the screen filling the ImGui display.
  void Draw();
  const std::string& status() const { return status_; }

 private:
  void RenderPicture();

  std::vector<std::string> names_;
  std::string selected_, preset_;
  sim::VesselTreeDesc tree_;
  std::shared_ptr<const sim::Anatomy> anatomy_;
  sim::TriMesh mesh_;
  bool lateral_ = false, region_ = true;
  unsigned texture_ = 0;
  int tex_w_ = 0, tex_h_ = 0;
  std::string status_;
};

}  // namespace app
