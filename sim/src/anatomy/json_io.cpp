// Anatomy files (JSON). Two forms share one format, "irsim-anatomy/1":
//   explicit: {"name", "segments": [{name, parent, points_mm: [[x, y, z, r], ...], ...}], ...}
//   recipe:   {"name", "generator": {"parts": [...], "arch", "dominance", "willis", "seed", ...}}
// plus optional "lesions" and "presets" in both. Every error names the file, the JSON path and
// the reason. nlohmann::json's exceptions are caught here; nothing escapes sim.
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sim/anatomy.h"
#include "sim/generators.h"
#include "text_file.h"

namespace sim {

using nlohmann::json;
using ojson = nlohmann::ordered_json;  // writing keeps the authored key order

namespace {

constexpr const char* kFormat = "irsim-anatomy/1";

// Reads typed fields of a JSON object, remembering the first error with its path.
struct Reader {
  std::string where;
  std::string error;

  bool Fail(const std::string& path, const std::string& reason) {
    if (error.empty()) error = where + ": " + path + ": " + reason;
    return false;
  }
  const json* Field(const json& obj, const char* key, const std::string& path, bool required) {
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) Fail(path + "." + key, "missing field");
      return nullptr;
    }
    return &*it;
  }
  bool String(const json& obj, const char* key, const std::string& path, std::string& out, bool required) {
    const json* v = Field(obj, key, path, required);
    if (!v) return error.empty();
    if (!v->is_string()) return Fail(path + "." + key, "must be a string");
    out = v->get<std::string>();
    return true;
  }
  bool Number(const json& obj, const char* key, const std::string& path, Real& out, bool required) {
    const json* v = Field(obj, key, path, required);
    if (!v) return error.empty();
    if (!v->is_number()) return Fail(path + "." + key, "must be a number");
    out = v->get<Real>();
    return true;
  }
  bool Object(const json& v, const std::string& path) {
    return v.is_object() ? true : Fail(path, "must be an object");
  }
  bool Array(const json* v, const std::string& path) {
    return v && v->is_array() ? true : Fail(path, "must be an array");
  }
};

const char* KindName(LesionKind k) {
  switch (k) {
    case LesionKind::Stenosis: return "stenosis";
    case LesionKind::Occlusion: return "occlusion";
    case LesionKind::Aneurysm: return "aneurysm";
  }
  return "stenosis";
}

bool ReadLesion(Reader& r, const json& j, const std::string& path, LesionDesc& l) {
  if (!r.Object(j, path)) return false;
  // fields a kind does not use are zero, so a lesion reads back equal to what was written
  l = LesionDesc{};
  l.length_mm = 0;
  l.percent_diameter = 0;
  std::string kind;
  if (!r.String(j, "id", path, l.id, true) || !r.String(j, "kind", path, kind, true) ||
      !r.String(j, "segment", path, l.segment, true) || !r.Number(j, "position", path, l.position, true))
    return false;
  if (kind == "stenosis") {
    l.kind = LesionKind::Stenosis;
    return r.Number(j, "length_mm", path, l.length_mm, true) &&
           r.Number(j, "percent_diameter", path, l.percent_diameter, true) &&
           r.Number(j, "eccentricity", path, l.eccentricity, false) && r.Number(j, "angle_deg", path, l.angle_deg, false);
  }
  if (kind == "occlusion") {
    l.kind = LesionKind::Occlusion;
    l.percent_diameter = 100;
    return r.Number(j, "length_mm", path, l.length_mm, true);
  }
  if (kind == "aneurysm") {
    l.kind = LesionKind::Aneurysm;
    return r.Number(j, "neck_mm", path, l.neck_mm, true) && r.Number(j, "dome_mm", path, l.dome_mm, true) &&
           r.Number(j, "angle_deg", path, l.angle_deg, false);
  }
  return r.Fail(path + ".kind", "unknown lesion kind '" + kind + "' (known: stenosis, occlusion, aneurysm)");
}

bool ReadLesions(Reader& r, const json& parent, const std::string& path, std::vector<LesionDesc>& out) {
  auto it = parent.find("lesions");
  if (it == parent.end()) return true;
  const std::string p = path.empty() ? "lesions" : path + ".lesions";
  if (!r.Array(&*it, p)) return false;
  for (size_t i = 0; i < it->size(); ++i) {
    LesionDesc l;
    if (!ReadLesion(r, (*it)[i], p + "[" + std::to_string(i) + "]", l)) return false;
    out.push_back(l);
  }
  return true;
}

