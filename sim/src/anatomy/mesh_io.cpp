// Mesh inspection and STL/OBJ input and output.
//
// Files hold millimetres, TriMesh holds metres: x1e-3 on reading, x1e3 on writing. Every refusal
// is an Error whose message names the file, the place in it (line or byte count) and the reason,
// so a content author can fix the file without a debugger.
//
// STL detection does not trust the first five bytes: many binary exporters start their 80-byte
// header with "solid". A file is binary when its size is exactly 84 + 50 * n for the triangle
// count n in its header; otherwise it is ASCII when it starts with "solid"; otherwise it is a
// truncated (or padded) binary STL or not an STL at all, and the message says which.
//
// [SECTION] inspection
// [SECTION] writing
// [SECTION] STL reading
// [SECTION] OBJ reading
// [SECTION] VTK reading

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "anatomy/vtk_io.h"
#include "sim/mesh.h"

namespace sim {
namespace {

static_assert(std::endian::native == std::endian::little, "STL I/O assumes a little-endian host");

constexpr Real kFileToMetre = 1e-3;  // files are in mm
constexpr Real kMetreToFile = 1e3;

Error IoError(const std::string& path, const std::string& what) {
  return MakeError(ErrorCode::Io, path + ": " + what + " (" + std::strerror(errno) + ")");
}

Error ParseError(const std::string& where, const std::string& what) {
  return MakeError(ErrorCode::Parse, where + ": " + what);
}

// whole file into memory; distinguishes a missing file (NotFound) from a failed read (Io)
Result<std::string> ReadWholeFile(const std::string& path) {
  errno = 0;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    if (errno == ENOENT) return MakeError(ErrorCode::NotFound, path + ": no such file");
    return IoError(path, "cannot open for reading");
  }
  std::string data;
  char buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) data.append(buf, n);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) return IoError(path, "read failed");
  return data;
}

struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int i) {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  }
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

// [SECTION] inspection ---------------------------------------------------------------------------

MeshReport InspectMesh(const TriMesh& mesh) {
  MeshReport r;
  const int nv = static_cast<int>(mesh.vertices.size());
  const int nt = static_cast<int>(mesh.triangles.size());
  r.vertices = nv;
  r.triangles = nt;

  // directed half-edges keyed by their sorted vertex pair; dir tells the traversal sense
  struct HalfEdge {
    uint64_t key;
    int tri;
    bool forward;  // traversed from the smaller vertex index to the larger
  };
  std::vector<HalfEdge> half;
  half.reserve(static_cast<size_t>(nt) * 3);
  std::vector<char> used(nv, 0);

  // reference point near the mesh keeps the volume sum free of cancellation far from the origin
  Vec3 ref{};
  if (nv > 0) ref = mesh.vertices[0];

  Real vol6 = 0, area2 = 0;
  for (int t = 0; t < nt; ++t) {
    const auto& tri = mesh.triangles[t];
    bool in_range = true;
    for (int k = 0; k < 3; ++k) in_range = in_range && tri[k] >= 0 && tri[k] < nv;
    if (!in_range) {
      ++r.degenerate_triangles;  // an index out of range cannot form a face
      continue;
    }
    const Vec3 a = mesh.vertices[tri[0]] - ref;
    const Vec3 b = mesh.vertices[tri[1]] - ref;
    const Vec3 c = mesh.vertices[tri[2]] - ref;
    const Vec3 n = Cross(b - a, c - a);
    const Real twice_area = Length(n);
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0] || !(twice_area > 0)) {
      ++r.degenerate_triangles;
    }
    // divergence theorem: V = 1/6 sum a . (b x c)
    vol6 += Dot(a, Cross(b, c));
    area2 += twice_area;
    for (int k = 0; k < 3; ++k) {
      used[tri[k]] = 1;
      const int u = tri[k], v = tri[(k + 1) % 3];
      if (u == v) continue;  // a repeated vertex is not an edge
      const uint32_t lo = static_cast<uint32_t>(std::min(u, v));
      const uint32_t hi = static_cast<uint32_t>(std::max(u, v));
      half.push_back({(static_cast<uint64_t>(lo) << 32) | hi, t, u < v});
    }
  }
  r.volume = vol6 / 6.0;
  r.area = area2 / 2.0;

  // group half-edges by undirected edge
  std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
    if (x.key != y.key) return x.key < y.key;
    return x.tri < y.tri;
  });
  DisjointSets sets(nt);
  for (size_t i = 0; i < half.size();) {
    size_t j = i + 1;
    while (j < half.size() && half[j].key == half[i].key) ++j;
    const size_t n = j - i;
    ++r.edges;
    if (n == 1) ++r.boundary_edges;
    if (n > 2) ++r.nonmanifold_edges;
    if (n == 2 && half[i].forward == half[i + 1].forward) ++r.misoriented_edges;
    for (size_t k = i + 1; k < j; ++k) sets.Union(half[i].tri, half[k].tri);
    i = j;
  }

  // components: triangles joined through shared edges (ignoring faces with bad indices)
  for (int t = 0; t < nt; ++t) {
    const auto& tri = mesh.triangles[t];
    bool in_range = true;
    for (int k = 0; k < 3; ++k) in_range = in_range && tri[k] >= 0 && tri[k] < nv;
    if (in_range && sets.Find(t) == t) ++r.components;
  }
  // Euler characteristic over the vertices that faces use (stray points would skew it)
  const int used_vertices = static_cast<int>(std::count(used.begin(), used.end(), 1));
  r.euler = used_vertices - r.edges + nt;
  return r;
}

