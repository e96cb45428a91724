// The content-file reader (sim/src/json_reader.cpp): file checks, the parse's located refusals,
// and one message format for every getter, "file: $.path: reason".
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "sim/anatomy.h"
#include "sim/device.h"
#include "sim/json_reader.h"

using namespace sim;

namespace {

// the error of parsing `text`, or "(accepted)"
std::string ParseError(const std::string& text) {
  auto r = JsonReader::Parse(text, "f.json");
  return r ? std::string("(accepted)") : r.error().message;
}

// the reader's error after `read` ran on the document's root
template <class F>
std::string ReadError(const std::string& text, F&& read) {
  auto r = JsonReader::Parse(text, "f.json");
  if (!r) return "parse: " + r.error().message;
  const bool ok = read(r->Root());
  EXPECT_EQ(ok, !r->failed());
  return ok ? std::string("(accepted)") : r->error().message;
}

constexpr NumberSpec kRadius{.what = "radius", .unit = "mm", .min = 0.1, .max = 25};

}  // namespace

TEST(JsonReader, ReadsTypedFieldsAndKeepsDefaultsOfAbsentOnes) {
  auto r = JsonReader::Parse(R"({"r": 2.5, "n": 16, "s": "x", "b": true, "k": "two", "a": [1, 2]})", "f.json");
  ASSERT_TRUE(r) << r.error().message;
  const JsonNode root = r->Root();
  Real radius = 0, absent = 7;
  std::int64_t n = 0;
  std::string s;
  bool b = false;
  enum class K { One, Two } k = K::One;
  JsonNode a;
  EXPECT_TRUE(root.Number("r", kRadius, radius));
  EXPECT_TRUE(root.Number("missing", kRadius, absent, Need::Optional));
  EXPECT_TRUE(root.Integer("n", {.what = "count", .min = 2, .max = 64}, n));
  EXPECT_TRUE(root.String("s", s));
  EXPECT_TRUE(root.Bool("b", b));
  EXPECT_TRUE(root.Enum("k", {{"one", K::One}, {"two", K::Two}}, "kind", k));
  EXPECT_TRUE(root.Array("a", a, Need::Required, 2, 2));
  EXPECT_FALSE(r->failed());
  EXPECT_EQ(radius, 2.5);
  EXPECT_EQ(absent, 7);
  EXPECT_EQ(n, 16);
  EXPECT_EQ(s, "x");
  EXPECT_TRUE(b);
  EXPECT_EQ(k, K::Two);
  EXPECT_EQ(a.path(), "$.a");
  // unit conversion: authored mm, stored m, range checked as authored
  Real metres = 0;
  EXPECT_TRUE(root.Number("r", {.what = "radius", .unit = "mm", .min = 0.1, .max = 25, .scale = kMm}, metres));
  EXPECT_DOUBLE_EQ(metres, 2.5e-3);
}

TEST(JsonReader, EveryRefusalHasFilePathAndReason) {
  const std::string doc = R"({"r": 30, "s": 3, "b": "yes", "n": 16.5, "m": 70, "k": "three", "a": [1], "o": [],
                              "list": [{"x": 1}, {"x": "one"}], "odd key": 1})";
  auto err = [&](auto read) { return ReadError(doc, read); };
  EXPECT_EQ(err([](JsonNode n) { Real v; return n.Number("r", kRadius, v); }),
            "f.json: $.r: radius 30 mm is out of range [0.1, 25] mm");
  EXPECT_EQ(err([](JsonNode n) { Real v; return n.Number("nope", kRadius, v); }), "f.json: $.nope: missing required field");
  EXPECT_EQ(err([](JsonNode n) { std::string v; return n.String("s", v); }), "f.json: $.s: must be a string, not a number");
  EXPECT_EQ(err([](JsonNode n) { bool v; return n.Bool("b", v); }), "f.json: $.b: must be true or false, not a string");
  EXPECT_EQ(err([](JsonNode n) { std::int64_t v; return n.Integer("n", {.what = "wire count"}, v); }),
            "f.json: $.n: wire count 16.5 must be a whole number");
  EXPECT_EQ(err([](JsonNode n) { std::int64_t v; return n.Integer("m", {.what = "wire count", .min = 2, .max = 64}, v); }),
            "f.json: $.m: wire count 70 is out of range [2, 64]");
  EXPECT_EQ(err([](JsonNode n) {
              int v = 0;
              return n.Enum("k", {{"one", 1}, {"two", 2}}, "kind", v);
            }),
            "f.json: $.k: unknown kind 'three' (known: one, two)");
  EXPECT_EQ(err([](JsonNode n) { JsonNode a; return n.Array("a", a, Need::Required, 4, 4); }),
            "f.json: $.a: must have 4 elements, has 1");
  EXPECT_EQ(err([](JsonNode n) { JsonNode a; return n.Array("a", a, Need::Required, 2); }),
            "f.json: $.a: must have at least 2 elements, has 1");
  EXPECT_EQ(err([](JsonNode n) { JsonNode o; return n.Object("o", o); }), "f.json: $.o: must be an object, not an array");
  EXPECT_EQ(err([](JsonNode n) {
              JsonNode list;
              Real x = 0;
              if (!n.Array("list", list)) return false;
              for (size_t i = 0; i < list.size(); ++i)
                if (!list.At(i).Number("x", {.what = "x"}, x)) return false;
              return true;
            }),
            "f.json: $.list[1].x: must be a number, not a string");
  EXPECT_EQ(err([](JsonNode n) { return n.OnlyKeys({"r", "s", "b", "n", "m", "k", "a", "o", "list"}); }),
            "f.json: $['odd key']: unknown field 'odd key' (known: r, s, b, n, m, k, a, o, list)");
}

