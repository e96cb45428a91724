#include "users_csv.h"

#include <sodium.h>

#include <algorithm>
#include <cctype>
#include <map>

#include "sim/script.h"  // QuoteToken

namespace assess {

namespace {

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// the fields of one line (RFC 4180 quoting within the line); false with `why` when a quote is unclosed
bool SplitLine(const std::string& line, std::vector<std::string>* fields, std::string* why) {
  fields->clear();
  size_t i = 0;
  for (;;) {
    std::string f;
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i < line.size() && line[i] == '"') {
      ++i;
      for (;; ++i) {
        if (i >= line.size()) {
          *why = "a quoted field is not closed on its line";
          return false;
        }
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            f += '"';
            ++i;
            continue;
          }
          ++i;
          break;
        }
        f += line[i];
      }
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i < line.size() && line[i] != ',') {
        *why = "text after a quoted field (a field is \"quoted\" whole or not at all)";
        return false;
      }
    } else {
      const size_t comma = line.find(',', i);
      f = Trim(line.substr(i, comma == std::string::npos ? std::string::npos : comma - i));
      i = comma == std::string::npos ? line.size() : comma;
    }
    fields->push_back(f);
    if (i >= line.size()) return true;
    ++i;  // the comma
  }
}

}  // namespace

std::vector<UserCsvRow> ParseUsersCsv(const std::string& text, std::vector<UserImportProblem>* problems) {
  std::vector<UserCsvRow> rows;
  std::map<std::string, int> first_line;  // name -> line it first appeared on
  bool seen_content = false;
  int line_no = 0;
  size_t at = 0;
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) at = 3;  // a spreadsheet's UTF-8 byte-order mark
  while (at < text.size()) {
    ++line_no;
    const size_t nl = text.find('\n', at);
    std::string line = text.substr(at, nl == std::string::npos ? std::string::npos : nl - at);
    at = nl == std::string::npos ? text.size() : nl + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (Trim(line).empty()) continue;
    auto refuse = [&](const std::string& why) { problems->push_back(UserImportProblem{line_no, why}); };
    std::vector<std::string> f;
    std::string why;
    if (!SplitLine(line, &f, &why)) {
      refuse(why);
      seen_content = true;
      continue;
    }
    if (!seen_content) {
      seen_content = true;
      if (f.size() == 3 && Lower(f[0]) == "name" && Lower(f[1]) == "role" && Lower(f[2]) == "cohort") continue;
    }
    if (f.size() < 3) {
      refuse("missing column: " + std::to_string(f.size()) + " of the 3 (name, role, cohort; an empty cohort is none)");
      continue;
    }
    if (f.size() > 3) {
      refuse(std::to_string(f.size()) + " columns; a row has 3 (name, role, cohort)");
      continue;
    }
    UserCsvRow r;
    r.line = line_no;
    r.name = f[0];
    r.cohort = f[2];
    if (r.name.empty()) {
      refuse("empty name");
      continue;
    }
    if (r.name.size() > 64) {
      refuse("name " + sim::QuoteToken(r.name) + " has " + std::to_string(r.name.size()) + " bytes (at most 64)");
      continue;
    }
    if (std::any_of(r.name.begin(), r.name.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; })) {
      refuse("name " + sim::QuoteToken(r.name) + " contains a control character");
      continue;
    }
    if (!ParseRole(Lower(f[1]), &r.role)) {
      refuse("unknown role " + sim::QuoteToken(f[1]) + " (trainee, instructor, director or admin)");
      continue;
    }
    if (!r.cohort.empty() && r.role != Role::Trainee && r.role != Role::Instructor) {
      refuse(std::string("a ") + RoleName(r.role) + " belongs to no cohort (only trainees and instructors do): leave " +
             sim::QuoteToken(r.cohort) + " out");
      continue;
    }
    if (auto [it, fresh] = first_line.emplace(r.name, line_no); !fresh) {
      refuse("duplicate name " + sim::QuoteToken(r.name) + " (also on line " + std::to_string(it->second) + ")");
      continue;
    }
    rows.push_back(std::move(r));
  }
  if (rows.empty() && problems->empty()) problems->push_back(UserImportProblem{0, "no users in the file"});
  return rows;
}

std::string MakeOneTimePassword() {
  static const char kAlphabet[] = "abcdefghjkmnpqrstuvwxyzABCDEFGHJKLMNPQRSTUVWXYZ23456789";
  constexpr uint32_t n = sizeof kAlphabet - 1;
  std::string pw;
  for (int i = 0; i < 14; ++i) pw += kAlphabet[randombytes_uniform(n)];
  return pw;
}

}  // namespace assess