// [SECTION] writing ------------------------------------------------------------------------------

// the whole file in one write, with the OS's reason on failure
static Status WriteBytes(const std::string& out, const std::string& path) {
  errno = 0;
  std::FILE* fp = std::fopen(path.c_str(), "wb");
  if (!fp) return IoError(path, "cannot open for writing");
  const bool ok = std::fwrite(out.data(), 1, out.size(), fp) == out.size();
  const bool closed = std::fclose(fp) == 0;
  if (!ok || !closed) return IoError(path, "write failed");
  return Ok{};
}

Status WriteStl(const TriMesh& mesh, const std::string& path) {
  const int nv = static_cast<int>(mesh.vertices.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int i = mesh.triangles[t][k];
      if (i < 0 || i >= nv) {
        return MakeError(ErrorCode::InvalidArgument,
                         path + ": triangle " + std::to_string(t) + " refers to vertex " +
                             std::to_string(i) + " but the mesh has " + std::to_string(nv));
      }
    }
  }
  std::string out;
  out.reserve(84 + 50 * mesh.triangles.size());
  // the header must not start with "solid", or readers that sniff it would take it for ASCII
  char header[80] = {};
  std::snprintf(header, sizeof header, "IR Trainer binary STL, unit mm");
  out.append(header, 80);
  const uint32_t count = static_cast<uint32_t>(mesh.triangles.size());
  out.append(reinterpret_cast<const char*>(&count), 4);
  for (const auto& tri : mesh.triangles) {
    const Vec3 a = mesh.vertices[tri[0]] * kMetreToFile;
    const Vec3 b = mesh.vertices[tri[1]] * kMetreToFile;
    const Vec3 c = mesh.vertices[tri[2]] * kMetreToFile;
    const Vec3 n = Normalized(Cross(b - a, c - a));
    float f[12] = {float(n.x), float(n.y), float(n.z), float(a.x), float(a.y), float(a.z),
                   float(b.x), float(b.y), float(b.z), float(c.x), float(c.y), float(c.z)};
    out.append(reinterpret_cast<const char*>(f), sizeof f);
    const uint16_t attr = 0;
    out.append(reinterpret_cast<const char*>(&attr), 2);
  }
  return WriteBytes(out, path);
}

