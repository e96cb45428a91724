#include "ui/atlas_screen.h"

#include <chrono>
#include <map>
#include <mutex>

#include <imgui.h>

#include <cstdio>

#include "content/content.h"
#include "content/jigsaw_content.h"
#include "platform/backend.h"
#include "render/projection.h"
#include "run/run_builder.h"

namespace app {

AtlasScreen::AtlasScreen() : names_(AnatomyNames()) {}

namespace {
// an anatomy as the atlas shows it: its lumen and its wall mesh (seconds to build: kept for the
// process, so the atlas opens at once the second time)
struct AtlasEntry {
  sim::VesselTreeDesc tree;
  std::shared_ptr<const sim::Anatomy> anatomy;
  sim::TriMesh mesh;
  sim::MeshReport report;
};
sim::Result<std::shared_ptr<const AtlasEntry>> CachedAnatomy(const std::string& name) {
  static std::mutex mu;
  static std::map<std::string, std::shared_ptr<const AtlasEntry>> cache;
  std::lock_guard<std::mutex> lock(mu);
  if (auto it = cache.find(name); it != cache.end()) return it->second;
  auto loaded = LoadAnatomy(name);
  if (!loaded) return loaded.error();
  auto e = std::make_shared<AtlasEntry>();
  e->tree = std::move(loaded->tree);
  e->anatomy = std::move(loaded->anatomy);
  // meshed once and kept on disk with the jigsaw's (content/jigsaw_content.h)
  auto wall = CachedWallMesh(name, kJigsawWallResolution);
  e->mesh = wall ? std::move(wall.value()) : e->anatomy->WallMesh(kJigsawWallResolution);
  e->report = sim::InspectMesh(e->mesh);
  cache[name] = e;
  return std::shared_ptr<const AtlasEntry>(e);
}
}  // namespace

void AtlasScreen::Request(const std::string& name) {
  if (loading()) return;  // one build at a time; the list is inert meanwhile
  pending_name_ = name;
  pending_ = std::async(std::launch::async, [name] { return CachedAnatomy(name).ok(); });
}

// the requested anatomy still building: its name and a moving bar (the mesh's end is not known)
void AtlasScreen::DrawLoading() {
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(ImVec2(vp->Pos.x + vp->Size.x * 0.5f, vp->Pos.y + vp->Size.y * 0.5f), ImGuiCond_Always,
                          ImVec2(0.5f, 0.5f));
  ImGui::Begin("atlas-loading", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize);
  ImGui::Text("Building the wall mesh of %s ...", pending_name_.c_str());
  ImGui::ProgressBar(-1.0f * static_cast<float>(ImGui::GetTime()), ImVec2(360, 0), "");
  ImGui::End();
}

bool AtlasScreen::Select(const std::string& name) {
  auto loaded = CachedAnatomy(name);
  if (!loaded) {
    status_ = loaded.error().message;
    return false;
  }
  const AtlasEntry& e = *loaded.value();
  const size_t colon = name.rfind(':');
  selected_ = name.substr(0, colon);
  preset_ = colon == std::string::npos ? "" : name.substr(colon + 1);
  tree_ = e.tree;
  anatomy_ = e.anatomy;
  mesh_ = e.mesh;
  const sim::MeshReport r = e.report;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s: %zu segments, %zu lesions; wall mesh %d triangles, %s, volume %.0f mL",
                name.c_str(), tree_.segments.size(), tree_.lesions.size(), r.triangles,
                r.closed() && r.oriented() ? "closed and oriented" : "NOT CLOSED", r.volume * 1e6);
  status_ = buf;
  RenderPicture();
  return true;
}

void AtlasScreen::RenderPicture() {
  if (!anatomy_) return;
  sim::Aabb box = anatomy_->lumen().Bounds(), region;
  std::vector<std::string> regions;
  std::string focus;
  for (const auto& s : tree_.segments) {
    regions.push_back(s.region);
    if (s.region != "coronary" && s.region != "neuro") continue;
    focus = s.region;
    for (const auto& c : s.points) region.Add(c.p_mm * sim::kMm);
  }
  const bool zoom = region_ && !region.Empty();
  if (zoom) box = region;
  const sim::Vec3 pad{3e-3, 3e-3, 3e-3};
  const double extent = std::max(box.hi.z - box.lo.z, (lateral_ ? box.hi.y - box.lo.y : box.hi.x - box.lo.x));
  const std::vector<float> weight = RegionWeights(mesh_, regions, focus, zoom ? 0.08f : 1.0f);
  const Projection p = ProjectThickness(mesh_, lateral_ ? View::Lateral : View::AP, box.lo - pad, box.hi + pad,
                                        std::max(0.08e-3, extent / 900), &weight);
  texture_ = UploadGreyTexture(Angiogram(p), p.width, p.height, texture_);
  tex_w_ = p.width;
  tex_h_ = p.height;
}

