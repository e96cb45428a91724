#include "ui/jigsaw_screen.h"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "content/jigsaw_content.h"
#include "ui/screens/widgets.h"

namespace app {

namespace {

constexpr sim::JigsawRegion kRegions[] = {sim::JigsawRegion::Coronary, sim::JigsawRegion::Arch, sim::JigsawRegion::Willis};
constexpr const char* kRegionTitles[] = {"Coronary tree", "Aortic arch and great vessels", "Circle of Willis"};
constexpr sim::JigsawMode kModes[] = {sim::JigsawMode::Assemble, sim::JigsawMode::Name, sim::JigsawMode::Route};
constexpr const char* kModeTitles[] = {"Assemble", "Name", "Route"};

std::array<float, 3> Hue(int i) {
  // golden-ratio hues, fairly saturated, so neighbours differ
  const float h = std::fmod(0.11f + 0.618034f * float(i), 1.0f) * 6, s = 0.55f, v = 0.92f;
  const int k = int(h);
  const float f = h - float(k), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (k % 6) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

std::string Clock(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%d:%02d", int(s) / 60, int(s) % 60);
  return b;
}

}  // namespace

JigsawScreen::JigsawScreen() = default;
JigsawScreen::~JigsawScreen() {
  if (pending_.valid()) pending_.wait();
}

void JigsawScreen::Start(sim::JigsawRegion region, sim::JigsawMode mode, int level, uint64_t seed) {
  if (loading()) return;
  region_ = int(std::find(std::begin(kRegions), std::end(kRegions), region) - std::begin(kRegions));
  mode_ = int(std::find(std::begin(kModes), std::end(kModes), mode) - std::begin(kModes));
  level_ = level;
  seed_ = int(seed);
  anatomy_ = DefaultJigsawAnatomy(region);
  const int cut_level = mode == sim::JigsawMode::Route ? sim::JigsawLevels(region) : level;
  loading_what_ = "Cutting the " + std::string(kRegionTitles[region_]) + " of " + anatomy_ +
                  " (the first time, its wall is meshed: 12-24 s) ...";
  load_started_s_ = -1;
  game_.reset();
  pending_ = std::async(std::launch::async, [this, region, cut_level]() -> std::string {
    auto pz = LoadJigsawPuzzle(anatomy_, region, cut_level);
    if (!pz) return pz.error().message;
    next_ = pz.value();
    return "";
  });
}

std::optional<JigsawScreen::Finished> JigsawScreen::TakeFinished() {
  if (!game_ || end_s_ < 0 || finished_taken_) return std::nullopt;
  finished_taken_ = true;
  return Finished{anatomy_, end_s_ - start_s_};
}

int JigsawScreen::PieceByName(const std::string& name) const {
  if (!game_) return -1;
  const auto& pz = game_->puzzle();
  for (size_t i = 0; i < pz.pieces.size(); ++i)
    if (pz.pieces[i].name == name) return int(i);
  return -1;
}

std::vector<std::array<float, 3>> JigsawScreen::Colours() const {
  std::vector<std::array<float, 3>> c;
  if (!game_) return c;
  const size_t n = game_->puzzle().pieces.size();
  for (size_t i = 0; i < n; ++i) {
    std::array<float, 3> k = Hue(int(i));
    if (game_->mode() == sim::JigsawMode::Name) k = game_->named(int(i)) ? std::array<float, 3>{0.35f, 0.8f, 0.4f} : std::array<float, 3>{0.62f, 0.68f, 0.78f};
    if (game_->mode() == sim::JigsawMode::Route) {
      k = {0.78f, 0.42f, 0.4f};
      for (int s : game_->RouteSoFar())
        if (game_->puzzle().segment_piece[s] == int(i)) k = {0.35f, 0.8f, 0.4f};
    }
    if (int(i) == hint_parent_) k = {1.0f, 0.9f, 0.2f};
    if (int(i) == selected_) k = {std::min(1.0f, k[0] * 0.5f + 0.6f), std::min(1.0f, k[1] * 0.5f + 0.45f), 0.2f};
    c.push_back(k);
  }
  return c;
}

// [SECTION] the mouse on the view

void JigsawScreen::OnClickPiece(int piece) {
  const sim::JigsawPuzzle& pz = game_->puzzle();
  selected_ = piece;
  hint_parent_ = -2;
  if (game_->mode() == sim::JigsawMode::Name && reverse_) {
    const std::string asked = game_->Prompt();
    const auto o = game_->FindPiece(piece);
    status_ = o.ok ? "Right: that is the " + asked + "." : "Not the " + asked + " (counted).";
  } else if (game_->mode() == sim::JigsawMode::Route) {
    const int segment = pz.pieces[piece].segments.front();
    const auto o = game_->ClickSegment(segment);
    status_ = o.ok ? (o.what == "reached" ? "Reached: " + pz.segment_names[segment] + "." : "Right: " + pz.segment_names[segment] + ".")
                   : pz.segment_names[segment] + " is not the next segment (counted).";
  }
}

void JigsawScreen::OnPress(float px, float py) {
  sim::Vec3 o, d;
  camera_.Ray(px, py, int(view_w_), int(view_h_), &o, &d);
  sim::Real t = 0;
  const int hit = game_->board().Pick(o, d, &t);
  if (hit < 0) {
    orbit_ = true;
    return;
  }
  if (game_->mode() == sim::JigsawMode::Assemble) {
    selected_ = hit;
    hint_parent_ = -2;
    if (!game_->board().placed(hit)) {
      drag_ = hit;
      sim::Vec3 e, r, u, f;
      camera_.Basis(&e, &r, &u, &f);
      grab_depth_ = sim::Dot(o + d * t - e, f);
    }
    return;
  }
  OnClickPiece(hit);
}

void JigsawScreen::HandleMouse(float x0, float y0, float w, float h) {
  const ImGuiIO& io = ImGui::GetIO();
  const float px = io.MousePos.x - x0, py = io.MousePos.y - y0;
  const bool over = px >= 0 && py >= 0 && px < w && py < h;
  const float dx = io.MousePos.x - last_x_, dy = io.MousePos.y - last_y_;
  last_x_ = io.MousePos.x;
  last_y_ = io.MousePos.y;
  if (over && ImGui::IsMouseClicked(0) && game_ && end_s_ < 0) OnPress(px, py);
  if (over && ImGui::IsMouseClicked(1) && game_ && game_->mode() == sim::JigsawMode::Assemble) {
    sim::Vec3 o, d;
    camera_.Ray(px, py, int(w), int(h), &o, &d);
    const int hit = game_->board().Pick(o, d);
    turn_ = hit >= 0 && !game_->board().placed(hit) ? hit : -1;
    orbit_ = turn_ < 0;
  }
  sim::Vec3 e, r, u, f;
  camera_.Basis(&e, &r, &u, &f);
  // drag in the view plane at the grabbed point's depth
  if (drag_ >= 0 && ImGui::IsMouseDown(0) && (dx != 0 || dy != 0)) {
    const double ps = camera_.PixelSize(grab_depth_, int(h));
    sim::JigsawPose target = game_->board().pose(drag_);
    target.position += (r * dx - u * dy) * ps;
    const auto o = game_->MovePiece(drag_, target);
    if (!o.ok) status_ = "Stopped: a piece cannot pass through a placed one.", blocked_ = true;
  }
  // turn about the view's up and right axes
  if (turn_ >= 0 && ImGui::IsMouseDown(1) && (dx != 0 || dy != 0)) {
    sim::JigsawPose target = game_->board().pose(turn_);
    target.rotation = sim::Compose(sim::RotationFromVector((u * dx + r * dy) * (0.6 * sim::kDeg)), target.rotation);
    if (!game_->MovePiece(turn_, target).ok) status_ = "Stopped: a piece cannot pass through a placed one.";
  }
  // the wheel moves the held (or selected) piece in depth, else zooms
  if (over && io.MouseWheel != 0) {
    const int p = drag_ >= 0 ? drag_ : selected_;
    if (game_ && game_->mode() == sim::JigsawMode::Assemble && p >= 0 && !game_->board().placed(p)) {
      sim::JigsawPose target = game_->board().pose(p);
      target.position += f * (io.MouseWheel * 2e-3);
      if (!game_->MovePiece(p, target).ok) status_ = "Stopped: a piece cannot pass through a placed one.";
    } else {
      camera_.distance *= std::pow(0.9, io.MouseWheel);
    }
  }
  if (orbit_ && (ImGui::IsMouseDown(0) || ImGui::IsMouseDown(1))) {
    camera_.azimuth_deg += dx * 0.4;
    camera_.elevation_deg = std::clamp(camera_.elevation_deg + dy * 0.4, -85.0, 85.0);
  }
  if (drag_ >= 0 && ImGui::IsMouseReleased(0)) {
    const auto o = game_->DropPiece(drag_);
    const std::string& name = game_->puzzle().pieces[drag_].name;
    // a drag that was stopped says so beside where the piece was left
    const std::string stopped = blocked_ ? "Stopped: a piece cannot pass through a placed one. " : "";
    if (o.ok) status_ = stopped + "Snapped into place: " + name + ".";
    else if (o.counted) status_ = stopped + "Not its place: " + name + " (a wrong drop, counted).";
    else if (o.what == "aside") status_ = stopped + "Put aside: " + name + ".";
    drag_ = -1;
    blocked_ = false;
  }
  if (!ImGui::IsMouseDown(0) && !ImGui::IsMouseDown(1)) orbit_ = false, turn_ = -1;
}

// [SECTION] anchors for the driver

int JigsawScreen::AnchorVertex(int piece) const {
  // the frame is piece -2 to Pick, and stays at home
  const sim::JigsawPiece& p = piece == -2 ? game_->puzzle().frame : game_->puzzle().pieces[piece];
  const sim::JigsawPose pose = piece == -2 ? sim::JigsawPose{p.home} : game_->board().pose(piece);
  // candidates spread over the piece, the nearest to its centre first
  std::vector<int> order;
  const int step = std::max<int>(1, int(p.mesh.vertices.size()) / 60);
  for (int v = 0; v < int(p.mesh.vertices.size()); v += step) order.push_back(v);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return sim::Length(p.mesh.vertices[a]) < sim::Length(p.mesh.vertices[b]); });
  for (int v : order) {
    float x, y;
    if (!camera_.Project(sim::Apply(pose, p.mesh.vertices[v]), int(view_w_), int(view_h_), &x, &y)) continue;
    if (x < 2 || y < 2 || x > view_w_ - 2 || y > view_h_ - 2) continue;
    sim::Vec3 o, d;
    camera_.Ray(std::floor(x) + 0.5f, std::floor(y) + 0.5f, int(view_w_), int(view_h_), &o, &d);
    if (game_->board().Pick(o, d) == piece) return v;
  }
  return -1;
}

