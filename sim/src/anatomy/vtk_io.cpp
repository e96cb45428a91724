// VTK PolyData readers for the subset anatomy needs (see vtk_io.h), written against the file
// format document ("VTK File Formats", VTK 9 user's guide) and tested on the files VMTK and
// ParaView wrote (../shared/data/real). VTK's own readers (libvtk9-dev) were measured and not
// taken: docs/import.md says why.
//
// Every refusal names the file, the place (line, or byte in binary data) and the reason.
//
// [SECTION] common
// [SECTION] XML: elements
// [SECTION] XML: data arrays
// [SECTION] XML: PolyData
// [SECTION] legacy

#include "anatomy/vtk_io.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sim/json_reader.h"

namespace sim::vtk {
namespace {

// [SECTION] common -------------------------------------------------------------------------------

// most decoded bytes one array may hold: a 20-million-triangle wall's connectivity is 240 MB;
// past this a header is lying (a zlib bomb) or the file is not an anatomy
constexpr uint64_t kMaxArrayBytes = uint64_t{1} << 30;

Error Fail(const std::string& where, const std::string& what) { return MakeError(ErrorCode::Parse, where + ": " + what); }

int LineOf(const std::string& data, size_t offset) {
  offset = std::min(offset, data.size());
  return 1 + static_cast<int>(std::count(data.begin(), data.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
}

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// one scalar type: its size, whether it is a float, whether it is signed
struct Type {
  int size = 0;
  bool floating = false;
  bool is_signed = false;
};

double Decode(const unsigned char* p, const Type& t, bool swap) {
  unsigned char b[8];
  for (int i = 0; i < t.size; ++i) b[i] = swap ? p[t.size - 1 - i] : p[i];
  if (t.floating) {
    if (t.size == 4) {
      float f;
      std::memcpy(&f, b, 4);
      return f;
    }
    double d;
    std::memcpy(&d, b, 8);
    return d;
  }
  uint64_t u = 0;
  std::memcpy(&u, b, static_cast<size_t>(t.size));  // little-endian host (mesh_io.cpp asserts it)
  if (t.is_signed && t.size < 8 && (u >> (8 * t.size - 1)) & 1) u |= ~uint64_t{0} << (8 * t.size);
  return t.is_signed ? static_cast<double>(static_cast<int64_t>(u)) : static_cast<double>(u);
}

void DecodeAll(const std::string& bytes, const Type& t, bool swap, std::vector<double>& out) {
  const size_t n = bytes.size() / static_cast<size_t>(t.size);
  out.resize(n);
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  for (size_t i = 0; i < n; ++i) out[i] = Decode(p + i * static_cast<size_t>(t.size), t, swap);
}

// an ASCII number token; "nan" and "inf" read (the callers refuse non-finite coordinates with the
// point's index), anything else that is not a whole number token is refused
bool ParseNumber(std::string_view tok, double& out) {
  if (tok.empty() || tok.size() > 64) return false;
  char buf[72];
  std::memcpy(buf, tok.data(), tok.size());
  buf[tok.size()] = 0;
  char* end = nullptr;
  out = std::strtod(buf, &end);
  return end == buf + tok.size();
}

int Base64Value(unsigned char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

// Base64 decoded on demand from [pos, end) of a text: a compressed array's header is decoded
// before its size tells how much of the rest to read.
class Base64Stream {
 public:
  Base64Stream(const std::string& text, size_t pos, size_t end) : s_(text), pos_(pos), end_(end) {}
  // appends n bytes to out; false at a bad character (bad_ = its offset) or the end of the text
  bool Read(uint64_t n, std::string& out) {
    while (n > 0) {
      if (have_ == 0 && !Group()) return false;
      const size_t take = static_cast<size_t>(std::min<uint64_t>(n, have_));
      out.append(buf_ + used_, take);
      used_ += take;
      have_ -= take;
      n -= take;
    }
    return true;
  }
  size_t bad() const { return bad_; }
  bool ended() const { return bad_ == std::string::npos; }

 private:
  // decodes the next 4-character group (padding may end any group)
  bool Group() {
    int v[4];
    int k = 0, pad = 0;
    while (k < 4) {
      while (pos_ < end_ && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
      if (pos_ >= end_) {
        bad_ = std::string::npos;  // ran out
        return false;
      }
      const unsigned char c = static_cast<unsigned char>(s_[pos_]);
      if (c == '=' && k >= 2) {
        v[k++] = 0;
        ++pad;
      } else {
        const int x = Base64Value(c);
        if (x < 0 || pad > 0) {
          bad_ = pos_;
          return false;
        }
        v[k++] = x;
      }
      ++pos_;
    }
    const uint32_t w = (uint32_t(v[0]) << 18) | (uint32_t(v[1]) << 12) | (uint32_t(v[2]) << 6) | uint32_t(v[3]);
    buf_[0] = static_cast<char>(w >> 16);
    buf_[1] = static_cast<char>(w >> 8);
    buf_[2] = static_cast<char>(w);
    have_ = static_cast<size_t>(3 - pad);
    used_ = 0;
    return true;
  }
  const std::string& s_;
  size_t pos_, end_;
  char buf_[3] = {};
  size_t have_ = 0, used_ = 0;
  size_t bad_ = std::string::npos;
};

}  // namespace

bool DecodeBase64(const std::string& text, std::string& out, size_t* bad) {
  Base64Stream in(text, 0, text.size());
  out.clear();
  for (;;) {
    std::string chunk;
    if (!in.Read(1, chunk)) {
      if (in.ended()) return true;
      if (bad) *bad = in.bad();
      return false;
    }
    out += chunk;
  }
}

namespace {

// [SECTION] XML: elements ------------------------------------------------------------------------

struct Element {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attrs;
  size_t offset = 0;                   // of its '<'
  size_t text_begin = 0, text_end = 0;  // its content (empty for <x/>)
  std::vector<int> children;
  const std::string* Attr(std::string_view key) const {
    for (const auto& [k, v] : attrs)
      if (k == key) return &v;
    return nullptr;
  }
};

struct XmlDoc {
  std::vector<Element> elements;  // the first is the root
  size_t appended = std::string::npos;      // first byte after AppendedData's '_'
  size_t appended_end = std::string::npos;  // its closing tag
  std::string appended_encoding;
};

std::string Unescape(std::string_view v) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) {
    if (v[i] != '&') {
      out += v[i];
      continue;
    }
    static const std::pair<const char*, char> kEnt[] = {{"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
    bool done = false;
    for (const auto& [e, c] : kEnt)
      if (v.substr(i, std::strlen(e)) == e) {
        out += c;
        i += std::strlen(e) - 1;
        done = true;
        break;
      }
    if (!done) out += '&';
  }
  return out;
}

// The element tree up to AppendedData, whose raw bytes no XML parser may read.
Result<XmlDoc> ParseXml(const std::string& d, const std::string& path) {
  XmlDoc doc;
  std::vector<int> open;
  size_t i = 0;
  auto where = [&](size_t at) { return path + ":" + std::to_string(LineOf(d, at)); };
  while (i < d.size()) {
    const size_t lt = d.find('<', i);
    if (lt == std::string::npos) break;
    if (d.compare(lt, 4, "<!--") == 0) {
      const size_t e = d.find("-->", lt);
      if (e == std::string::npos) return Fail(where(lt), "comment never ends");
      i = e + 3;
      continue;
    }
    if (d.compare(lt, 2, "<?") == 0 || d.compare(lt, 2, "<!") == 0) {
      const size_t e = d.find('>', lt);
      if (e == std::string::npos) return Fail(where(lt), "declaration never ends");
      i = e + 1;
      continue;
    }
    if (d.compare(lt, 2, "</") == 0) {
      const size_t e = d.find('>', lt);
      if (e == std::string::npos) return Fail(where(lt), "closing tag never ends");
      std::string name = d.substr(lt + 2, e - lt - 2);
      while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) name.pop_back();
      if (open.empty() || doc.elements[open.back()].name != name)
        return Fail(where(lt), "</" + name + "> closes " +
                                   (open.empty() ? std::string("nothing") : "<" + doc.elements[open.back()].name + ">"));
      doc.elements[open.back()].text_end = lt;
      open.pop_back();
      i = e + 1;
      continue;
    }
    // a start tag: name, attributes, then '>' or '/>'
    Element el;
    el.offset = lt;
    size_t p = lt + 1;
    while (p < d.size() && !std::isspace(static_cast<unsigned char>(d[p])) && d[p] != '>' && d[p] != '/') ++p;
    el.name = d.substr(lt + 1, p - lt - 1);
    if (el.name.empty()) return Fail(where(lt), "'<' not followed by an element name");
    bool empty = false;
    for (;;) {
      while (p < d.size() && std::isspace(static_cast<unsigned char>(d[p]))) ++p;
      if (p >= d.size()) return Fail(where(lt), "<" + el.name + "> tag never ends");
      if (d[p] == '>') {
        ++p;
        break;
      }
      if (d[p] == '/' && p + 1 < d.size() && d[p + 1] == '>') {
        p += 2;
        empty = true;
        break;
      }
      const size_t k0 = p;
      while (p < d.size() && d[p] != '=' && !std::isspace(static_cast<unsigned char>(d[p])) && d[p] != '>') ++p;
      const std::string key = d.substr(k0, p - k0);
      while (p < d.size() && std::isspace(static_cast<unsigned char>(d[p]))) ++p;
      if (p >= d.size() || d[p] != '=') return Fail(where(k0), "attribute '" + key + "' of <" + el.name + "> has no value");
      ++p;
      while (p < d.size() && std::isspace(static_cast<unsigned char>(d[p]))) ++p;
      if (p >= d.size() || (d[p] != '"' && d[p] != '\''))
        return Fail(where(k0), "attribute '" + key + "' of <" + el.name + "> is not quoted");
      const char q = d[p];
      const size_t v0 = ++p;
      p = d.find(q, v0);
      if (p == std::string::npos) return Fail(where(k0), "attribute '" + key + "' of <" + el.name + "> never ends");
      el.attrs.emplace_back(key, Unescape(std::string_view(d).substr(v0, p - v0)));
      ++p;
    }
    el.text_begin = el.text_end = p;
    const int idx = static_cast<int>(doc.elements.size());
    if (!open.empty()) doc.elements[open.back()].children.push_back(idx);
    else if (idx != 0) return Fail(where(lt), "a second top-level element <" + el.name + ">");
    const bool appended = el.name == "AppendedData";
    if (appended) {
      const std::string* enc = el.Attr("encoding");
      doc.appended_encoding = enc ? *enc : "base64";
    }
    doc.elements.push_back(std::move(el));
    if (appended && !empty) {
      // the data start after an underscore; raw bytes run to the closing tag at the file's end
      size_t u = p;
      while (u < d.size() && std::isspace(static_cast<unsigned char>(d[u]))) ++u;
      if (u >= d.size() || d[u] != '_') return Fail(where(u), "<AppendedData> must start with '_'");
      doc.appended = u + 1;
      const size_t close = d.rfind("</AppendedData>");
      doc.appended_end = close == std::string::npos || close < doc.appended ? d.size() : close;
      return doc;
    }
    if (!empty) open.push_back(idx);
    i = p;
  }
  if (doc.elements.empty()) return Fail(path, "not an XML file (no element)");
  if (!open.empty()) return Fail(where(doc.elements[open.back()].offset), "<" + doc.elements[open.back()].name + "> is never closed");
  return doc;
}

// [SECTION] XML: data arrays ---------------------------------------------------------------------

struct FileInfo {
  const std::string* data = nullptr;
  const std::string* path = nullptr;
  const XmlDoc* doc = nullptr;
  bool swap = false;      // big-endian file
  int header_size = 4;    // UInt32 or UInt64
  bool zlib = false;
};

bool TypeOf(const std::string& name, Type& t) {
  static const std::pair<const char*, Type> kTypes[] = {
      {"Int8", {1, false, true}},    {"UInt8", {1, false, false}},  {"Int16", {2, false, true}},
      {"UInt16", {2, false, false}}, {"Int32", {4, false, true}},   {"UInt32", {4, false, false}},
      {"Int64", {8, false, true}},   {"UInt64", {8, false, false}}, {"Float32", {4, true, true}},
      {"Float64", {8, true, true}},  {"Char", {1, false, true}},    {"UnsignedChar", {1, false, false}}};
  for (const auto& [n, ty] : kTypes)
    if (name == n) {
      t = ty;
      return true;
    }
  return false;
}

// Reads n bytes of an array's payload from its inline base64 text or the appended block.
class Payload {
 public:
  Payload(const FileInfo& f, size_t pos, size_t end, bool base64)
      : f_(f), raw_pos_(pos), raw_end_(end), b64_(base64), stream_(*f.data, pos, end) {}
  bool Read(uint64_t n, std::string& out, std::string& why) {
    if (b64_) {
      if (stream_.Read(n, out)) return true;
      if (stream_.ended()) {
        why = "its data end before the " + std::to_string(n) + " bytes its header declares";
      } else {
        const unsigned char c = static_cast<unsigned char>((*f_.data)[stream_.bad()]);
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", c);
        why = "bad base64 character " + (std::isprint(c) ? "'" + std::string(1, static_cast<char>(c)) + "'" : std::string(hex)) +
              " at line " + std::to_string(LineOf(*f_.data, stream_.bad()));
      }
      return false;
    }
    if (n > raw_end_ - raw_pos_) {
      why = "its raw data end " + std::to_string(raw_end_ - raw_pos_) + " bytes into the " + std::to_string(n) +
            " its header declares";
      return false;
    }
    out.append(*f_.data, raw_pos_, static_cast<size_t>(n));
    raw_pos_ += static_cast<size_t>(n);
    return true;
  }
  bool Word(uint64_t& w, std::string& why) {
    std::string b;
    if (!Read(static_cast<uint64_t>(f_.header_size), b, why)) return false;
    const Type t{f_.header_size, false, false};
    w = static_cast<uint64_t>(Decode(reinterpret_cast<const unsigned char*>(b.data()), t, f_.swap));
    return true;
  }

 private:
  const FileInfo& f_;
  size_t raw_pos_, raw_end_;
  bool b64_;
  Base64Stream stream_;
};

// a binary payload: [size] data, or zlib: [blocks, block size, last size, sizes...] blocks
bool ReadBinary(const FileInfo& f, Payload& in, uint64_t expect_bytes, std::string& bytes, std::string& why) {
  if (!f.zlib) {
    uint64_t n = 0;
    if (!in.Word(n, why)) return false;
    if (n > kMaxArrayBytes) {
      why = "its header declares " + std::to_string(n) + " bytes (more than an anatomy holds)";
      return false;
    }
    if (expect_bytes != UINT64_MAX && n != expect_bytes) {
      why = "its header declares " + std::to_string(n) + " bytes; its size needs " + std::to_string(expect_bytes);
      return false;
    }
    return in.Read(n, bytes, why);
  }
  uint64_t blocks = 0, block = 0, last = 0;
  if (!in.Word(blocks, why) || !in.Word(block, why) || !in.Word(last, why)) return false;
  const uint64_t total = blocks == 0 ? 0 : (last == 0 ? blocks * block : (blocks - 1) * block + last);
  if (blocks > (uint64_t{1} << 24) || block > kMaxArrayBytes || total > kMaxArrayBytes || (last > block)) {
    why = "its zlib header declares " + std::to_string(blocks) + " blocks of " + std::to_string(block) +
          " bytes (last " + std::to_string(last) + "): not a valid compressed array";
    return false;
  }
  if (expect_bytes != UINT64_MAX && total != expect_bytes) {
    why = "its zlib header declares " + std::to_string(total) + " bytes; its size needs " + std::to_string(expect_bytes);
    return false;
  }
  std::vector<uint64_t> sizes(blocks);
  for (uint64_t& s : sizes)
    if (!in.Word(s, why)) return false;
  bytes.resize(static_cast<size_t>(total));
  size_t at = 0;
  for (uint64_t k = 0; k < blocks; ++k) {
    std::string z;
    if (sizes[k] > kMaxArrayBytes || !in.Read(sizes[k], z, why)) {
      if (why.empty()) why = "zlib block " + std::to_string(k) + " declares " + std::to_string(sizes[k]) + " bytes";
      return false;
    }
    const uint64_t want = (k + 1 == blocks && last != 0) ? last : block;
    uLongf got = static_cast<uLongf>(want);
    const int rc = uncompress(reinterpret_cast<Bytef*>(bytes.data() + at), &got,
                              reinterpret_cast<const Bytef*>(z.data()), static_cast<uLong>(z.size()));
    if (rc != Z_OK || got != want) {
      why = "zlib block " + std::to_string(k) + " of " + std::to_string(blocks) + " does not inflate (" +
            (rc == Z_DATA_ERROR ? std::string("corrupt data")
             : rc == Z_BUF_ERROR ? std::string("more data than its header declares")
             : rc == Z_OK ? "inflates to " + std::to_string(got) + " bytes, header says " + std::to_string(want)
                          : "zlib error " + std::to_string(rc)) +
            ")";
      return false;
    }
    at += static_cast<size_t>(want);
  }
  return true;
}

std::string ArrayLabel(const Element& e) {
  const std::string* name = e.Attr("Name");
  return "<DataArray" + (name ? " Name=\"" + *name + "\"" : std::string()) + ">";
}

// The values of a DataArray; `expect` is their count when the context knows it (SIZE_MAX if not).
Result<std::vector<double>> ReadArray(const FileInfo& f, const Element& e, size_t expect) {
  const std::string& d = *f.data;
  const std::string where = *f.path + ":" + std::to_string(LineOf(d, e.offset)) + ": " + ArrayLabel(e);
  const std::string* type_name = e.Attr("type");
  Type t;
  if (!type_name) return Fail(where, "has no type attribute");
  if (*type_name == "String" || *type_name == "Bit") return Fail(where, "type " + *type_name + " cannot hold coordinates, cells or radii");
  if (!TypeOf(*type_name, t)) return Fail(where, "unknown type '" + *type_name + "'");
  const std::string* fmt = e.Attr("format");
  const std::string format = fmt ? *fmt : "ascii";
  std::vector<double> values;
  if (format == "ascii") {
    size_t p = e.text_begin;
    while (p < e.text_end) {
      while (p < e.text_end && std::isspace(static_cast<unsigned char>(d[p]))) ++p;
      if (p >= e.text_end) break;
      const size_t b = p;
      while (p < e.text_end && !std::isspace(static_cast<unsigned char>(d[p]))) ++p;
      double v;
      if (!ParseNumber(std::string_view(d).substr(b, p - b), v))
        return Fail(*f.path + ":" + std::to_string(LineOf(d, b)) + ": " + ArrayLabel(e),
                    "'" + d.substr(b, std::min<size_t>(p - b, 32)) + "' is not a number");
      values.push_back(v);
      if (values.size() > kMaxArrayBytes / 8) return Fail(where, "holds more values than an anatomy has");
    }
  } else if (format == "binary" || format == "appended") {
    bool base64 = true;
    size_t pos = e.text_begin, end = e.text_end;
    if (format == "appended") {
      const std::string* off = e.Attr("offset");
      if (f.doc->appended == std::string::npos) return Fail(where, "is appended but the file has no <AppendedData>");
      double o = -1;
      if (!off || !ParseNumber(*off, o) || !(o >= 0) || o != std::floor(o))
        return Fail(where, "is appended but has no valid offset attribute");
      pos = f.doc->appended + static_cast<size_t>(std::min<double>(o, 1e18));
      end = f.doc->appended_end;
      if (pos > end) return Fail(where, "offset " + *off + " lies past the appended data (" + std::to_string(end - f.doc->appended) + " bytes)");
      const std::string& enc = f.doc->appended_encoding;
      if (enc != "raw" && enc != "base64") return Fail(where, "unknown AppendedData encoding '" + enc + "' (raw or base64)");
      base64 = enc == "base64";
    }
    Payload in(f, pos, end, base64);
    std::string bytes, why;
    const uint64_t expect_bytes = expect == SIZE_MAX ? UINT64_MAX : uint64_t(expect) * uint64_t(t.size);
    if (!ReadBinary(f, in, expect_bytes, bytes, why)) return Fail(where, why);
    if (bytes.size() % static_cast<size_t>(t.size) != 0)
      return Fail(where, std::to_string(bytes.size()) + " bytes is not a whole number of " + *type_name + " values");
    DecodeAll(bytes, t, f.swap, values);
  } else {
    return Fail(where, "unknown format '" + format + "' (ascii, binary or appended)");
  }
  if (expect != SIZE_MAX && values.size() != expect)
    return Fail(where, "holds " + std::to_string(values.size()) + " values; " + std::to_string(expect) + " are needed");
  return values;
}

// [SECTION] XML: PolyData ------------------------------------------------------------------------

const Element* Child(const XmlDoc& doc, const Element& e, std::string_view name, std::string_view array_name = {}) {
  for (int c : e.children) {
    const Element& k = doc.elements[static_cast<size_t>(c)];
    if (k.name != name) continue;
    if (array_name.empty()) return &k;
    const std::string* n = k.Attr("Name");
    if (n && *n == array_name) return &k;
  }
  return nullptr;
}

// a count attribute; `out` keeps its default when the attribute is absent
bool CountAttr(const Element& e, const char* key, size_t& out) {
  const std::string* v = e.Attr(key);
  if (!v) return true;
  double x;
  if (!ParseNumber(*v, x) || !(x >= 0) || x != std::floor(x) || x > 1e10) return false;
  out = static_cast<size_t>(x);
  return true;
}

// cells of one kind (Lines, Polys, Strips, Verts): offsets then connectivity, checked
Result<std::vector<std::vector<int64_t>>> ReadCells(const FileInfo& f, const Element& piece, const char* kind, size_t count,
                                                   size_t npoints, size_t first_point) {
  std::vector<std::vector<int64_t>> cells;
  const Element* e = Child(*f.doc, piece, kind);
  if (!e || count == 0) return cells;
  const std::string where = *f.path + ":" + std::to_string(LineOf(*f.data, e->offset)) + ": <" + kind + ">";
  const Element* conn = Child(*f.doc, *e, "DataArray", "connectivity");
  const Element* offs = Child(*f.doc, *e, "DataArray", "offsets");
  if (!conn || !offs) return Fail(where, "needs DataArrays named connectivity and offsets");
  auto o = ReadArray(f, *offs, count);
  if (!o) return o.error();
  const std::vector<double>& ov = o.value();
  double prev = 0;
  for (size_t k = 0; k < ov.size(); ++k) {
    if (!(ov[k] >= prev) || ov[k] != std::floor(ov[k]) || ov[k] > 1e12)
      return Fail(where, "offsets[" + std::to_string(k) + "] = " + FormatNumber(ov[k]) + " is not a count at least the one before (" +
                             FormatNumber(prev) + ")");
    prev = ov[k];
  }
  auto c = ReadArray(f, *conn, static_cast<size_t>(prev));
  if (!c) return c.error();
  const std::vector<double>& cv = c.value();
  size_t at = 0;
  for (size_t k = 0; k < ov.size(); ++k) {
    std::vector<int64_t> cell;
    for (; at < static_cast<size_t>(ov[k]); ++at) {
      const double v = cv[at];
      if (!(v >= 0) || v >= static_cast<double>(npoints) || v != std::floor(v))
        return Fail(where, "connectivity[" + std::to_string(at) + "] = " + FormatNumber(v) + " (cell " + std::to_string(k) +
                               ") is not a point of this piece (it has " + std::to_string(npoints) + ")");
      cell.push_back(static_cast<int64_t>(v) + static_cast<int64_t>(first_point));
    }
    cells.push_back(std::move(cell));
  }
  return cells;
}

void StripToTriangles(const std::vector<int64_t>& s, std::vector<std::vector<int64_t>>& polys) {
  for (size_t i = 0; i + 2 < s.size(); ++i) {
    if (i % 2 == 0) polys.push_back({s[i], s[i + 1], s[i + 2]});
    else polys.push_back({s[i + 1], s[i], s[i + 2]});  // alternate triangles keep the strip's winding
  }
}

Status CheckPoints(const PolyData& pd, size_t from, const std::string& where) {
  for (size_t i = from; i < pd.points.size(); ++i) {
    const Vec3& p = pd.points[i];
    if (!IsFinite(p) || std::fabs(p.x) > 1e9 || std::fabs(p.y) > 1e9 || std::fabs(p.z) > 1e9)
      return Fail(where, "point " + std::to_string(i) + " is (" + FormatNumber(p.x) + ", " + FormatNumber(p.y) + ", " +
                             FormatNumber(p.z) + "): coordinates must be finite");
  }
  return Ok{};
}

Status ReadPiece(const FileInfo& f, const Element& piece, PolyData& pd) {
  const std::string where = *f.path + ":" + std::to_string(LineOf(*f.data, piece.offset)) + ": <Piece>";
  size_t np = 0, nlines = 0, npolys = 0, nstrips = 0, nverts = 0;
  if (!CountAttr(piece, "NumberOfPoints", np) || !CountAttr(piece, "NumberOfLines", nlines) ||
      !CountAttr(piece, "NumberOfPolys", npolys) || !CountAttr(piece, "NumberOfStrips", nstrips) ||
      !CountAttr(piece, "NumberOfVerts", nverts))
    return Fail(where, "a NumberOf... attribute is not a count");
  const size_t first = pd.points.size();
  if (np > 0) {
    const Element* pts = Child(*f.doc, piece, "Points");
    const Element* arr = pts ? Child(*f.doc, *pts, "DataArray") : nullptr;
    if (!arr) return Fail(where, "declares " + std::to_string(np) + " points but has no <Points> array");
    const std::string* nc = arr->Attr("NumberOfComponents");
    if (nc && *nc != "3") return Fail(where, "its Points have " + *nc + " components; points have 3");
    auto v = ReadArray(f, *arr, 3 * np);
    if (!v) return v.error();
    for (size_t i = 0; i < np; ++i) pd.points.push_back({v.value()[3 * i], v.value()[3 * i + 1], v.value()[3 * i + 2]});
    const std::string pw = *f.path + ":" + std::to_string(LineOf(*f.data, arr->offset)) + ": " + ArrayLabel(*arr);
    if (pd.where_points.empty()) pd.where_points = pw;
    if (auto s = CheckPoints(pd, first, pw); !s) return s;
  }
  auto lines = ReadCells(f, piece, "Lines", nlines, np, first);
  if (!lines) return lines.error();
  for (auto& c : lines.value()) pd.lines.push_back(std::move(c));
  auto polys = ReadCells(f, piece, "Polys", npolys, np, first);
  if (!polys) return polys.error();
  for (auto& c : polys.value()) pd.polys.push_back(std::move(c));
  auto strips = ReadCells(f, piece, "Strips", nstrips, np, first);
  if (!strips) return strips.error();
  for (const auto& s : strips.value()) StripToTriangles(s, pd.polys);
  pd.other_cells += static_cast<int>(nverts);
  // point data: every numeric array of this piece, appended to the same-named array of the pieces before
  if (const Element* data = Child(*f.doc, piece, "PointData")) {
    for (int ci : data->children) {
      const Element& e = f.doc->elements[static_cast<size_t>(ci)];
      if (e.name != "DataArray") continue;
      const std::string* type = e.Attr("type");
      if (type && (*type == "String" || *type == "Bit")) continue;  // labels: nothing a centreline needs
      size_t nc = 1;
      if (!CountAttr(e, "NumberOfComponents", nc) || nc == 0 || nc > 64)
        return Fail(*f.path + ":" + std::to_string(LineOf(*f.data, e.offset)) + ": " + ArrayLabel(e), "NumberOfComponents is not 1 to 64");
      auto v = ReadArray(f, e, SIZE_MAX);  // its length is checked by whoever uses it, with its name
      if (!v) return v.error();
      const std::string* name = e.Attr("Name");
      const std::string n = name ? *name : "";
      auto it = std::find_if(pd.point_data.begin(), pd.point_data.end(), [&](const Array& a) { return a.name == n; });
      if (it == pd.point_data.end()) {
        pd.point_data.push_back({n, static_cast<int>(nc), {}, *f.path + ":" + std::to_string(LineOf(*f.data, e.offset)) + ": " + ArrayLabel(e)});
        it = pd.point_data.end() - 1;
      }
      it->values.insert(it->values.end(), v.value().begin(), v.value().end());
    }
  }
  return Ok{};
}

}  // namespace

Result<PolyData> ReadVtp(const std::string& path) {
  auto text = ReadContentFile(path, std::size_t{1} << 31);
  if (!text) return text.error();
  const std::string& d = text.value();
  auto xml = ParseXml(d, path);
  if (!xml) return xml.error();
  const XmlDoc& doc = xml.value();
  const Element& root = doc.elements[0];
  const std::string where = path + ":" + std::to_string(LineOf(d, root.offset)) + ": <" + root.name + ">";
  if (root.name != "VTKFile") return Fail(where, "is not <VTKFile>: not a VTK XML file");
  const std::string* type = root.Attr("type");
  if (!type || *type != "PolyData")
    return Fail(where, "type '" + (type ? *type : std::string()) + "' is not PolyData (a .vtp holds PolyData)");
  FileInfo f;
  f.data = &d;
  f.path = &path;
  f.doc = &doc;
  const std::string* order = root.Attr("byte_order");
  if (order && *order != "LittleEndian" && *order != "BigEndian") return Fail(where, "unknown byte_order '" + *order + "'");
  f.swap = order && *order == "BigEndian";
  const std::string* header = root.Attr("header_type");
  if (header && *header != "UInt32" && *header != "UInt64")
    return Fail(where, "unknown header_type '" + *header + "' (UInt32 or UInt64)");
  f.header_size = header && *header == "UInt64" ? 8 : 4;
  const std::string* comp = root.Attr("compressor");
  if (comp && !comp->empty()) {
    if (*comp != "vtkZLibDataCompressor")
      return Fail(where, "compressor '" + *comp + "' is not read (only vtkZLibDataCompressor); save the file uncompressed or with zlib");
    f.zlib = true;
  }
  const Element* poly = Child(doc, root, "PolyData");
  if (!poly) return Fail(where, "has no <PolyData>");
  PolyData pd;
  for (int c : poly->children) {
    const Element& piece = doc.elements[static_cast<size_t>(c)];
    if (piece.name != "Piece") continue;
    if (auto s = ReadPiece(f, piece, pd); !s) return s.error();
  }
  if (pd.points.empty()) return Fail(where, "has no points (every <Piece> has NumberOfPoints 0 or there is no <Piece>)");
  for (const Array& a : pd.point_data)
    if (a.values.size() != pd.points.size() * static_cast<size_t>(a.components))
      return Fail(a.where, "holds " + std::to_string(a.values.size()) + " values for " + std::to_string(pd.points.size()) + " points of " +
                               std::to_string(a.components) + " component(s)");
  return pd;
}

// [SECTION] legacy -------------------------------------------------------------------------------

namespace {

// Tokens and (in BINARY files) raw big-endian values after a keyword line.
class Legacy {
 public:
  Legacy(const std::string& d, const std::string& path) : d_(d), path_(path) {}

  std::string Where() const {
    if (binary_ && past_header_) return path_ + ": byte " + std::to_string(pos_);
    return path_ + ":" + std::to_string(LineOf(d_, pos_));
  }
  Error Err(const std::string& what) const { return Fail(Where(), what); }

  std::string Line() {
    const size_t e = d_.find('\n', pos_);
    std::string s = d_.substr(pos_, (e == std::string::npos ? d_.size() : e) - pos_);
    pos_ = e == std::string::npos ? d_.size() : e + 1;
    if (!s.empty() && s.back() == '\r') s.pop_back();
    return s;
  }
  std::string_view Token() {
    while (pos_ < d_.size() && std::isspace(static_cast<unsigned char>(d_[pos_]))) ++pos_;
    const size_t b = pos_;
    while (pos_ < d_.size() && !std::isspace(static_cast<unsigned char>(d_[pos_]))) ++pos_;
    tok_at_ = b;
    return std::string_view(d_).substr(b, pos_ - b);
  }
  bool Count(size_t& n) {
    double v;
    const std::string_view t = Token();
    if (!ParseNumber(t, v) || !(v >= 0) || v != std::floor(v) || v > 1e10) return false;
    n = static_cast<size_t>(v);
    return true;
  }
  void set_binary(bool b) { binary_ = b; }
  void set_past_header() { past_header_ = true; }
  bool binary() const { return binary_; }
  size_t tok_at() const { return tok_at_; }
  size_t pos() const { return pos_; }
  void set_pos(size_t p) { pos_ = p; }

  // n values of a legacy type name into out
  Status Values(const std::string& type_name, size_t n, std::vector<double>& out) {
    Type t;
    const std::string ty = Lower(type_name);
    if (ty == "unsigned_char") t = {1, false, false};
    else if (ty == "char") t = {1, false, true};
    else if (ty == "unsigned_short") t = {2, false, false};
    else if (ty == "short") t = {2, false, true};
    else if (ty == "unsigned_int") t = {4, false, false};
    else if (ty == "int") t = {4, false, true};
    else if (ty == "unsigned_long" || ty == "vtktypeuint64") t = {8, false, false};
    else if (ty == "long" || ty == "vtktypeint64" || ty == "vtkidtype") t = {8, false, true};
    else if (ty == "float") t = {4, true, true};
    else if (ty == "double") t = {8, true, true};
    else return Err("data type '" + type_name + "' cannot hold coordinates, cells or radii");
    if (n > kMaxArrayBytes / 8) return Err(std::to_string(n) + " values is more than an anatomy holds");
    out.resize(n);
    if (binary_) {
      // the data start on the line after the keyword
      const size_t e = d_.find('\n', pos_);
      if (e == std::string::npos) return Err("file ends before its binary data");
      pos_ = e + 1;
      const size_t bytes = n * static_cast<size_t>(t.size);
      if (bytes > d_.size() - pos_)
        return Err("file ends " + std::to_string(d_.size() - pos_) + " bytes into " + std::to_string(bytes) + " bytes of " + type_name + " data");
      for (size_t i = 0; i < n; ++i)
        out[i] = Decode(reinterpret_cast<const unsigned char*>(d_.data() + pos_ + i * static_cast<size_t>(t.size)), t, true);
      pos_ += bytes;
      return Ok{};
    }
    for (size_t i = 0; i < n; ++i) {
      const std::string_view tok = Token();
      if (tok.empty()) return Err("file ends after " + std::to_string(i) + " of " + std::to_string(n) + " values");
      if (!ParseNumber(tok, out[i])) return Fail(path_ + ":" + std::to_string(LineOf(d_, tok_at_)), "'" + std::string(tok.substr(0, 32)) + "' is not a number");
    }
    return Ok{};
  }

 private:
  const std::string& d_;
  const std::string& path_;
  size_t pos_ = 0, tok_at_ = 0;
  bool binary_ = false, past_header_ = false;
};

// a cell list: legacy "n size" then [k i0 .. ik-1]..., or 5.x "OFFSETS type ... CONNECTIVITY type ..."
Result<std::vector<std::vector<int64_t>>> ReadCellList(Legacy& in, const std::string& keyword, size_t a, size_t b, size_t npoints) {
  std::vector<std::vector<int64_t>> cells;
  auto check = [&](double v) { return v >= 0 && v < static_cast<double>(npoints) && v == std::floor(v); };
  std::vector<double> offsets, conn;
  const size_t mark = in.pos();
  if (Lower(in.Token()) == "offsets") {
    const std::string ty(in.Token());
    if (auto s = in.Values(ty, a, offsets); !s) return s.error();
    if (Lower(in.Token()) != "connectivity") return in.Err(keyword + ": OFFSETS must be followed by CONNECTIVITY");
    const std::string ty2(in.Token());
    if (auto s = in.Values(ty2, b, conn); !s) return s.error();
    if (offsets.empty() || offsets.front() != 0 || offsets.back() != static_cast<double>(b))
      return in.Err(keyword + ": OFFSETS must run from 0 to the CONNECTIVITY size " + std::to_string(b));
    for (size_t k = 0; k + 1 < offsets.size(); ++k) {
      if (!(offsets[k + 1] >= offsets[k])) return in.Err(keyword + ": OFFSETS[" + std::to_string(k + 1) + "] decreases");
      std::vector<int64_t> cell;
      for (size_t i = static_cast<size_t>(offsets[k]); i < static_cast<size_t>(offsets[k + 1]); ++i) {
        if (!check(conn[i]))
          return in.Err(keyword + ": cell " + std::to_string(k) + " refers to point " + FormatNumber(conn[i]) + " (there are " + std::to_string(npoints) + ")");
        cell.push_back(static_cast<int64_t>(conn[i]));
      }
      cells.push_back(std::move(cell));
    }
    return cells;
  }
  // the layout before 5.0: b integers, each cell its point count then its points
  in.set_pos(mark);
  std::vector<double> flat;
  if (auto s = in.Values("int", b, flat); !s) return s.error();
  size_t at = 0;
  for (size_t k = 0; k < a; ++k) {
    if (at >= flat.size()) return in.Err(keyword + ": " + std::to_string(a) + " cells need more than the declared size " + std::to_string(b));
    const double kk = flat[at++];
    if (!(kk >= 0) || kk != std::floor(kk) || kk > static_cast<double>(flat.size() - at))
      return in.Err(keyword + ": cell " + std::to_string(k) + " declares " + FormatNumber(kk) + " points, past the declared size " + std::to_string(b));
    std::vector<int64_t> cell;
    for (size_t i = 0; i < static_cast<size_t>(kk); ++i, ++at) {
      if (!check(flat[at]))
        return in.Err(keyword + ": cell " + std::to_string(k) + " refers to point " + FormatNumber(flat[at]) + " (there are " + std::to_string(npoints) + ")");
      cell.push_back(static_cast<int64_t>(flat[at]));
    }
    cells.push_back(std::move(cell));
  }
  if (at != flat.size()) return in.Err(keyword + ": " + std::to_string(a) + " cells fill " + std::to_string(at) + " of the declared size " + std::to_string(b));
  return cells;
}

struct LegacyState {
  PolyData pd;
  std::string dataset;
  std::vector<std::vector<int64_t>> ug_cells;
  bool has_cells = false, has_types = false;
  enum class Attach { None, Point, Cell } attach = Attach::None;
  size_t attach_n = 0;
};

void SortUgCells(LegacyState& st, const std::vector<double>& types) {
  for (size_t k = 0; k < st.ug_cells.size(); ++k) {
    const int t = static_cast<int>(types[k]);
    if (t == 3 || t == 4) st.pd.lines.push_back(st.ug_cells[k]);         // VTK_LINE, VTK_POLY_LINE
    else if (t == 5 || t == 7 || t == 9) st.pd.polys.push_back(st.ug_cells[k]);  // triangle, polygon, quad
    else if (t == 6) StripToTriangles(st.ug_cells[k], st.pd.polys);
    else ++st.pd.other_cells;
  }
}

// one attribute section (SCALARS, FIELD, ...) after POINT_DATA / CELL_DATA
Status ReadAttribute(Legacy& in, const std::string& kw, LegacyState& st) {
  const size_t n = st.attach_n;
  auto keep = [&](const std::string& name, int comps, std::vector<double>&& v, const std::string& where) {
    if (st.attach == LegacyState::Attach::Point) st.pd.point_data.push_back({name, comps, std::move(v), where});
  };
  const std::string where = in.Where();
  if (kw == "scalars") {
    const std::string name(in.Token()), type(in.Token());
    // optional component count on the same line
    size_t comps = 1;
    const std::string rest = in.Line();
    if (!rest.empty()) {
      double c;
      const size_t b = rest.find_first_not_of(" \t");
      if (b != std::string::npos && (!ParseNumber(rest.substr(b, rest.find_last_not_of(" \t") - b + 1), c) || c < 1 || c > 4))
        return in.Err("SCALARS " + name + ": '" + rest + "' is not a component count 1 to 4");
      if (b != std::string::npos) comps = static_cast<size_t>(c);
    }
    const std::string_view lt = in.Token();
    if (Lower(lt) != "lookup_table") return in.Err("SCALARS " + name + " must be followed by LOOKUP_TABLE");
    in.Token();  // its name
    std::vector<double> v;
    if (auto s = in.Values(type, n * comps, v); !s) return s;
    keep(name, static_cast<int>(comps), std::move(v), where + ": SCALARS " + name);
    return Ok{};
  }
  if (kw == "lookup_table") {
    in.Token();
    size_t size;
    if (!in.Count(size)) return in.Err("LOOKUP_TABLE needs a size");
    std::vector<double> v;
    return in.Values(in.binary() ? "unsigned_char" : "float", 4 * size, v);
  }
  if (kw == "color_scalars") {
    in.Token();
    size_t comps;
    if (!in.Count(comps) || comps > 4) return in.Err("COLOR_SCALARS needs a component count 1 to 4");
    std::vector<double> v;
    return in.Values(in.binary() ? "unsigned_char" : "float", n * comps, v);
  }
  if (kw == "vectors" || kw == "normals" || kw == "tensors" || kw == "global_ids" || kw == "pedigree_ids") {
    const std::string name(in.Token()), type(in.Token());
    const size_t comps = kw == "tensors" ? 9 : (kw == "global_ids" || kw == "pedigree_ids") ? 1 : 3;
    std::vector<double> v;
    if (auto s = in.Values(type, n * comps, v); !s) return s;
    keep(name, static_cast<int>(comps), std::move(v), where + ": " + Lower(kw) + " " + name);
    return Ok{};
  }
  if (kw == "texture_coordinates") {
    const std::string name(in.Token());
    size_t dim;
    if (!in.Count(dim) || dim < 1 || dim > 3) return in.Err("TEXTURE_COORDINATES needs a dimension 1 to 3");
    const std::string type(in.Token());
    std::vector<double> v;
    return in.Values(type, n * dim, v);
  }
  return in.Err("unknown keyword '" + kw + "'");
}

// FIELD name n: n arrays "name components tuples type" each followed by its values
Status ReadField(Legacy& in, LegacyState& st, bool dataset_level) {
  in.Token();  // the field's name
  size_t arrays;
  if (!in.Count(arrays) || arrays > 10000) return in.Err("FIELD needs an array count");
  for (size_t k = 0; k < arrays; ++k) {
    const std::string where = in.Where();
    const std::string name(in.Token());
    if (name == "NULL_ARRAY") continue;
    size_t comps, tuples;
    if (!in.Count(comps) || !in.Count(tuples) || comps == 0 || comps > 64)
      return in.Err("FIELD array " + name + " needs a component count (1 to 64) and a tuple count");
    const std::string type(in.Token());
    std::vector<double> v;
    if (auto s = in.Values(type, comps * tuples, v); !s) return s;
    if (!dataset_level && st.attach == LegacyState::Attach::Point) {
      if (tuples != st.attach_n)
        return Fail(where, "FIELD array " + name + " has " + std::to_string(tuples) + " tuples for POINT_DATA " + std::to_string(st.attach_n));
      st.pd.point_data.push_back({name, static_cast<int>(comps), std::move(v), where + ": FIELD array " + name});
    }
  }
  return Ok{};
}

Status ReadLegacySections(Legacy& in, LegacyState& st) {
  for (;;) {
    const std::string_view tok = in.Token();
    if (tok.empty()) return Ok{};
    const std::string kw = Lower(tok);
    const size_t np = st.pd.points.size();
    if (kw == "points") {
      size_t n;
      if (!in.Count(n)) return in.Err("POINTS needs a count");
      const std::string type(in.Token());
      const std::string where = in.Where() + ": POINTS";
      std::vector<double> v;
      if (auto s = in.Values(type, 3 * n, v); !s) return s;
      for (size_t i = 0; i < n; ++i) st.pd.points.push_back({v[3 * i], v[3 * i + 1], v[3 * i + 2]});
      st.pd.where_points = where;
      if (auto s = CheckPoints(st.pd, 0, where); !s) return s;
    } else if (kw == "lines" || kw == "polygons" || kw == "triangle_strips" || kw == "vertices" || kw == "cells") {
      size_t a, b;
      if (!in.Count(a) || !in.Count(b)) return in.Err(std::string(tok) + " needs two counts");
      auto cells = ReadCellList(in, std::string(tok), a, b, np);
      if (!cells) return cells.error();
      if (kw == "lines") for (auto& c : cells.value()) st.pd.lines.push_back(std::move(c));
      else if (kw == "polygons") for (auto& c : cells.value()) st.pd.polys.push_back(std::move(c));
      else if (kw == "triangle_strips") for (const auto& c : cells.value()) StripToTriangles(c, st.pd.polys);
      else if (kw == "vertices") st.pd.other_cells += static_cast<int>(cells.value().size());
      else {
        st.ug_cells = std::move(cells.value());
        st.has_cells = true;
      }
    } else if (kw == "cell_types") {
      size_t n;
      if (!in.Count(n)) return in.Err("CELL_TYPES needs a count");
      if (!st.has_cells || n != st.ug_cells.size())
        return in.Err("CELL_TYPES " + std::to_string(n) + " does not match CELLS " + std::to_string(st.ug_cells.size()));
      std::vector<double> types;
      if (auto s = in.Values("int", n, types); !s) return s;
      SortUgCells(st, types);
      st.has_types = true;
    } else if (kw == "point_data" || kw == "cell_data") {
      size_t n;
      if (!in.Count(n)) return in.Err(std::string(tok) + " needs a count");
      if (kw == "point_data" && n != np) return in.Err("POINT_DATA " + std::to_string(n) + " does not match POINTS " + std::to_string(np));
      st.attach = kw == "point_data" ? LegacyState::Attach::Point : LegacyState::Attach::Cell;
      st.attach_n = n;
    } else if (kw == "field") {
      if (auto s = ReadField(in, st, st.attach == LegacyState::Attach::None); !s) return s;
    } else if (kw == "metadata") {
      // INFORMATION / COMPONENT_NAMES blocks, ended by an empty line
      in.Line();
      for (;;) {
        const std::string l = in.Line();
        if (l.find_first_not_of(" \t") == std::string::npos) break;
      }
    } else if (st.attach != LegacyState::Attach::None) {
      if (auto s = ReadAttribute(in, kw, st); !s) return s;
    } else {
      return in.Err("unknown keyword '" + std::string(tok.substr(0, 32)) + "'");
    }
  }
}

}  // namespace

Result<PolyData> ReadLegacyVtk(const std::string& path) {
  auto text = ReadContentFile(path, std::size_t{1} << 31);
  if (!text) return text.error();
  const std::string& d = text.value();
  Legacy in(d, path);
  const std::string magic = in.Line();
  if (magic.rfind("# vtk DataFile Version", 0) != 0) return Fail(path + ":1", "not a legacy VTK file (no '# vtk DataFile Version' line)");
  in.Line();  // title
  const std::string mode = Lower(in.Line());
  const size_t mb = mode.find_first_not_of(" \t"), me = mode.find_last_not_of(" \t");
  const std::string m = mb == std::string::npos ? "" : mode.substr(mb, me - mb + 1);
  if (m != "ascii" && m != "binary") return Fail(path + ":3", "the third line must be ASCII or BINARY, not '" + m + "'");
  in.set_binary(m == "binary");
  LegacyState st;
  if (Lower(in.Token()) != "dataset") return in.Err("expected DATASET");
  const std::string dataset(in.Token());
  st.dataset = Lower(dataset);
  if (st.dataset != "polydata" && st.dataset != "unstructured_grid")
    return in.Err("DATASET " + dataset + " is not a surface or centreline (POLYDATA or UNSTRUCTURED_GRID)");
  in.set_past_header();
  if (auto s = ReadLegacySections(in, st); !s) return s.error();
  if (st.pd.points.empty()) return Fail(path, "has no POINTS");
  if (st.has_cells && !st.has_types) return Fail(path, "has CELLS but no CELL_TYPES");
  return std::move(st.pd);
}

}  // namespace sim::vtk
