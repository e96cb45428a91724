// The content-file reader (sim/json_reader.h): file checks, a parse that knows the JSON path of
// every value (so a number past double range or a syntax error says where it is), and typed
// getters with one message format, "where: $.path: reason".
//
// Parsing goes through nlohmann's SAX interface: a handler forwards each event to nlohmann's own
// DOM builder (the document is the one json::parse would give) and keeps a stack of the open
// objects and arrays, so parse_error() knows the path of the value it refuses. Parse errors are
// taken there and never thrown.
#include "sim/json_reader.h"

#include <sys/stat.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include <nlohmann/json.hpp>

namespace sim {

using json = nlohmann::json;

// [SECTION] files

Result<std::string> ReadContentFile(const std::string& path, std::size_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return MakeError(ErrorCode::NotFound, path + ": no such file");
    if (errno == ENOTDIR) return MakeError(ErrorCode::NotFound, path + ": no such file (a part of the path is not a folder)");
    return MakeError(ErrorCode::Io, path + ": cannot read the file (" + std::strerror(errno) + ")");
  }
  if (S_ISDIR(st.st_mode)) return MakeError(ErrorCode::Io, path + ": is a directory, not a file");
  if (!S_ISREG(st.st_mode)) return MakeError(ErrorCode::Io, path + ": is not a regular file");
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    return MakeError(ErrorCode::Io, path + ": is " + std::to_string(st.st_size) + " bytes, more than the " +
                                        std::to_string(max_bytes) + " a content file may have");
  errno = 0;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return MakeError(ErrorCode::Io, path + ": cannot open the file (" + std::strerror(errno) + ")");
  std::string data;
  data.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
    data.append(buf, n);
    if (data.size() > max_bytes) break;  // the file grew while read
  }
  const bool failed = std::ferror(f) != 0;
  const int err = errno;
  std::fclose(f);
  if (failed) return MakeError(ErrorCode::Io, path + ": read failed (" + std::strerror(err) + ")");
  if (data.size() > max_bytes)
    return MakeError(ErrorCode::Io, path + ": is more than the " + std::to_string(max_bytes) + " bytes a content file may have");
  return data;
}

// [SECTION] ranges and numbers

