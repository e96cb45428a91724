// One reader for every JSON content file (anatomy, device catalog, and next exercises, curricula,
// settings): typed fields with a unit and a physical range, finite numbers, and one message
// format for every refusal:
//
//   FILE: $.segments[3].points_mm[12][3]: radius 1e+308 mm is out of range [0.1, 25] mm
//
// i.e. "file: JSON path: reason", the path in JSONPath's dot/bracket form from the root "$".
// The first error wins: every getter returns false once an error is recorded, so a loader reads
// `ok = a && b && c` and reports JsonReader::error(). nlohmann::json stays out of this header
// (json_fwd.hpp only) and its exceptions stay inside sim: nothing escapes.
//
// Numbers past double range (1e400, a 400-digit integer) are refused while parsing, with the path
// and line; invalid UTF-8 in a string is a parse error (nlohmann checks it), so every string a
// getter returns is valid UTF-8.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <span>
#include <string>
#include <utility>

#include <nlohmann/json_fwd.hpp>

#include "sim/status.h"
#include "sim/types.h"

namespace sim {

/// Largest content file read (unit: bytes): 512 MiB, about ten 1e6-point centreline trees.
inline constexpr std::size_t kMaxContentFileBytes = std::size_t{512} << 20;

/// The whole file as text. Refused with the path and the reason: no such file (NotFound); a
/// directory or another non-regular file, an unreadable file (with the OS's reason) or one larger
/// than `max_bytes` (Io).
[[nodiscard]] Result<std::string> ReadContentFile(const std::string& path,
                                                  std::size_t max_bytes = kMaxContentFileBytes);

/// A number field: what it is, its authored unit, its physical range, and the factor from the
/// authored unit to the stored one.
struct NumberSpec {
  const char* what = "value";  ///< the quantity, for messages ("radius")
  const char* unit = "";       ///< authored unit ("mm", "GPa"); "" for a ratio
  Real min = -1e300;           ///< smallest allowed value, in the authored unit
  Real max = 1e300;            ///< largest allowed value, in the authored unit
  bool min_open = false;       ///< min itself is not allowed
  bool max_open = false;       ///< max itself is not allowed
  Real scale = 1;              ///< stored = authored * scale (kMm stores metres from mm)
};

/// A whole-number field: what it is and its range. A JSON number with a fraction is refused.
struct IntegerSpec {
  const char* what = "value";
  std::int64_t min = INT64_MIN;
  std::int64_t max = INT64_MAX;
};

/// True when v is finite and inside the spec's range.
bool InRange(const NumberSpec& spec, Real v);
/// "radius 1e+308 mm is out of range [0.1, 25] mm": the reason for a value outside the range.
std::string OutOfRange(const NumberSpec& spec, Real v);
/// Shortest text that reads back to v ("0.1", "1e+308").
std::string FormatNumber(Real v);

enum class Need { Required, Optional };

class JsonReader;

/// A value in a parsed document, with its JSON path. Cheap to copy; valid while its JsonReader
/// lives. Fields of an object are read by key, elements of an array by index; an absent optional
/// field leaves `out` as it was (so defaults come from the descriptor's initialisers).
class JsonNode {
 public:
  JsonNode() = default;

  /// False for an absent optional field (and after a failed lookup).
  bool present() const { return v_ != nullptr; }
  const std::string& path() const { return path_; }
  bool IsObject() const;
  bool IsArray() const;
  bool IsNumber() const;
  bool IsString() const;
  /// Elements of an array or members of an object; 0 for any other value.
  std::size_t size() const;
  /// An object with this key.
  bool Has(const char* key) const;

  /// Records `reason` at this node's path (or at path.key) as the error; returns false.
  bool Fail(const std::string& reason) const;
  bool Fail(const char* key, const std::string& reason) const;

  /// This value is an object / an array with min_size..max_size elements ("must be an array").
  bool ExpectObject() const;
  bool ExpectArray(std::size_t min_size = 0, std::size_t max_size = SIZE_MAX) const;