TEST(JsonReader, NumberTypeErrorNamesWhatItGot) {
  EXPECT_EQ(ReadError(R"({"s": "3"})", [](JsonNode n) { Real v; return n.Number("s", kRadius, v); }),
            "f.json: $.s: must be a number, not a string");
  EXPECT_EQ(ReadError(R"({"p": [1, null]})", [](JsonNode n) { Real v; return n.Get("p").Number(1, kRadius, v); }),
            "f.json: $.p[1]: must be a number, not null");
}

TEST(JsonReader, TheFirstErrorWins) {
  auto r = JsonReader::Parse(R"({"a": "x", "b": "y"})", "f.json");
  ASSERT_TRUE(r);
  Real v = 0;
  EXPECT_FALSE(r->Root().Number("a", kRadius, v));
  EXPECT_FALSE(r->Root().Number("b", kRadius, v));
  std::string s;
  EXPECT_FALSE(r->Root().String("b", s)) << "a getter after an error does not read on";
  EXPECT_EQ(r->error().message, "f.json: $.a: must be a number, not a string");
}

TEST(JsonReader, RangesOpenAndClosed) {
  const NumberSpec open{.what = "p", .unit = "%", .min = 0, .max = 100, .min_open = true, .max_open = true};
  EXPECT_FALSE(InRange(open, 0));
  EXPECT_FALSE(InRange(open, 100));
  EXPECT_TRUE(InRange(open, 1e-12));
  EXPECT_EQ(OutOfRange(open, 100), "p 100 % is out of range (0, 100) %");
  const NumberSpec closed{.what = "q", .min = -1, .max = 1};
  EXPECT_TRUE(InRange(closed, -1));
  EXPECT_TRUE(InRange(closed, 1));
  EXPECT_FALSE(InRange(closed, 1.0000000000000002));
  EXPECT_FALSE(InRange(NumberSpec{}, std::numeric_limits<Real>::infinity()));
  EXPECT_FALSE(InRange(NumberSpec{}, std::numeric_limits<Real>::quiet_NaN()));
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(1e308), "1e+308");
  EXPECT_EQ(FormatNumber(0.1 + 0.2), "0.30000000000000004");
}

TEST(JsonReader, NumbersPastDoubleRangeAreRefusedWhereTheyAre) {
  EXPECT_EQ(ParseError("{\"a\": [1, {\"b\": 1e400}]}"),
            "f.json: $.a[1].b: the number 1e400 is beyond the range of a double (about 1.8e308), at line 1, column 17");
  EXPECT_EQ(ParseError("{\"a\": 1,\n \"c\": [0, -1e999]}"),
            "f.json: $.c[1]: the number -1e999 is beyond the range of a double (about 1.8e308), at line 2, column 11");
  const std::string digits(400, '1');
  const std::string e = ParseError("[" + digits + "]");
  EXPECT_EQ(e, "f.json: $[0]: the number " + digits.substr(0, 40) +
                   "... (400 characters) is beyond the range of a double (about 1.8e308), at line 1, column 2");
  // below double range is a finite 0, which the field's range judges
  EXPECT_EQ(ReadError("{\"r\": 1e-400}", [](JsonNode n) { Real v; return n.Number("r", kRadius, v); }),
            "f.json: $.r: radius 0 mm is out of range [0.1, 25] mm");
}

