// The anatomy jigsaw (issue 25): one frame of the 3D view with every piece of the finest level in
// view (1160 x 780, the view of the 1500 x 900 window; target: median <= 16 ms on OSMesa), and
// cutting a region into its finest pieces (target <= 2 s). The walls are the region's own
// subtree meshed at the game's 0.5 mm (tests/support/jigsaw_scene.h): the game cuts the whole
// anatomy's cached wall, whose region part has the same triangles.
#include <benchmark/benchmark.h>

#include <map>

#include "jigsaw_scene.h"
#include "platform/backend.h"
#include "render/frame.h"
#include "render/gl_api.h"
#include "render/jigsaw_view.h"

namespace {

struct Scene {
  std::unique_ptr<app::JigsawRenderer> renderer;
  std::shared_ptr<const sim::JigsawPuzzle> puzzle;
  std::unique_ptr<sim::JigsawBoard> board;
  app::JigsawCamera camera;
  std::string error;
};

Scene& For(sim::JigsawRegion region) {
  static std::unique_ptr<app::Backend> ctx;
  static std::map<int, Scene> scenes;
  auto it = scenes.find(int(region));
  if (it != scenes.end()) return it->second;
  Scene& s = scenes[int(region)];
  if (!ctx) {
    auto c = app::MakeOffscreenContext();
    if (!c) {
      s.error = c.error().message;
      return s;
    }
    ctx = std::move(c.value());
  }
  const auto& scene = simtest::JigsawSceneFor(region);
  auto pz = sim::CutJigsaw(scene.tree, scene.wall, region, sim::JigsawLevels(region));
  if (!pz) {
    s.error = pz.error().message;
    return s;
  }
  s.puzzle = std::make_shared<const sim::JigsawPuzzle>(std::move(pz.value()));
  s.board = sim::JigsawBoard::Create(s.puzzle, 1);
  auto r = app::JigsawRenderer::Create();
  if (!r) {
    s.error = r.error().message;
    return s;
  }
  s.renderer = std::move(r.value());
  s.renderer->SetPuzzle(*s.puzzle);
  s.camera = app::FrameBoard(*s.board);
  return s;
}

void BM_JigsawFrame(benchmark::State& state) {
  Scene& s = For(static_cast<sim::JigsawRegion>(state.range(0)));
  if (!s.error.empty()) return state.SkipWithError(s.error.c_str());
  std::vector<std::array<float, 3>> colours(s.puzzle->pieces.size(), {0.8f, 0.4f, 0.4f});
  for (auto _ : state) {
    s.camera.azimuth_deg += 0.5;  // a turning view: nothing cached between frames
    s.renderer->Render(*s.board, s.camera, colours, 1160, 780);
    app::gl::Finish();
  }
  state.counters["pieces"] = double(s.puzzle->pieces.size());
  state.counters["triangles"] = s.renderer->triangles();
}
BENCHMARK(BM_JigsawFrame)->ArgName("region")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_JigsawCut(benchmark::State& state) {
  const auto region = static_cast<sim::JigsawRegion>(state.range(0));
  const auto& scene = simtest::JigsawSceneFor(region);
  size_t pieces = 0;
  for (auto _ : state) {
    auto pz = sim::CutJigsaw(scene.tree, scene.wall, region, sim::JigsawLevels(region));
    if (!pz) return state.SkipWithError(pz.error().message.c_str());
    pieces = pz->pieces.size();
  }
  state.counters["pieces"] = double(pieces);
  state.counters["wall_triangles"] = double(scene.wall.triangles.size());
}
BENCHMARK(BM_JigsawCut)->ArgName("region")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