bool ReadSegment(Reader& r, const json& j, const std::string& path, SegmentDesc& s) {
  if (!r.Object(j, path)) return false;
  if (!r.String(j, "name", path, s.name, true) || !r.String(j, "parent", path, s.parent, true) ||
      !r.String(j, "joins", path, s.joins, false) || !r.String(j, "region", path, s.region, false) ||
      !r.Number(j, "rupture_force_N", path, s.rupture_force_N, false) ||
      !r.Number(j, "warning_force_N", path, s.warning_force_N, false) ||
      !r.Number(j, "flow_share", path, s.flow_share, false) ||
      !r.Number(j, "mean_velocity_m_s", path, s.mean_velocity_m_s, false))
    return false;
  const json* pts = r.Field(j, "points_mm", path, true);
  if (!pts) return false;
  if (!r.Array(pts, path + ".points_mm")) return false;
  for (size_t k = 0; k < pts->size(); ++k) {
    const json& p = (*pts)[k];
    const std::string pk = path + ".points_mm[" + std::to_string(k) + "]";
    if (!p.is_array() || p.size() != 4) return r.Fail(pk, "must be [x, y, z, radius] in mm");
    for (int c = 0; c < 4; ++c)
      if (!p[c].is_number()) return r.Fail(pk + "[" + std::to_string(c) + "]", "must be a number");
    s.points.push_back({{p[0].get<Real>(), p[1].get<Real>(), p[2].get<Real>()}, p[3].get<Real>()});
  }
  return true;
}

bool ReadGenerator(Reader& r, const json& g, VesselTreeDesc& tree) {
  const std::string path = "generator";
  if (!r.Object(g, path)) return false;
  const json* parts_json = r.Field(g, "parts", path, true);
  if (!parts_json || !r.Array(parts_json, path + ".parts")) return false;
  std::vector<std::string> parts;
  for (size_t i = 0; i < parts_json->size(); ++i) {
    if (!(*parts_json)[i].is_string()) return r.Fail(path + ".parts[" + std::to_string(i) + "]", "must be a string");
    parts.push_back((*parts_json)[i].get<std::string>());
  }
  GeneratorParams params;
  std::string arch = ToString(params.arch), dominance = ToString(params.dominance), willis = ToString(params.willis);
  Real seed = 1;
  if (!r.String(g, "arch", path, arch, false) || !r.String(g, "dominance", path, dominance, false) ||
      !r.String(g, "willis", path, willis, false) || !r.Number(g, "seed", path, seed, false) ||
      !r.Number(g, "variability", path, params.variability, false) ||
      !r.Number(g, "point_spacing_mm", path, params.point_spacing_mm, false))
    return false;
  if (!(seed >= 0) || seed != static_cast<Real>(static_cast<uint64_t>(seed)))
    return r.Fail(path + ".seed", "must be a non-negative whole number");
  params.seed = static_cast<uint64_t>(seed);
  if (!(params.variability >= 0 && params.variability <= 1)) return r.Fail(path + ".variability", "must be in [0, 1]");
  if (!(params.point_spacing_mm > 0.05 && params.point_spacing_mm <= 10))
    return r.Fail(path + ".point_spacing_mm", "must be in (0.05, 10] mm");
  auto a = ParseArchType(arch);
  if (!a) return r.Fail(path + ".arch", a.error().message);
  auto d = ParseDominance(dominance);
  if (!d) return r.Fail(path + ".dominance", d.error().message);
  auto w = ParseWillisVariant(willis);
  if (!w) return r.Fail(path + ".willis", w.error().message);
  params.arch = a.value();
  params.dominance = d.value();
  params.willis = w.value();
  auto generated = GenerateTree(parts, params);
  if (!generated) return r.Fail(path + ".parts", generated.error().message);
  tree.segments = std::move(generated.value().segments);
  if (tree.assumptions.empty()) tree.assumptions = generated.value().assumptions;
  return true;
}

ojson LesionJson(const LesionDesc& l) {
  ojson j = {{"id", l.id}, {"kind", KindName(l.kind)}, {"segment", l.segment}, {"position", l.position}};
  switch (l.kind) {
    case LesionKind::Stenosis:
      j["length_mm"] = l.length_mm;
      j["percent_diameter"] = l.percent_diameter;
      j["eccentricity"] = l.eccentricity;
      j["angle_deg"] = l.angle_deg;
      break;
    case LesionKind::Occlusion:
      j["length_mm"] = l.length_mm;
      break;
    case LesionKind::Aneurysm:
      j["neck_mm"] = l.neck_mm;
      j["dome_mm"] = l.dome_mm;
      j["angle_deg"] = l.angle_deg;
      break;
  }
  return j;
}


// dump(1) puts every number of a point on its own line; put arrays of plain numbers on one line
// ("[x, y, z, r]") so a tree file reads one point a line.
std::string CompactNumberArrays(const std::string& in) {
  std::string out;
  out.reserve(in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    if (in[i] == '[') {
      const size_t close = in.find(']', i);
      bool numbers = close != std::string::npos;
      for (size_t k = i + 1; numbers && k < close; ++k) {
        const char c = in[k];
        numbers = (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E' || c == ',' ||
                  c == ' ' || c == '\n';
      }
      if (numbers && close > i + 1) {
        out += '[';
        bool space = false;
        for (size_t k = i + 1; k < close; ++k) {
          const char c = in[k];
          if (c == ' ' || c == '\n') { space = true; continue; }
          if (space && out.back() == ',') out += ' ';
          space = false;
          out += c;
        }
        out += ']';
        i = close;
        continue;
      }
    }
    out += in[i];
  }
  return out;
}

}  // namespace