Status WriteObj(const TriMesh& mesh, const std::string& path) {
  const int nv = static_cast<int>(mesh.vertices.size());
  std::string out = "# IR Trainer wall mesh, unit mm\n";
  out += "# " + std::to_string(nv) + " vertices, " + std::to_string(mesh.triangles.size()) +
         " triangles\n";
  char line[128];
  for (const Vec3& v : mesh.vertices) {
    const Vec3 m = v * kMetreToFile;
    std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", m.x, m.y, m.z);
    out += line;
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] < 0 || tri[k] >= nv) {
        return MakeError(ErrorCode::InvalidArgument,
                         path + ": triangle " + std::to_string(t) + " refers to vertex " +
                             std::to_string(tri[k]) + " but the mesh has " + std::to_string(nv));
      }
    }
    std::snprintf(line, sizeof line, "f %d %d %d\n", tri[0] + 1, tri[1] + 1, tri[2] + 1);
    out += line;
  }
  return WriteBytes(out, path);
}

// [SECTION] STL reading --------------------------------------------------------------------------

namespace {

// exact-position vertex welding for STL's unindexed triangles
class Welder {
 public:
  explicit Welder(TriMesh& mesh) : mesh_(mesh) {}
  int Add(double x, double y, double z) {
    // -0.0 and 0.0 are the same position
    if (x == 0) x = 0;
    if (y == 0) y = 0;
    if (z == 0) z = 0;
    const Key k{std::bit_cast<uint64_t>(x), std::bit_cast<uint64_t>(y), std::bit_cast<uint64_t>(z)};
    auto [it, inserted] = map_.try_emplace(k, static_cast<int>(mesh_.vertices.size()));
    if (inserted) mesh_.vertices.push_back(Vec3{x, y, z} * kFileToMetre);
    return it->second;
  }

 private:
  struct Key {
    uint64_t x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
      h ^= (h >> 29) ^ (k.y * 0xBF58476D1CE4E5B9ull);
      h ^= (h >> 31) ^ (k.z * 0x94D049BB133111EBull);
      return static_cast<size_t>(h ^ (h >> 32));
    }
  };
  TriMesh& mesh_;
  std::unordered_map<Key, int, KeyHash> map_;
};

Result<TriMesh> ParseBinaryStl(const std::string& data, const std::string& path, uint32_t n) {
  TriMesh mesh;
  mesh.triangles.reserve(n);
  Welder weld(mesh);
  const char* p = data.data() + 84;
  for (uint32_t t = 0; t < n; ++t, p += 50) {
    float f[12];
    std::memcpy(f, p, sizeof f);
    std::array<int, 3> tri;
    for (int k = 0; k < 3; ++k) {
      const float* v = f + 3 + 3 * k;
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
        return ParseError(path, "triangle " + std::to_string(t) + " (byte " +
                                    std::to_string(84 + 50 * static_cast<uint64_t>(t)) +
                                    ") has a non-finite vertex coordinate");
      }
      tri[k] = weld.Add(v[0], v[1], v[2]);
    }
    mesh.triangles.push_back(tri);
  }
  return mesh;
}

// a tokenizer over ASCII STL text that knows the line of each token
class StlTokens {
 public:
  explicit StlTokens(const std::string& text) : s_(text) {}
  // next whitespace-separated token; empty at the end
  std::string_view Next() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) {
      if (s_[i_] == '\n') ++line_;
      ++i_;
    }
    const size_t b = i_;
    while (i_ < s_.size() && !std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
    return std::string_view(s_).substr(b, i_ - b);
  }
  void SkipLine() {
    while (i_ < s_.size() && s_[i_] != '\n') ++i_;
  }
  int line() const { return line_; }

 private:
  const std::string& s_;
  size_t i_ = 0;
  int line_ = 1;
};

bool EqualsNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