  // fields of an object
  bool Number(const char* key, const NumberSpec& spec, Real& out, Need need = Need::Required) const;
  bool Integer(const char* key, const IntegerSpec& spec, std::int64_t& out, Need need = Need::Required) const;
  bool String(const char* key, std::string& out, Need need = Need::Required) const;
  bool Bool(const char* key, bool& out, Need need = Need::Required) const;
  /// A string that must be one of `names`: index of the match ("unknown WHAT 'x' (known: a, b)").
  bool Choice(const char* key, std::span<const char* const> names, const char* what, int& index,
              Need need = Need::Required) const;
  /// Choice() into an enum from (name, value) pairs.
  template <class E>
  bool Enum(const char* key, std::initializer_list<std::pair<const char*, E>> table, const char* what, E& out,
            Need need = Need::Required) const;
  /// The field itself, checked to be an object / an array; absent optional: !out.present().
  bool Object(const char* key, JsonNode& out, Need need = Need::Required) const;
  bool Array(const char* key, JsonNode& out, Need need = Need::Required, std::size_t min_size = 0,
             std::size_t max_size = SIZE_MAX) const;
  /// The field with no type check; !present() when absent (no error).
  JsonNode Get(const char* key) const;
  /// Refuses the first member whose key is not in `known` ("unknown field 'x' (known: a, b)").
  bool OnlyKeys(std::initializer_list<const char*> known) const;

  // elements of an array (i < size())
  JsonNode At(std::size_t i) const;
  bool Number(std::size_t i, const NumberSpec& spec, Real& out) const;
  bool String(std::size_t i, std::string& out) const;

  // this value itself
  bool AsNumber(const NumberSpec& spec, Real& out) const;
  bool AsString(std::string& out) const;

  /// The underlying value, for code inside sim that needs nlohmann (dumping an entry).
  const nlohmann::json& raw() const { return *v_; }

 private:
  friend class JsonReader;
  JsonNode(JsonReader* r, const nlohmann::json* v, std::string path) : r_(r), v_(v), path_(std::move(path)) {}
  bool Leaf(const nlohmann::json* v, const char* key, std::size_t index, const NumberSpec& spec, Real& out) const;
  std::string ChildPath(const char* key, std::size_t index) const;
  const nlohmann::json* Find(const char* key) const;

  JsonReader* r_ = nullptr;
  const nlohmann::json* v_ = nullptr;
  std::string path_;
};

/// A parsed content file and the first error met while reading it.
class JsonReader {
 public:
  /// Reads (ReadContentFile) and parses a file; `where` in messages is the path.
  [[nodiscard]] static Result<JsonReader> Load(const std::string& path);
  /// Parses text; `where` names its source in messages. A syntax error gives line and column.
  [[nodiscard]] static Result<JsonReader> Parse(const std::string& text, const std::string& where);

  JsonReader(JsonReader&&) noexcept;
  JsonReader& operator=(JsonReader&&) noexcept;
  ~JsonReader();

  /// The top-level value, path "$".
  JsonNode Root();
  const std::string& where() const;
  bool failed() const;
  /// The first error: "where: path: reason" (ErrorCode::Invalid).
  Error error() const;
  /// Records "where: path: reason" unless an error is already recorded; returns false.
  bool Fail(const std::string& path, const std::string& reason);

 private:
  struct Impl;
  JsonReader();
  std::unique_ptr<Impl> impl_;
};

template <class E>
bool JsonNode::Enum(const char* key, std::initializer_list<std::pair<const char*, E>> table, const char* what,
                    E& out, Need need) const {
  const char* names[32];
  std::size_t n = 0;
  for (const auto& [name, value] : table)
    if (n < 32) names[n++] = name;
  int index = -1;
  if (!Choice(key, std::span<const char* const>(names, n), what, index, need)) return false;
  if (index >= 0) out = (table.begin() + index)->second;
  return true;
}

}  // namespace sim