std::string FormatNumber(Real v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

bool InRange(const NumberSpec& s, Real v) {
  if (!std::isfinite(v)) return false;
  if (s.min_open ? !(v > s.min) : !(v >= s.min)) return false;
  if (s.max_open ? !(v < s.max) : !(v <= s.max)) return false;
  return true;
}

std::string OutOfRange(const NumberSpec& s, Real v) {
  const std::string unit = s.unit[0] ? std::string(" ") + s.unit : "";
  return std::string(s.what) + " " + FormatNumber(v) + unit + " is out of range " + (s.min_open ? "(" : "[") +
         FormatNumber(s.min) + ", " + FormatNumber(s.max) + (s.max_open ? ")" : "]") + unit;
}

namespace {

// JSONPath member step: .key for identifiers, ['key'] otherwise
void AppendKey(std::string& path, const std::string& key) {
  bool ident = !key.empty() && !(key[0] >= '0' && key[0] <= '9');
  for (char c : key) ident = ident && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_');
  if (ident) {
    path += '.';
    path += key;
    return;
  }
  path += "['";
  for (char c : key) {
    if (c == '\'' || c == '\\') path += '\\';
    path += c;
  }
  path += "']";
}

void AppendIndex(std::string& path, std::size_t i) {
  path += '[';
  path += std::to_string(i);
  path += ']';
}

// a token or message cut to a readable length (a 1 MB token is not echoed whole)
std::string Cut(const std::string& s, std::size_t n) {
  if (s.size() <= n) return s;
  return s.substr(0, n) + "... (" + std::to_string(s.size()) + " characters)";
}

const char* TypeName(const json& v) {
  switch (v.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "true/false";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "a number";
    default: return "another value";
  }
}

// SAX events to nlohmann's DOM builder, with the path of the value being read
class PathSax {
 public:
  explicit PathSax(json& root) : dom_(root, false) {}

  bool null() { return Value(dom_.null()); }
  bool boolean(bool v) { return Value(dom_.boolean(v)); }
  bool number_integer(json::number_integer_t v) { return Value(dom_.number_integer(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return Value(dom_.number_unsigned(v)); }
  bool number_float(json::number_float_t v, const std::string& s) { return Value(dom_.number_float(v, s)); }
  bool string(std::string& v) { return Value(dom_.string(v)); }
  bool binary(json::binary_t& v) { return Value(dom_.binary(v)); }
  bool start_object(std::size_t n) {
    if (!Deeper()) return false;
    frames_.push_back({false, 0, {}});
    return dom_.start_object(n);
  }
  bool key(std::string& k) {
    frames_.back().key = k;
    return dom_.key(k);
  }
  bool end_object() {
    frames_.pop_back();
    return Value(dom_.end_object());
  }
  bool start_array(std::size_t n) {
    if (!Deeper()) return false;
    frames_.push_back({true, 0, {}});
    return dom_.start_array(n);
  }
  bool end_array() {
    frames_.pop_back();
    return Value(dom_.end_array());
  }
  bool parse_error(std::size_t position, const std::string& token, const nlohmann::detail::exception& e) {
    error_position = position;
    error_token = token;
    error_id = e.id;
    error_what = e.what();
    error_path = Path();
    return false;
  }

  std::size_t error_position = 0;
  std::string error_token, error_what, error_path;
  int error_id = 0;
  bool too_deep = false;
  /// No content file nests deeper; a million levels would make a path of megabytes.
  static constexpr std::size_t kMaxDepth = 256;

 private:
  struct Frame {
    bool array;
    std::size_t count;  // elements already read (the next one's index)
    std::string key;    // the member being read
  };
  bool Deeper() {
    if (frames_.size() < kMaxDepth) return true;
    too_deep = true;
    error_path = Path();
    return false;
  }
  bool Value(bool ok) {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().count;
    return ok;
  }
  std::string Path() const {
    std::string p = "$";
    for (const Frame& f : frames_) {
      if (f.array) AppendIndex(p, f.count);
      else if (!f.key.empty()) AppendKey(p, f.key);
    }
    return p;
  }

  nlohmann::detail::json_sax_dom_parser<json> dom_;
  std::vector<Frame> frames_;
};

// line and column (1-based) of a byte offset
std::string LineColumn(const std::string& text, std::size_t pos) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < pos && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

}  // namespace

// [SECTION] the document

struct JsonReader::Impl {
  std::string where;
  std::string error;
  json root;
};

JsonReader::JsonReader() : impl_(std::make_unique<Impl>()) {}
JsonReader::JsonReader(JsonReader&&) noexcept = default;
JsonReader& JsonReader::operator=(JsonReader&&) noexcept = default;
JsonReader::~JsonReader() = default;

Result<JsonReader> JsonReader::Load(const std::string& path) {
  auto text = ReadContentFile(path);
  if (!text) return text.error();
  return Parse(text.value(), path);
}

Result<JsonReader> JsonReader::Parse(const std::string& text, const std::string& where) {
  JsonReader r;
  r.impl_->where = where;
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    return MakeError(ErrorCode::Parse, where + ": $: not valid JSON: the file is empty");
  PathSax sax(r.impl_->root);
  bool ok = false;
  try {
    ok = json::sax_parse(text, &sax);
  } catch (const std::exception& e) {  // allocation failure on a huge document
    return MakeError(ErrorCode::Io, where + ": cannot parse: " + Cut(e.what(), 200));
  }
  if (ok) return r;
  // a path is cut in its middle: its start says which member, its end where in it
  std::string path = sax.error_path;
  if (path.size() > 160) path = path.substr(0, 80) + "..." + path.substr(path.size() - 60);
  sax.error_path = path;
  if (sax.too_deep)
    return MakeError(ErrorCode::Parse, where + ": " + path + ": nested more than " +
                                           std::to_string(PathSax::kMaxDepth) + " levels deep (no content file is)");
  if (sax.error_id == 406)  // out_of_range.406: the number overflows a double
    return MakeError(ErrorCode::Parse, where + ": " + sax.error_path + ": the number " + Cut(sax.error_token, 40) +
                                           " is beyond the range of a double (about 1.8e308), at " +
                                           LineColumn(text, sax.error_position - sax.error_token.size()));
  // "[json.exception.parse_error.101] parse error at line 3, column 7: ..." without the tag
  std::string msg = sax.error_what;
  if (const std::size_t at = msg.find("parse error"); at != std::string::npos) msg = msg.substr(at);
  if (const std::size_t lr = msg.find("last read: '"); lr != std::string::npos && msg.size() - lr > 80)
    msg = msg.substr(0, lr) + "last read: '" + Cut(sax.error_token, 40) + "'";
  return MakeError(ErrorCode::Parse, where + ": " + sax.error_path + ": not valid JSON: " + Cut(msg, 300));
}

JsonNode JsonReader::Root() { return JsonNode(this, &impl_->root, "$"); }
const std::string& JsonReader::where() const { return impl_->where; }
bool JsonReader::failed() const { return !impl_->error.empty(); }
Error JsonReader::error() const { return MakeError(ErrorCode::Invalid, impl_->error); }

bool JsonReader::Fail(const std::string& path, const std::string& reason) {
  if (impl_->error.empty()) impl_->error = impl_->where + ": " + path + ": " + reason;
  return false;
}

// [SECTION] nodes

bool JsonNode::IsObject() const { return v_ && v_->is_object(); }
bool JsonNode::IsArray() const { return v_ && v_->is_array(); }
bool JsonNode::IsNumber() const { return v_ && v_->is_number(); }
bool JsonNode::IsString() const { return v_ && v_->is_string(); }
std::size_t JsonNode::size() const { return v_ && (v_->is_array() || v_->is_object()) ? v_->size() : 0; }
bool JsonNode::Has(const char* key) const { return Find(key) != nullptr; }

const json* JsonNode::Find(const char* key) const {
  if (!v_ || !v_->is_object()) return nullptr;
  auto it = v_->find(key);
  return it == v_->end() ? nullptr : &*it;
}

std::string JsonNode::ChildPath(const char* key, std::size_t index) const {
  std::string p = path_;
  if (key) AppendKey(p, key);
  else AppendIndex(p, index);
  return p;
}

bool JsonNode::Fail(const std::string& reason) const { return r_ ? r_->Fail(path_, reason) : false; }
bool JsonNode::Fail(const char* key, const std::string& reason) const {
  return r_ ? r_->Fail(ChildPath(key, 0), reason) : false;
}

bool JsonNode::ExpectObject() const {
  if (r_->failed()) return false;
  if (!v_) return Fail("missing required field");
  return IsObject() ? true : Fail(std::string("must be an object, not ") + TypeName(*v_));
}

bool JsonNode::ExpectArray(std::size_t min_size, std::size_t max_size) const {
  if (r_->failed()) return false;
  if (!v_) return Fail("missing required field");
  if (!IsArray()) return Fail(std::string("must be an array, not ") + TypeName(*v_));
  const std::size_t n = v_->size();
  if (n < min_size || n > max_size) {
    const std::string want = min_size == max_size ? std::to_string(min_size)
                             : max_size == SIZE_MAX ? "at least " + std::to_string(min_size)
                                                    : std::to_string(min_size) + " to " + std::to_string(max_size);
    const bool one = (max_size == SIZE_MAX ? min_size : max_size) == 1;
    return Fail("must have " + want + (one ? " element" : " elements") + ", has " + std::to_string(n));
  }
  return true;
}

// one number: type, finite, range; key (or index) names it only when refused
bool JsonNode::Leaf(const json* v, const char* key, std::size_t index, const NumberSpec& spec, Real& out) const {
  if (!v->is_number()) return r_->Fail(ChildPath(key, index), std::string("must be a number, not ") + TypeName(*v));
  const Real x = v->get<Real>();
  if (!InRange(spec, x)) return r_->Fail(ChildPath(key, index), OutOfRange(spec, x));
  out = x * spec.scale;
  return true;
}

bool JsonNode::Number(const char* key, const NumberSpec& spec, Real& out, Need need) const {
  if (r_->failed()) return false;
  const json* v = Find(key);
  if (!v) return need == Need::Optional ? true : Fail(key, "missing required field");
  return Leaf(v, key, 0, spec, out);
}

bool JsonNode::Number(std::size_t i, const NumberSpec& spec, Real& out) const {
  if (r_->failed()) return false;
  return Leaf(&(*v_)[i], nullptr, i, spec, out);
}

bool JsonNode::AsNumber(const NumberSpec& spec, Real& out) const {
  if (r_->failed()) return false;
  if (!v_) return Fail("missing required field");
  if (!v_->is_number()) return Fail(std::string("must be a number, not ") + TypeName(*v_));
  const Real x = v_->get<Real>();
  if (!InRange(spec, x)) return Fail(OutOfRange(spec, x));
  out = x * spec.scale;
  return true;
}

bool JsonNode::Integer(const char* key, const IntegerSpec& spec, std::int64_t& out, Need need) const {
  if (r_->failed()) return false;
  const json* v = Find(key);
  if (!v) return need == Need::Optional ? true : Fail(key, "missing required field");
  if (!v->is_number()) return Fail(key, std::string("must be a whole number, not ") + TypeName(*v));
  // an integer token, or a float with no fraction ("16.0"); beyond int64 is out of range
  const Real x = v->get<Real>();
  if (x != std::floor(x)) return Fail(key, std::string(spec.what) + " " + FormatNumber(x) + " must be a whole number");
  const bool fits = v->is_number_integer() || (v->is_number_unsigned() && v->get<std::uint64_t>() <= INT64_MAX) ||
                    (x >= -9.2e18 && x <= 9.2e18);
  const std::int64_t n = !fits ? 0 : v->is_number_float() ? static_cast<std::int64_t>(x) : v->get<std::int64_t>();
  if (!fits || n < spec.min || n > spec.max) {
    const std::string text = v->is_number_float() ? FormatNumber(x) : v->dump();
    return Fail(key, std::string(spec.what) + " " + text + " is out of range [" + std::to_string(spec.min) + ", " +
                         std::to_string(spec.max) + "]");
  }
  out = n;
  return true;
}

bool JsonNode::String(const char* key, std::string& out, Need need) const {
  if (r_->failed()) return false;
  const json* v = Find(key);
  if (!v) return need == Need::Optional ? true : Fail(key, "missing required field");
  if (!v->is_string()) return Fail(key, std::string("must be a string, not ") + TypeName(*v));
  out = v->get_ref<const std::string&>();
  return true;
}

bool JsonNode::String(std::size_t i, std::string& out) const {
  if (r_->failed()) return false;
  const json& v = (*v_)[i];
  if (!v.is_string()) return r_->Fail(ChildPath(nullptr, i), std::string("must be a string, not ") + TypeName(v));
  out = v.get_ref<const std::string&>();
  return true;
}

bool JsonNode::AsString(std::string& out) const {
  if (r_->failed()) return false;
  if (!v_) return Fail("missing required field");
  if (!v_->is_string()) return Fail(std::string("must be a string, not ") + TypeName(*v_));
  out = v_->get_ref<const std::string&>();
  return true;
}

bool JsonNode::Bool(const char* key, bool& out, Need need) const {
  if (r_->failed()) return false;
  const json* v = Find(key);
  if (!v) return need == Need::Optional ? true : Fail(key, "missing required field");
  if (!v->is_boolean()) return Fail(key, std::string("must be true or false, not ") + TypeName(*v));
  out = v->get<bool>();
  return true;
}

bool JsonNode::Choice(const char* key, std::span<const char* const> names, const char* what, int& index,
                      Need need) const {
  std::string s;
  if (!Find(key) && need == Need::Optional) return !r_->failed();
  if (!String(key, s, need)) return false;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (s == names[i]) {
      index = static_cast<int>(i);
      return true;
    }
  std::string known;
  for (const char* n : names) known += (known.empty() ? "" : ", ") + std::string(n);
  return Fail(key, std::string("unknown ") + what + " '" + Cut(s, 60) + "' (known: " + known + ")");
}

bool JsonNode::Object(const char* key, JsonNode& out, Need need) const {
  if (r_->failed()) return false;
  out = Get(key);
  if (!out.present()) return need == Need::Optional ? true : Fail(key, "missing required field");
  return out.ExpectObject();
}

bool JsonNode::Array(const char* key, JsonNode& out, Need need, std::size_t min_size, std::size_t max_size) const {
  if (r_->failed()) return false;
  out = Get(key);
  if (!out.present()) return need == Need::Optional ? true : Fail(key, "missing required field");
  return out.ExpectArray(min_size, max_size);
}

JsonNode JsonNode::Get(const char* key) const {
  const json* v = Find(key);
  return v ? JsonNode(r_, v, ChildPath(key, 0)) : JsonNode(r_, nullptr, ChildPath(key, 0));
}

JsonNode JsonNode::At(std::size_t i) const { return JsonNode(r_, &(*v_)[i], ChildPath(nullptr, i)); }

bool JsonNode::OnlyKeys(std::initializer_list<const char*> known) const {
  if (r_->failed()) return false;
  if (!IsObject()) return true;
  for (auto it = v_->begin(); it != v_->end(); ++it) {
    bool found = false;
    for (const char* k : known) found = found || it.key() == k;
    if (found) continue;
    std::string list;
    for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
    std::string p = path_;
    AppendKey(p, it.key());
    return r_->Fail(p, "unknown field '" + Cut(it.key(), 60) + "' (known: " + list + ")");
  }
  return true;
}

}  // namespace sim