bool ParseReal(std::string_view tok, double* out) {
  if (tok.empty() || tok.size() > 64) return false;
  char buf[72];
  std::memcpy(buf, tok.data(), tok.size());
  buf[tok.size()] = 0;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(buf, &end);
  if (end != buf + tok.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

Result<TriMesh> ParseAsciiStl(const std::string& text, const std::string& path) {
  TriMesh mesh;
  Welder weld(mesh);
  StlTokens tok(text);
  auto where = [&] { return path + ":" + std::to_string(tok.line()); };
  auto expect = [&](std::string_view word) -> bool { return EqualsNoCase(tok.Next(), word); };
  int solids = 0;
  for (;;) {
    std::string_view w = tok.Next();
    if (w.empty()) break;
    if (!EqualsNoCase(w, "solid")) {
      return ParseError(where(), "expected 'solid', got '" + std::string(w) + "'");
    }
    ++solids;
    tok.SkipLine();  // the solid's name, possibly with spaces
    for (;;) {
      w = tok.Next();
      if (w.empty()) return ParseError(where(), "file ends inside a solid (missing 'endsolid')");
      if (EqualsNoCase(w, "endsolid")) {
        tok.SkipLine();
        break;
      }
      if (!EqualsNoCase(w, "facet")) {
        return ParseError(where(), "expected 'facet' or 'endsolid', got '" + std::string(w) + "'");
      }
      if (!expect("normal")) return ParseError(where(), "expected 'normal' after 'facet'");
      double n[3];
      for (double& c : n) {
        if (!ParseReal(tok.Next(), &c)) return ParseError(where(), "bad facet normal component");
      }
      if (!expect("outer") || !expect("loop")) return ParseError(where(), "expected 'outer loop'");
      std::array<int, 3> tri;
      int count = 0;
      for (;;) {
        w = tok.Next();
        if (EqualsNoCase(w, "endloop")) break;
        if (!EqualsNoCase(w, "vertex")) {
          return ParseError(where(), "expected 'vertex' or 'endloop', got '" + std::string(w) + "'");
        }
        double v[3];
        for (double& c : v) {
          if (!ParseReal(tok.Next(), &c)) return ParseError(where(), "bad vertex coordinate");
        }
        if (count < 3) tri[count] = weld.Add(v[0], v[1], v[2]);
        ++count;
      }
      if (count != 3) {
        return ParseError(where(), "facet has " + std::to_string(count) +
                                       " vertices; an STL facet is a triangle");
      }
      if (!expect("endfacet")) return ParseError(where(), "expected 'endfacet'");
      mesh.triangles.push_back(tri);
    }
  }
  if (solids == 0) return ParseError(path, "not an STL file (empty)");
  return mesh;
}

}  // namespace

// A wall meshed finer than this is refused before its triangles are read: the lumen query and the
// renderer are built for walls of 10^4..10^6 triangles, and 5 million already take 250 MB.
constexpr uint64_t kMaxStlTriangles = 5'000'000;

// The binary header's triangle count against the limit, from the first 84 bytes only.
static Status CheckStlSize(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Ok{};  // ReadWholeFile says why
  unsigned char head[84];
  const size_t got = std::fread(head, 1, sizeof head, f);
  std::fseek(f, 0, SEEK_END);
  const long size = std::ftell(f);
  std::fclose(f);
  if (got != sizeof head || size < 0) return Ok{};
  uint32_t n;
  std::memcpy(&n, head + 80, 4);
  if (static_cast<uint64_t>(size) == 84 + 50 * static_cast<uint64_t>(n) && n > kMaxStlTriangles)
    return ParseError(path, "binary STL header declares " + std::to_string(n) + " triangles (" +
                                std::to_string((84 + 50 * static_cast<uint64_t>(n)) >> 20) + " MiB); a wall may have at most " +
                                std::to_string(kMaxStlTriangles) +
                                ": decimate it first (Slicer: Surface Toolbox, Decimate; VMTK: vmtksurfacedecimation)");
  return Ok{};
}

Result<TriMesh> ReadStl(const std::string& path) {
  if (auto s = CheckStlSize(path); !s) return s.error();
  auto data = ReadWholeFile(path);
  if (!data) return data.error();
  const std::string& d = *data;

  // binary when the size matches the triangle count exactly, whatever the header says
  if (d.size() >= 84) {
    uint32_t n;
    std::memcpy(&n, d.data() + 80, 4);
    const uint64_t expected = 84 + 50 * static_cast<uint64_t>(n);
    if (expected == d.size()) return ParseBinaryStl(d, path, n);
  }
  // ASCII starts with "solid" (after optional whitespace) and is text
  size_t i = 0;
  while (i < d.size() && std::isspace(static_cast<unsigned char>(d[i]))) ++i;
  const bool says_solid = d.size() - i >= 5 && EqualsNoCase(std::string_view(d).substr(i, 5), "solid");
  const bool textual = std::none_of(d.begin(), d.begin() + std::min<size_t>(d.size(), 4096),
                                    [](char c) { return c == 0; });
  if (says_solid && textual) return ParseAsciiStl(d, path);

  if (d.size() >= 84) {
    uint32_t n;
    std::memcpy(&n, d.data() + 80, 4);
    const uint64_t expected = 84 + 50 * static_cast<uint64_t>(n);
    if (d.size() < expected) {
      return ParseError(path, "truncated binary STL (expected " + std::to_string(expected) +
                                  " bytes for " + std::to_string(n) + " triangles, got " +
                                  std::to_string(d.size()) + ")");
    }
    return ParseError(path, "not an STL file (binary header declares " + std::to_string(n) +
                                " triangles = " + std::to_string(expected) + " bytes, file has " +
                                std::to_string(d.size()) + ")");
  }
  return ParseError(path, "not an STL file");
}

// [SECTION] OBJ reading --------------------------------------------------------------------------

Result<TriMesh> ReadObj(const std::string& path) {
  auto data = ReadWholeFile(path);
  if (!data) return data.error();
  const std::string& d = *data;
  TriMesh mesh;
  std::vector<int> poly;
  int line_no = 0;
  size_t pos = 0;
  std::string line;
  while (pos < d.size()) {
    // one logical line (a trailing backslash continues it)
    line.clear();
    ++line_no;
    const int first_line = line_no;
    for (;;) {
      size_t e = d.find('\n', pos);
      if (e == std::string::npos) e = d.size();
      std::string_view part = std::string_view(d).substr(pos, e - pos);
      pos = e + 1;
      if (!part.empty() && part.back() == '\r') part.remove_suffix(1);
      if (!part.empty() && part.back() == '\\' && pos < d.size()) {
        line.append(part.substr(0, part.size() - 1));
        line += ' ';
        ++line_no;
        continue;
      }
      line.append(part);
      break;
    }
    const std::string where = path + ":" + std::to_string(first_line);
    if (line.find('\0') != std::string::npos) return ParseError(path, "not an OBJ file (binary data)");
    std::istringstream in(line);
    std::string kw;
    if (!(in >> kw) || kw[0] == '#') continue;
    if (kw == "v") {
      double c[3];
      std::string tokc;
      for (double& x : c) {
        if (!(in >> tokc) || !ParseReal(tokc, &x)) {
          return ParseError(where, "vertex needs three finite coordinates");
        }
      }
      mesh.vertices.push_back(Vec3{c[0], c[1], c[2]} * kFileToMetre);
    } else if (kw == "f") {
      poly.clear();
      std::string ref;
      const int defined = static_cast<int>(mesh.vertices.size());
      while (in >> ref) {
        // "i", "i/t", "i//n", "i/t/n": the vertex index is before the first slash
        const std::string idx_text = ref.substr(0, ref.find('/'));
        char* end = nullptr;
        errno = 0;
        const long idx = std::strtol(idx_text.c_str(), &end, 10);
        if (idx_text.empty() || *end != 0 || errno == ERANGE) {
          return ParseError(where, "bad face vertex reference '" + ref + "'");
        }
        if (idx == 0) return ParseError(where, "face refers to vertex 0; OBJ indices start at 1");
        const long resolved = idx > 0 ? idx - 1 : defined + idx;  // negative: relative to the end
        if (resolved < 0 || resolved >= defined) {
          return MakeError(ErrorCode::Invalid, where + ": face refers to vertex " +
                                                   std::to_string(idx) + " but only " +
                                                   std::to_string(defined) + " are defined");
        }
        poly.push_back(static_cast<int>(resolved));
      }
      if (poly.size() < 3) {
        return ParseError(where, "face has " + std::to_string(poly.size()) +
                                     " vertices; a face needs at least 3");
      }
      // fan the polygon around its first vertex
      for (size_t k = 1; k + 1 < poly.size(); ++k) mesh.triangles.push_back({poly[0], poly[k], poly[k + 1]});
    }
    // vn, vt, o, g, s, usemtl, mtllib, l, p: not part of the wall geometry
  }
  return mesh;
}

// [SECTION] VTK reading --------------------------------------------------------------------------

// A wall from VTK PolyData (.vtp or legacy .vtk): its polygons fanned into triangles (strips
// already split by the reader), unit mm like the other formats.
static Result<TriMesh> ReadVtkWall(const std::string& path, bool xml) {
  auto pd = xml ? vtk::ReadVtp(path) : vtk::ReadLegacyVtk(path);
  if (!pd) return pd.error();
  if (pd->polys.empty()) {
    if (!pd->lines.empty())
      return MakeError(ErrorCode::Invalid, path + ": has no polygons but " + std::to_string(pd->lines.size()) +
                                               " line cells: it is a centreline; give it as --centerlines and the lumen surface as --wall");
    return MakeError(ErrorCode::Invalid, path + ": has no polygons: it holds no surface");
  }
  TriMesh mesh;
  mesh.vertices.reserve(pd->points.size());
  for (const Vec3& p : pd->points) mesh.vertices.push_back(p * kFileToMetre);
  for (size_t k = 0; k < pd->polys.size(); ++k) {
    const auto& poly = pd->polys[k];
    if (poly.size() < 3)
      return MakeError(ErrorCode::Invalid, path + ": polygon " + std::to_string(k) + " has " + std::to_string(poly.size()) +
                                               " points; a face needs at least 3");
    for (size_t i = 1; i + 1 < poly.size(); ++i)
      mesh.triangles.push_back({static_cast<int>(poly[0]), static_cast<int>(poly[i]), static_cast<int>(poly[i + 1])});
  }
  return mesh;
}

Result<TriMesh> ReadMesh(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  const size_t slash = path.find_last_of("/\\");
  std::string ext;
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) {
    ext = path.substr(dot + 1);
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  if (ext != "stl" && ext != "obj" && ext != "vtp" && ext != "vtk")
    return MakeError(ErrorCode::InvalidArgument, path + ": unknown mesh format '" + ext + "' (expected .stl, .obj, .vtp or .vtk)");
  auto mesh = ext == "stl" ? ReadStl(path) : ext == "obj" ? ReadObj(path) : ReadVtkWall(path, ext == "vtp");
  if (!mesh) return mesh;
  // no triangle with area: no surface at all (a later check would read its zero volume as faces
  // pointing inward)
  const TriMesh& m = mesh.value();
  bool any_area = false;
  for (size_t t = 0; t < m.triangles.size() && !any_area; ++t) {
    const auto& tri = m.triangles[t];
    any_area = LengthSq(Cross(m.vertices[tri[1]] - m.vertices[tri[0]], m.vertices[tri[2]] - m.vertices[tri[0]])) > 0;
  }
  if (!any_area && !m.triangles.empty()) {
    auto mm = [&](int v) {
      const Vec3 p = m.vertices[v] * kMetreToFile;
      char buf[96];
      std::snprintf(buf, sizeof buf, "(%.6g, %.6g, %.6g)", p.x, p.y, p.z);
      return std::string(buf);
    };
    const auto& t0 = m.triangles[0];
    return MakeError(ErrorCode::Invalid, path + ": every one of its " + std::to_string(m.triangles.size()) +
                                             " triangles has zero area (collinear or repeated corners), so it has no "
                                             "surface; triangle 1 has corners " + mm(t0[0]) + ", " + mm(t0[1]) + ", " +
                                             mm(t0[2]) + " mm");
  }
  return mesh;
}

}  // namespace sim