bool JigsawScreen::PieceAnchor(const std::string& name, float* x, float* y) const {
  const int piece = name == "frame" && game_ ? -2 : PieceByName(name);
  if (piece == -1) return false;
  const int v = AnchorVertex(piece);
  if (v < 0) return false;
  const auto& p = piece == -2 ? game_->puzzle().frame : game_->puzzle().pieces[piece];
  const sim::JigsawPose pose = piece == -2 ? sim::JigsawPose{p.home} : game_->board().pose(piece);
  if (!camera_.Project(sim::Apply(pose, p.mesh.vertices[v]), int(view_w_), int(view_h_), x, y)) return false;
  *x = std::floor(*x) + 0.5f + view_x_;
  *y = std::floor(*y) + 0.5f + view_y_;
  return true;
}

bool JigsawScreen::HomeAnchor(const std::string& name, float* x, float* y) const {
  const int piece = PieceByName(name);
  if (piece < 0) return false;
  const int v = AnchorVertex(piece);
  if (v < 0) return false;
  const auto& p = game_->puzzle().pieces[piece];
  if (!camera_.Project(p.home + p.mesh.vertices[v], int(view_w_), int(view_h_), x, y)) return false;
  *x += view_x_;
  *y += view_y_;
  return true;
}

// [SECTION] panels