void AtlasScreen::Draw() {
  // a requested anatomy: selected once built (from the cache, at once), its progress until then
  if (loading() && pending_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    pending_.get();
    if (!Select(pending_name_)) error_ = status_;  // Select's own load names why
  }
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(vp->Pos);
  ImGui::SetNextWindowSize(vp->Size);
  ImGui::Begin("IR Trainer", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoBringToFrontOnFocus);
  ImGui::TextUnformatted("IR Trainer  |  Anatomy atlas");
  ImGui::Separator();

  // left: anatomies and presets
  ImGui::BeginChild("list", ImVec2(250, -ImGui::GetFrameHeightWithSpacing()), true);
  ImGui::TextDisabled("Anatomies");
  for (const auto& n : names_)
    if (ImGui::Selectable(n.c_str(), n == selected_)) Request(n);
  if (!tree_.presets.empty()) {
    ImGui::Separator();
    ImGui::TextDisabled("Lesion presets");
    if (ImGui::Selectable("(none)", preset_.empty())) Request(selected_);
    for (const auto& p : tree_.presets) {
      if (ImGui::Selectable(p.name.c_str(), p.name == preset_)) Request(selected_ + ":" + p.name);
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", p.description.c_str());
    }
  }
  ImGui::EndChild();
  ImGui::SameLine();

  // centre: the picture
  ImGui::BeginChild("picture", ImVec2(ImGui::GetContentRegionAvail().x - 430, -ImGui::GetFrameHeightWithSpacing()), true);
  bool changed = ImGui::Checkbox("Lateral", &lateral_);
  ImGui::SameLine();
  changed |= ImGui::Checkbox("Procedure region", &region_);
  if (changed) RenderPicture();
  if (texture_) {
    const ImVec2 avail = ImGui::GetContentRegionAvail();
    const float scale = std::min(avail.x / tex_w_, avail.y / tex_h_);
    ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(texture_)), ImVec2(tex_w_ * scale, tex_h_ * scale));
  } else {
    ImGui::TextWrapped("Choose an anatomy on the left.");
  }
  ImGui::EndChild();
  ImGui::SameLine();

  // right: segments and lesions
  ImGui::BeginChild("segments", ImVec2(0, -ImGui::GetFrameHeightWithSpacing()), true);
  if (ImGui::BeginTable("seg", 3, ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY | ImGuiTableFlags_BordersInnerV,
                        ImVec2(0, ImGui::GetContentRegionAvail().y * 0.75f))) {
    ImGui::TableSetupColumn("segment");
    ImGui::TableSetupColumn("length mm", ImGuiTableColumnFlags_WidthFixed, 70);
    ImGui::TableSetupColumn("radius mm", ImGuiTableColumnFlags_WidthFixed, 70);
    ImGui::TableSetupScrollFreeze(0, 1);
    ImGui::TableHeadersRow();
    for (size_t i = 0; i < tree_.segments.size(); ++i) {
      const sim::SegmentDesc& s = tree_.segments[i];
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(s.name.c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%.1f", sim::SegmentLengthBeyondOstiumMm(tree_, static_cast<int>(i)));  // from the ostium
      ImGui::TableNextColumn();
      ImGui::Text("%.2f", sim::SegmentMeanRadiusMm(s));
    }
    ImGui::EndTable();
  }
  ImGui::TextDisabled("Lesions");
  for (const auto& l : tree_.lesions) ImGui::BulletText("%s on %s", l.id.c_str(), l.segment.c_str());
  if (tree_.lesions.empty()) ImGui::TextUnformatted("none");
  ImGui::EndChild();

  ImGui::TextUnformatted(status_.c_str());
  ImGui::End();
  if (loading()) DrawLoading();
}

}  // namespace app