TEST(JsonReader, SyntaxErrorsGiveLineColumnAndPathWithoutEchoingHugeTokens) {
  const std::string e = ParseError("{\"a\": {\"b\": [1, 2,\n ]}}");
  EXPECT_EQ(e.rfind("f.json: $.a.b[2]: not valid JSON: parse error at line 2, column 2", 0), 0u) << e;
  const std::string token(1 << 20, 'x');
  const std::string big = ParseError("{\"a\": " + token + "}");
  EXPECT_LT(big.size(), 400u) << big.substr(0, 400);
  EXPECT_NE(big.find("f.json: $.a: not valid JSON"), std::string::npos) << big.substr(0, 400);
  EXPECT_EQ(ParseError("{} {}").rfind("f.json: $: not valid JSON", 0), 0u);
  EXPECT_EQ(ParseError(""), "f.json: $: not valid JSON: the file is empty");
}

TEST(JsonReader, InvalidUtf8IsRefusedSoStringsAreValid) {
  const std::string e = ParseError("{\"name\": \"wire \xff\"}");
  EXPECT_EQ(e.rfind("f.json: $.name: not valid JSON", 0), 0u) << e;
  EXPECT_NE(e.find("UTF-8"), std::string::npos) << e;
}

TEST(JsonReader, FileChecks) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(testing::TempDir()) / "irsim_json_reader_test";
  fs::remove_all(dir);
  fs::create_directories(dir / "sub");
  const std::string file = (dir / "a.json").string();
  std::ofstream(file) << "{\"x\": 1}";
  EXPECT_TRUE(ReadContentFile(file).ok());
  EXPECT_TRUE(JsonReader::Load(file).ok());
  auto missing = ReadContentFile((dir / "nope.json").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::NotFound);
  EXPECT_EQ(missing.error().message, (dir / "nope.json").string() + ": no such file");
  auto folder = JsonReader::Load((dir / "sub").string());
  ASSERT_FALSE(folder.ok());
  EXPECT_EQ(folder.error().message, (dir / "sub").string() + ": is a directory, not a file");
  auto device = ReadContentFile("/dev/null");
  ASSERT_FALSE(device.ok());
  EXPECT_EQ(device.error().message, "/dev/null: is not a regular file");
  auto large = ReadContentFile(file, 4);
  ASSERT_FALSE(large.ok());
  EXPECT_EQ(large.error().message, file + ": is 8 bytes, more than the 4 a content file may have");
  fs::remove_all(dir);
}

TEST(JsonReader, BothLoadersGiveTheSameMessageForTheSameFault) {
  // a string where a number belongs, and a missing required field, in an anatomy and a device file
  auto anatomy = ParseAnatomyJson(R"({"name": "t", "segments": [{"name": "a", "parent": "", "flow_share": "all",
                                      "points_mm": [[0, 0, 0, 1], [0, 0, 1, 1]]}]})",
                                  "a.json");
  auto device = ParseDeviceFile(R"({"id": "w", "name": "w", "kind": "guidewire", "outer_diameter_mm": 0.36,
                                   "inner_diameter_mm": 0, "length_mm": 1800, "friction": "low"})",
                                "d.json");
  ASSERT_FALSE(anatomy.ok());
  ASSERT_FALSE(device.ok());
  EXPECT_EQ(anatomy.error().message, "a.json: $.segments[0].flow_share: must be a number, not a string");
  EXPECT_EQ(device.error().message, "d.json: $.friction: must be a number, not a string");
  auto anatomy2 = ParseAnatomyJson(R"({"segments": []})", "a.json");
  auto device2 = ParseDeviceFile(R"({"id": "w", "kind": "guidewire"})", "d.json");
  ASSERT_FALSE(anatomy2.ok());
  ASSERT_FALSE(device2.ok());
  EXPECT_EQ(anatomy2.error().message, "a.json: $.name: missing required field");
  EXPECT_EQ(device2.error().message, "d.json: $.name: missing required field");
}

// Issue 23: a document nested a million levels deep was refused with its whole path, 3 MB of
// "[0]"; it is refused at the depth limit with a path cut in the middle.
TEST(JsonReader, ADocumentNestedAMillionDeepIsRefusedShortly) {
  const std::string deep = std::string(1000000, '[') + std::string(1000000, ']');
  const std::string e = ParseError(deep);
  EXPECT_NE(e.find("f.json: $[0][0]"), std::string::npos) << e.substr(0, 300);
  EXPECT_NE(e.find("nested more than 256 levels deep"), std::string::npos) << e.substr(0, 300);
  EXPECT_LT(e.size(), 300u);
  std::string o;
  for (int i = 0; i < 100000; ++i) o += "{\"a\":";
  EXPECT_NE(ParseError(o).find("nested more than 256 levels deep"), std::string::npos);
  // 200 levels is a document (an unusual one)
  EXPECT_EQ(ParseError(std::string(200, '[') + std::string(200, ']')), "(accepted)");
}