void JigsawScreen::DrawSetup() {
  ImGui::TextDisabled("Region");
  for (int i = 0; i < 3; ++i) {
    if (ui::Button(kRegionTitles[i])) region_ = i, level_ = std::min(level_, sim::JigsawLevels(kRegions[i]));
    if (i == region_) ImGui::SameLine(), ui::ColoredText(ui::kGreen, "<");
  }
  ImGui::Spacing();
  ImGui::TextDisabled("Mode");
  for (int i = 0; i < 3; ++i) {
    if (i) ImGui::SameLine();
    if (ui::Button(kModeTitles[i])) mode_ = i;
  }
  ImGui::Text("Mode: %s", kModeTitles[mode_]);
  ImGui::Spacing();
  const int levels = sim::JigsawLevels(kRegions[region_]);
  if (kModes[mode_] == sim::JigsawMode::Route) {
    ImGui::TextWrapped("Route is played on every segment.");
  } else {
    ImGui::TextDisabled("Level (1: a few large pieces, %d: every segment)", levels);
    for (int l = 1; l <= levels; ++l) {
      if (l > 1) ImGui::SameLine();
      if (ui::Button(("Level " + std::to_string(l)).c_str())) level_ = l;
    }
    ImGui::Text("Level %d of %d", level_, levels);
  }
  ImGui::Spacing();
  if (ui::Button("Start", !loading(), ImVec2(160, 0))) Start(kRegions[region_], kModes[mode_], level_, uint64_t(seed_));
}

