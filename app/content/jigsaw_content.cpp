#include "content/jigsaw_content.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

#include <unistd.h>

#include "content/content.h"
#include "sim/anatomy.h"

namespace app {

namespace fs = std::filesystem;

std::string WallCacheDir() {
  if (const char* d = std::getenv("IRSIM_CACHE"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/irsim";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/irsim";
  return (fs::temp_directory_path() / "irsim-cache").string();
}

namespace {

constexpr char kMagic[8] = {'I', 'R', 'W', 'A', 'L', 'L', '0', '1'};

// FNV-1a 64 over the tree's JSON and the resolution: a changed anatomy misses the cache
uint64_t Fnv(const std::string& text) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ULL;
  return h;
}

template <class T>
void Put(std::ofstream& f, const T& v) { f.write(reinterpret_cast<const char*>(&v), sizeof v); }
template <class T>
bool Get(std::ifstream& f, T& v) { return static_cast<bool>(f.read(reinterpret_cast<char*>(&v), sizeof v)); }

bool ReadWall(const std::string& path, sim::TriMesh& m) {
  std::ifstream f(path, std::ios::binary);
  char magic[8];
  if (!f.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0) return false;
  uint64_t nv = 0, nt = 0;
  if (!Get(f, nv) || !Get(f, nt) || nv > (1u << 26) || nt > (1u << 27)) return false;
  m.vertices.resize(nv);
  m.triangles.resize(nt);
  m.triangle_segment.resize(nt);
  if (!f.read(reinterpret_cast<char*>(m.vertices.data()), static_cast<std::streamsize>(nv * sizeof(sim::Vec3))) ||
      !f.read(reinterpret_cast<char*>(m.triangles.data()), static_cast<std::streamsize>(nt * sizeof(m.triangles[0]))) ||
      !f.read(reinterpret_cast<char*>(m.triangle_segment.data()), static_cast<std::streamsize>(nt * sizeof(int))))
    return false;
  for (const auto& t : m.triangles)
    for (int v : t)
      if (v < 0 || static_cast<uint64_t>(v) >= nv) return false;
  char end;
  return !f.read(&end, 1);  // nothing after the labels
}

void WriteWall(const std::string& path, const sim::TriMesh& m) {
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) return;
    f.write(kMagic, 8);
    Put(f, static_cast<uint64_t>(m.vertices.size()));
    Put(f, static_cast<uint64_t>(m.triangles.size()));
    f.write(reinterpret_cast<const char*>(m.vertices.data()), static_cast<std::streamsize>(m.vertices.size() * sizeof(sim::Vec3)));
    f.write(reinterpret_cast<const char*>(m.triangles.data()), static_cast<std::streamsize>(m.triangles.size() * sizeof(m.triangles[0])));
    f.write(reinterpret_cast<const char*>(m.triangle_segment.data()), static_cast<std::streamsize>(m.triangle_segment.size() * sizeof(int)));
    if (!f) {
      f.close();
      fs::remove(tmp, ec);
      return;
    }
  }
  fs::rename(tmp, path, ec);  // whole or not at all: a reader never sees half a file
  if (ec) fs::remove(tmp, ec);
}

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

sim::Result<sim::TriMesh> CachedWallMesh(const std::string& anatomy, double resolution, WallMeshInfo* info) {
  const auto t0 = std::chrono::steady_clock::now();
  auto tree = LoadAnatomyByName(anatomy);
  if (!tree) return tree.error();
  char key[64];
  std::snprintf(key, sizeof key, "%016llx", static_cast<unsigned long long>(Fnv(sim::AnatomyToJson(tree.value()) + "@" + std::to_string(resolution))));
  std::string base = fs::path(anatomy).stem().string();
  for (char& c : base)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') c = '_';
  const std::string path = WallCacheDir() + "/wall-" + base + "-" + key + ".bin";
  WallMeshInfo local;
  WallMeshInfo& out = info ? *info : local;
  out.path = path;
  sim::TriMesh mesh;
  if (ReadWall(path, mesh)) {
    out.from_cache = true;
    out.seconds = Since(t0);
    return mesh;
  }
  auto built = sim::Anatomy::Build(tree.value());
  if (!built) return built.error();
  mesh = built.value()->WallMesh(resolution);
  WriteWall(path, mesh);
  out.from_cache = false;
  out.seconds = Since(t0);
  return mesh;
}

std::string DefaultJigsawAnatomy(sim::JigsawRegion region) {
  return region == sim::JigsawRegion::Coronary ? "pci_standard" : "neuro_type1_arch";
}

sim::Result<std::shared_ptr<const sim::JigsawPuzzle>> LoadJigsawPuzzle(const std::string& anatomy,
                                                                      sim::JigsawRegion region, int level,
                                                                      JigsawLoadInfo* info) {
  // the wall of each anatomy stays in memory for the process once read (one game after another)
  static std::mutex mu;
  static std::map<std::string, std::shared_ptr<const sim::TriMesh>> walls;
  JigsawLoadInfo local;
  JigsawLoadInfo& out = info ? *info : local;
  auto tree = LoadAnatomyByName(anatomy);
  if (!tree) return tree.error();
  std::shared_ptr<const sim::TriMesh> wall;
  {
    std::lock_guard<std::mutex> lock(mu);
    if (auto it = walls.find(anatomy); it != walls.end()) {
      wall = it->second;
      out.wall.from_cache = true;
    } else {
      auto m = CachedWallMesh(anatomy, kJigsawWallResolution, &out.wall);
      if (!m) return m.error();
      wall = walls[anatomy] = std::make_shared<const sim::TriMesh>(std::move(m.value()));
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto pz = sim::CutJigsaw(tree.value(), *wall, region, level);
  out.cut_seconds = Since(t0);
  if (!pz) return sim::MakeError(pz.error().code, anatomy + ": " + pz.error().message);
  return std::shared_ptr<const sim::JigsawPuzzle>(std::make_shared<sim::JigsawPuzzle>(std::move(pz.value())));
}

}  // namespace app
