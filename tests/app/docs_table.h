// The exercise table of docs/exercises.md ("## The exercise table"), read back so the tests that
// make its figures can hold it to them (issue 28: "the exercise table in docs/ comes from the
// tests"): one row per curriculum exercise, "| ID (vN) | EXPERT | NOVICE SCORE (why), ... |
// KIND SCORE (why); ... |". The runs' own figures are their gtest properties; what is checked here
// is that the row is there, of the exercise's version, naming every script and only those, and
// (ExpectExpertFigure, called by the expert's case) that the expert's figure is its run's.
#pragma once

#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace docstable {

struct Row {
  int line = 0;  ///< 1-based, in docs/exercises.md
  int version = 0;
  std::string expert;                          ///< the expert's figure as written ("100", "98.4")
  std::map<std::string, std::string> novices;  ///< REASON -> figure
  std::map<std::string, std::string> gaming;   ///< KIND -> figure
};

/// A score as the table writes it: one decimal, a trailing ".0" dropped ("100", "98.4").
inline std::string Figure(double score) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", score);
  std::string s = b;
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
  return s;
}

// "NAME SCORE (why, with, commas)" entries separated by `sep` outside parentheses -> NAME -> SCORE
inline std::map<std::string, std::string> Entries(const std::string& cell, char sep) {
  std::map<std::string, std::string> out;
  std::vector<std::string> parts(1);
  int depth = 0;
  for (char c : cell) {
    if (c == '(') ++depth;
    else if (c == ')') --depth;
    else if (depth == 0 && c == sep) parts.emplace_back();
    else if (depth == 0) parts.back() += c;
  }
  for (const std::string& p : parts) {
    std::istringstream in(p);
    std::string name, figure;
    if (in >> name >> figure) out[name] = figure;
  }
  return out;
}

/// The rows of the table in `text` (docs/exercises.md), by exercise id.
inline std::map<std::string, Row> Read(const std::string& text) {
  std::map<std::string, Row> rows;
  static const std::regex row(R"(^\| ([a-z0-9-]+) \(v(\d+)\) \| ([^|]*) \| ([^|]*) \| ([^|]*) \|\s*$)");
  std::istringstream in(text);
  bool in_table = false;
  int n = 0;
  for (std::string l; std::getline(in, l);) {
    ++n;
    if (l.rfind("## ", 0) == 0) in_table = l == "## The exercise table";
    std::smatch m;
    if (!in_table || !std::regex_match(l, m, row)) continue;
    Row r;
    r.line = n;
    r.version = std::stoi(m[2]);
    std::istringstream e(m[3].str());
    e >> r.expert;
    r.novices = Entries(m[4], ',');
    r.gaming = Entries(m[5], ';');
    rows[m[1]] = r;
  }
  return rows;
}

inline std::map<std::string, Row> ReadShipped() {
  std::ifstream f(std::string(IRSIM_SOURCE_DIR) + "/docs/exercises.md", std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return Read(s.str());
}

/// What one exercise's row gets wrong: missing, of another version, a script left out or one
/// that is not there; each "docs/exercises.md:LINE: what".
inline std::vector<std::string> Problems(const std::map<std::string, Row>& rows, const std::string& id, int version,
                                         const std::vector<std::string>& reasons, const std::vector<std::string>& kinds) {
  std::vector<std::string> bad;
  auto it = rows.find(id);
  if (it == rows.end()) return {"docs/exercises.md: the exercise table has no row '| " + id + " (v" + std::to_string(version) + ") | ...'"};
  const Row& r = it->second;
  const std::string at = "docs/exercises.md:" + std::to_string(r.line) + ": " + id + ": ";
  if (r.version != version) bad.push_back(at + "the row is of v" + std::to_string(r.version) + ", the exercise is v" + std::to_string(version));
  auto compare = [&](const std::map<std::string, std::string>& named, const std::vector<std::string>& files, const char* what) {
    const std::set<std::string> have(files.begin(), files.end());
    for (const std::string& f : have)
      if (!named.count(f)) bad.push_back(at + "the " + what + " script '" + f + "' is not in the row");
    for (const auto& [name, figure] : named)
      if (!have.count(name)) bad.push_back(at + "the row names a " + what + " script '" + name + "' that is not shipped");
  };
  compare(r.novices, reasons, "novice");
  compare(r.gaming, kinds, "gaming");
  return bad;
}

/// The check the expert's ctest case makes on its run (ShippedExpert, exercise_scripts_test.cpp):
/// the exercise's row, where it has one, gives the run's score as its expert figure.
inline void ExpectExpertFigure(const std::string& id, double score) {
  const std::string figure = Figure(score);
  if (const auto rows = ReadShipped(); rows.count(id)) {
    EXPECT_EQ(rows.at(id).expert, figure) << "docs/exercises.md:" << rows.at(id).line << ": " << id << "'s expert scores "
                                          << figure << " in this run: write that in its row";
  }
}

}  // namespace docstable