void JigsawScreen::DrawGamePanel(double now_s) {
  const sim::JigsawPuzzle& pz = game_->puzzle();
  const sim::JigsawTally& t = game_->tally();
  const double elapsed = (end_s_ >= 0 ? end_s_ : now_s) - start_s_;
  ImGui::Text("%s, %s, level %d", kRegionTitles[region_], kModeTitles[mode_], pz.level);
  ImGui::Text("Time %s", Clock(elapsed).c_str());
  const char* unit = game_->mode() == sim::JigsawMode::Assemble ? "placed" : game_->mode() == sim::JigsawMode::Name ? "named" : "route steps";
  ImGui::Text("%d of %d %s, %d wrong, %d hints", t.done, t.items, unit, t.wrong, t.hints);
  ImGui::Text("Score %.0f", sim::JigsawScore(game_->mode(), t, elapsed));
  ImGui::Separator();
  if (end_s_ >= 0) {
    ui::ColoredText(ui::kGreen, "Finished: score %.0f", sim::JigsawScore(game_->mode(), t, elapsed));
    if (!stored_note.empty()) ImGui::TextWrapped("%s", stored_note.c_str());
    if (ui::Button("New game")) game_.reset(), end_s_ = -1;
    return;
  }
  switch (game_->mode()) {
    case sim::JigsawMode::Assemble:
      ImGui::TextWrapped("Drag a piece to its place (wheel: depth, right-drag: turn it; drag the background to turn the view).");
      break;
    case sim::JigsawMode::Name:
      if (ui::Button(reverse_ ? "Name the pieces instead" : "Find pieces by name instead")) reverse_ = !reverse_, selected_ = -1;
      if (reverse_) {
        ImGui::TextWrapped("Click the piece:");
        ui::ColoredText(ui::kAmber, "%s", game_->Prompt().c_str());
      } else if (selected_ < 0 || game_->named(selected_)) {
        ImGui::TextWrapped("Click a piece, then choose its name.");
      } else {
        ImGui::TextWrapped("Which is the highlighted piece?");
        std::vector<std::string> names;
        for (const auto& p : pz.pieces) names.push_back(p.name);
        std::sort(names.begin(), names.end());
        ImGui::BeginChild("names", ImVec2(0, 260), true);
        for (const auto& n : names)
          if (ui::Button(n.c_str())) {
            const auto o = game_->NamePiece(selected_, n);
            status_ = o.ok ? "Right: " + n + "." : "Not the " + n + " (counted).";
            if (o.ok) selected_ = -1;
          }
        ImGui::EndChild();
      }
      break;
    case sim::JigsawMode::Route: {
      ImGui::TextWrapped("Click, from the access vessel, the segments a wire passes to reach:");
      ui::ColoredText(ui::kAmber, "%s", game_->RouteTarget().c_str());
      std::string so_far;
      for (int s : game_->RouteSoFar()) so_far += (so_far.empty() ? "" : " > ") + pz.segment_names[s];
      if (!so_far.empty()) ImGui::TextWrapped("So far: %s", so_far.c_str());
      break;
    }
  }
  ImGui::Spacing();
  if (ui::Button("Hint", selected_ >= 0)) {
    hint_parent_ = game_->Hint(selected_);
    status_ = "Hint: the " + pz.pieces[selected_].name + " leaves " +
              (hint_parent_ < 0 ? std::string("the trunk") : "the " + pz.pieces[hint_parent_].name) + " (costs 10 points).";
  }
  ImGui::SameLine();
  if (ui::Button("Finish")) end_s_ = now_s;
  if (game_->finished()) end_s_ = now_s;
}