Result<VesselTreeDesc> ParseAnatomyJson(const std::string& text, const std::string& where) {
  auto parsed = ParseJsonText(text, where);
  if (!parsed) return parsed.error();
  const json& root = parsed.value();
  Reader r{where, {}};
  VesselTreeDesc tree;
  if (!root.is_object()) return MakeError(ErrorCode::Invalid, where + ": the top level must be a JSON object");
  std::string format;
  if (!r.String(root, "format", "$", format, false)) return MakeError(ErrorCode::Invalid, r.error);
  if (!format.empty() && format != kFormat)
    return MakeError(ErrorCode::Invalid, where + ": format: '" + format + "' is not " + kFormat);
  if (!r.String(root, "name", "$", tree.name, true) || !r.String(root, "description", "$", tree.description, false) ||
      !r.String(root, "assumptions", "$", tree.assumptions, false))
    return MakeError(ErrorCode::Invalid, r.error);
  const bool has_gen = root.contains("generator"), has_seg = root.contains("segments");
  if (has_gen && has_seg)
    return MakeError(ErrorCode::Invalid, where + ": $: give either \"generator\" or \"segments\", not both");
  if (!has_gen && !has_seg)
    return MakeError(ErrorCode::Invalid, where + ": $.segments: missing field (or a \"generator\" recipe)");
  if (has_gen) {
    if (!ReadGenerator(r, root["generator"], tree)) return MakeError(ErrorCode::Invalid, r.error);
  } else {
    const json& segs = root["segments"];
    if (!r.Array(&segs, "segments")) return MakeError(ErrorCode::Invalid, r.error);
    for (size_t i = 0; i < segs.size(); ++i) {
      SegmentDesc s;
      if (!ReadSegment(r, segs[i], "segments[" + std::to_string(i) + "]", s)) return MakeError(ErrorCode::Invalid, r.error);
      tree.segments.push_back(std::move(s));
    }
  }
  if (!ReadLesions(r, root, "", tree.lesions)) return MakeError(ErrorCode::Invalid, r.error);
  if (auto it = root.find("presets"); it != root.end()) {
    if (!r.Array(&*it, "presets")) return MakeError(ErrorCode::Invalid, r.error);
    for (size_t i = 0; i < it->size(); ++i) {
      const std::string p = "presets[" + std::to_string(i) + "]";
      LesionPreset preset;
      if (!r.Object((*it)[i], p) || !r.String((*it)[i], "name", p, preset.name, true) ||
          !r.String((*it)[i], "description", p, preset.description, false) ||
          !ReadLesions(r, (*it)[i], p, preset.lesions))
        return MakeError(ErrorCode::Invalid, r.error);
      tree.presets.push_back(std::move(preset));
    }
  }
  if (auto s = ValidateTree(tree, where); !s) return s.error();
  return tree;
}

Result<VesselTreeDesc> LoadAnatomyFile(const std::string& path) {
  auto text = ReadTextFile(path);
  if (!text) return text.error();
  return ParseAnatomyJson(text.value(), path);
}

std::string AnatomyToJson(const VesselTreeDesc& tree) {
  ojson root = {{"format", kFormat}, {"name", tree.name}, {"description", tree.description},
               {"assumptions", tree.assumptions}};
  ojson segs = ojson::array();
  for (const SegmentDesc& s : tree.segments) {
    ojson pts = ojson::array();
    for (const CenterlinePoint& c : s.points) pts.push_back({c.p_mm.x, c.p_mm.y, c.p_mm.z, c.radius_mm});
    segs.push_back({{"name", s.name}, {"parent", s.parent}, {"joins", s.joins}, {"region", s.region},
                    {"rupture_force_N", s.rupture_force_N}, {"warning_force_N", s.warning_force_N},
                    {"flow_share", s.flow_share}, {"mean_velocity_m_s", s.mean_velocity_m_s}, {"points_mm", pts}});
  }
  root["segments"] = segs;
  ojson lesions = ojson::array();
  for (const LesionDesc& l : tree.lesions) lesions.push_back(LesionJson(l));
  root["lesions"] = lesions;
  ojson presets = ojson::array();
  for (const LesionPreset& p : tree.presets) {
    ojson pl = ojson::array();
    for (const LesionDesc& l : p.lesions) pl.push_back(LesionJson(l));
    presets.push_back({{"name", p.name}, {"description", p.description}, {"lesions", pl}});
  }
  root["presets"] = presets;
  return CompactNumberArrays(root.dump(1)) + "\n";
}

Status SaveAnatomyFile(const VesselTreeDesc& tree, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return MakeError(ErrorCode::Io, path + ": cannot write the file");
  out << AnatomyToJson(tree);
  out.close();
  if (!out) return MakeError(ErrorCode::Io, path + ": write failed");
  return Ok{};
}

}  // namespace sim