void JigsawScreen::DrawView() {
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const ImVec2 at = ImGui::GetCursorScreenPos();
  view_x_ = at.x, view_y_ = at.y, view_w_ = std::max(64.0f, avail.x), view_h_ = std::max(64.0f, avail.y);
  if (!game_) {
    ImGui::TextWrapped("Choose a region, a mode and a level on the left, then Start.");
    return;
  }
  if (!renderer_) {
    auto r = JigsawRenderer::Create();
    if (!r) {
      error_ = r.error().message;
      return;
    }
    renderer_ = std::move(r.value());
    renderer_->SetPuzzle(game_->puzzle());
  }
  HandleMouse(at.x, at.y, view_w_, view_h_);
  renderer_->Render(game_->board(), camera_, Colours(), int(view_w_), int(view_h_));
  // the framebuffer's rows are bottom first: flip the texture coordinates
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(renderer_->texture())), ImVec2(view_w_, view_h_),
               ImVec2(0, 1), ImVec2(1, 0));
}

void JigsawScreen::Draw(double now_s) {
  now_s_ = now_s;
  if (loading() && pending_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    const std::string why = pending_.get();
    if (!why.empty()) {
      error_ = why;
    } else {
      game_ = std::make_unique<sim::JigsawGame>(next_, kModes[mode_], uint64_t(seed_));
      if (renderer_) renderer_->SetPuzzle(game_->puzzle());
      camera_ = FrameBoard(game_->board());
      start_s_ = now_s;
      end_s_ = -1;
      finished_taken_ = false;
      stored_note.clear();
      selected_ = drag_ = -1;
      hint_parent_ = -2;
      status_ = game_->mode() == sim::JigsawMode::Assemble ? "Pieces scattered: drag each to its place." : "";
    }
  }
  if (loading() && load_started_s_ < 0) load_started_s_ = now_s;
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(vp->Pos);
  ImGui::SetNextWindowSize(vp->Size);
  ImGui::Begin("IR Trainer", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoBringToFrontOnFocus |
                   ImGuiWindowFlags_NoScrollWithMouse);
  ImGui::TextUnformatted("IR Trainer  |  Anatomy jigsaw");
  ImGui::Separator();
  ImGui::BeginChild("panel", ImVec2(330, -ImGui::GetFrameHeightWithSpacing()), true);
  if (game_) DrawGamePanel(now_s);
  else DrawSetup();
  ImGui::EndChild();
  ImGui::SameLine();
  ImGui::BeginChild("view", ImVec2(0, -ImGui::GetFrameHeightWithSpacing()), false,
                    ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse | ImGuiWindowFlags_NoMove);
  DrawView();
  ImGui::EndChild();
  ImGui::TextUnformatted(status_.c_str());
  ImGui::End();
  if (loading()) {
    ImGui::SetNextWindowPos(ImVec2(vp->Pos.x + vp->Size.x * 0.5f, vp->Pos.y + vp->Size.y * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
    ImGui::Begin("jigsaw-loading", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize);
    ImGui::TextUnformatted(loading_what_.c_str());
    ImGui::ProgressBar(-1.0f * static_cast<float>(ImGui::GetTime()), ImVec2(420, 0), "");
    ImGui::End();
  }
}

}  // namespace app
