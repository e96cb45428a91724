// The documentation is checked like code: every relative link in the README and docs/ leads to
// a file that exists; every `irsim` command in a code block is one the program knows (its
// `--help` is run, and the subcommand and each --option must appear in that help); every
// citation in the code and the docs ([n], DOMAIN.md §n) resolves in docs/bibliography.md.
// The checks run on the real tree and, first, on made-up pages that must fail them.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "files.h"

namespace fs = std::filesystem;

namespace {

const fs::path kRoot = IRSIM_SOURCE_DIR;

std::string Slurp(const fs::path& p) { return simtest::ReadFile(p.string()); }

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// the README and every page under docs/
std::vector<fs::path> Pages() {
  std::vector<fs::path> pages = {kRoot / "README.md"};
  for (const auto& e : fs::directory_iterator(kRoot / "docs"))
    if (e.path().extension() == ".md") pages.push_back(e.path());
  return pages;
}

// the pages docs/README.md lists under "## Coming" ("- `NAME.md`: ..."): being written by work
// not merged yet; a link to one is accepted while it is missing and resolves once it lands
std::set<std::string> ComingPages() {
  std::set<std::string> out;
  bool in = false;
  static const std::regex item(R"(^- `([A-Za-z0-9_.-]+\.md)`)");
  for (const std::string& l : Lines(Slurp(kRoot / "docs/README.md"))) {
    if (l.rfind("## ", 0) == 0) in = l == "## Coming";
    std::smatch m;
    if (in && std::regex_search(l, m, item)) out.insert(m[1]);
  }
  return out;
}

std::string Relative(const fs::path& p) { return p.lexically_relative(kRoot).string(); }

// "where: what" for each relative link in `text` (a page at `page`) whose target is missing
// (a page of docs/ on the coming list excepted)
std::vector<std::string> BrokenLinks(const fs::path& page, const std::string& text,
                                     const std::set<std::string>& coming = {}) {
  std::vector<std::string> bad;
  static const std::regex link(R"(\]\(([^)\s]+)\))");
  const std::vector<std::string> lines = Lines(text);
  for (size_t i = 0; i < lines.size(); ++i) {
    for (std::sregex_iterator m(lines[i].begin(), lines[i].end(), link), end; m != end; ++m) {
      std::string target = (*m)[1];
      if (target.rfind("http://", 0) == 0 || target.rfind("https://", 0) == 0 || target.rfind("mailto:", 0) == 0 ||
          target[0] == '#')
        continue;
      if (const size_t hash = target.find('#'); hash != std::string::npos) target.resize(hash);
      const fs::path file = (page.parent_path() / target).lexically_normal();
      if (fs::exists(file)) continue;
      if (file.parent_path() == (kRoot / "docs").lexically_normal() && coming.count(file.filename().string())) continue;
      bad.push_back(Relative(page) + ":" + std::to_string(i + 1) + ": no file " + target);
    }
  }
  return bad;
}

// one `irsim ...` invocation found in a code block
struct Invocation {
  std::string where;                 // page:line
  std::string command, sub;          // "anatomy", "export" (sub empty when the next word is not one)
  std::vector<std::string> options;  // "--json", ...
};

std::vector<std::string> Tokens(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  char quote = 0;
  for (char c : s) {
    if (quote) {
      if (c == quote) quote = 0;
      else cur += c;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == ' ' || c == '\t') {
      if (!cur.empty()) out.push_back(cur), cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// every irsim invocation in the page's fenced code blocks: a line (joined over trailing
// backslashes) whose command, or a pipeline stage of it, starts with irsim or build/app/irsim
std::vector<Invocation> Invocations(const std::string& name, const std::string& text) {
  std::vector<Invocation> out;
  const std::vector<std::string> lines = Lines(text);
  bool in_code = false;
  static const std::regex lowercase_word("[a-z][a-z-]*");
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind("```", 0) == 0) {
      in_code = !in_code;
      continue;
    }
    if (!in_code) continue;
    const size_t first = i;
    std::string line = lines[i];
    while (!line.empty() && line.back() == '\\' && i + 1 < lines.size()) line.pop_back(), line += lines[++i];
    if (const size_t hash = line.find(" #"); hash != std::string::npos) line.resize(hash);
    std::vector<std::string> stages;
    for (size_t at = 0;;) {
      const size_t bar = line.find('|', at);
      stages.push_back(line.substr(at, bar == std::string::npos ? std::string::npos : bar - at));
      if (bar == std::string::npos) break;
      at = bar + 1;
    }
    for (const std::string& stage : stages) {
      std::vector<std::string> t = Tokens(stage);
      if (t.empty() || (t[0] != "irsim" && t[0] != "build/app/irsim")) continue;
      Invocation inv;
      inv.where = name + ":" + std::to_string(first + 1);
      size_t k = 1;
      while (k + 1 < t.size() && t[k] == "--content") k += 2;  // the global option
      if (k >= t.size()) continue;                               // `irsim --help`
      inv.command = t[k++];
      if (inv.command.rfind("--", 0) == 0) continue;
      if (k < t.size() && std::regex_match(t[k], lowercase_word)) inv.sub = t[k];
      for (; k < t.size(); ++k)
        if (t[k].rfind("--", 0) == 0) inv.options.push_back(t[k].substr(0, t[k].find('=')));
      out.push_back(inv);
    }
  }
  return out;
}

struct Help {
  int code = -1;
  std::string text;
};

Help RunHelp(const std::string& command) {
  static std::map<std::string, Help> cache;
  if (auto it = cache.find(command); it != cache.end()) return it->second;
  Help h;
  const std::string cmd = std::string(IRSIM_EXE) + " '" + command + "' --help 2>&1";
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[4096];
    for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) h.text.append(buf, n);
    const int st = pclose(p);
    h.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  return cache[command] = h;
}

bool HasWord(const std::string& text, const std::string& word) {
  for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) {
    const bool left = at == 0 || !(std::isalnum(static_cast<unsigned char>(text[at - 1])) || text[at - 1] == '-');
    const size_t e = at + word.size();
    const bool right = e == text.size() || !(std::isalnum(static_cast<unsigned char>(text[e])) || text[e] == '-' || text[e] == '_');
    if (left && right) return true;
  }
  return false;
}

// what is wrong with each invocation: a command irsim does not know, a subcommand its help does
// not list (when its usage has subcommands), an option its help does not name
std::vector<std::string> UnknownCommands(const std::vector<Invocation>& invs) {
  std::vector<std::string> bad;
  for (const Invocation& inv : invs) {
    const Help h = RunHelp(inv.command);
    if (h.code != 0 || h.text.empty()) {
      bad.push_back(inv.where + ": irsim " + inv.command + " --help exits " + std::to_string(h.code) + ": " + h.text);
      continue;
    }
    // subcommands: the usage writes "irsim COMMAND word"
    const std::regex has_subs("irsim " + inv.command + " [a-z]");
    if (!inv.sub.empty() && std::regex_search(h.text, has_subs) && !HasWord(h.text, inv.sub))
      bad.push_back(inv.where + ": irsim " + inv.command + " has no subcommand '" + inv.sub + "'");
    for (const std::string& o : inv.options)
      if (o != "--help" && !HasWord(h.text, o))
        bad.push_back(inv.where + ": irsim " + inv.command + " --help does not name " + o);
  }
  return bad;
}

// the numbered sources and the sections (§n) of the bibliography
struct Bibliography {
  std::set<int> sources, sections;
};

Bibliography ReadBibliography() {
  Bibliography b;
  static const std::regex source(R"(^- \[(\d+)\] )"), section(R"(^## §(\d+) )");
  for (const std::string& l : Lines(Slurp(kRoot / "docs/bibliography.md"))) {
    std::smatch m;
    if (std::regex_search(l, m, source)) b.sources.insert(std::stoi(m[1]));
    if (std::regex_search(l, m, section)) b.sections.insert(std::stoi(m[1]));
  }
  return b;
}

// citations in one file's text: in C++ only its comments, in JSON only its strings, in
// Markdown outside code blocks and not link text; "[12]" (a source) and "DOMAIN.md §3"
void Citations(const fs::path& p, const std::string& text, std::vector<std::pair<std::string, int>>& sources,
               std::vector<std::pair<std::string, int>>& sections) {
  static const std::regex cite(R"((^|[\s(,;\]])\[(\d{1,3})\](?!\())"), domain(R"(DOMAIN\.md §(\d+))");
  const std::string ext = p.extension().string();
  const std::vector<std::string> lines = Lines(text);
  bool in_code = false;
  for (size_t i = 0; i < lines.size(); ++i) {
    std::string scan = lines[i];
    if (ext == ".md") {
      if (scan.rfind("```", 0) == 0) in_code = !in_code;
      if (in_code) continue;
      if (p.filename() == "bibliography.md" && scan.rfind("- [", 0) == 0) continue;  // the list itself
    } else if (ext == ".cpp" || ext == ".h") {
      const size_t c = scan.find("//");
      if (c == std::string::npos) continue;
      scan = scan.substr(c);
    } else if (ext == ".json") {
      std::string strings;
      for (size_t at = 0; (at = scan.find('"', at)) != std::string::npos;) {
        size_t e = at + 1;
        while (e < scan.size() && scan[e] != '"') e += scan[e] == '\\' ? 2 : 1;
        strings += scan.substr(at + 1, e - at - 1) + " ";
        at = e + 1;
      }
      scan = strings;
    }
    const std::string where = Relative(p) + ":" + std::to_string(i + 1);
    for (std::sregex_iterator m(scan.begin(), scan.end(), cite), end; m != end; ++m)
      sources.emplace_back(where, std::stoi((*m)[2]));
    for (std::sregex_iterator m(scan.begin(), scan.end(), domain), end; m != end; ++m)
      sections.emplace_back(where, std::stoi((*m)[1]));
  }
}

}  // namespace

// the checks fail on what they are for (a made-up page)
TEST(Docs, TheChecksFailOnABadPage) {
  const std::string page =
      "see [the rod](physics.md) and [nothing](no-such-page.md)\n"
      "```sh\n"
      "irsim anatomy list\n"
      "irsim no-such-command --flag\n"
      "irsim anatomy explode pci_standard\n"
      "echo pw | irsim attempts list --no-such-option --as x\n"
      "```\n";
  const std::vector<std::string> links = BrokenLinks(kRoot / "docs/made_up.md", page);
  ASSERT_EQ(links.size(), 1u);
  EXPECT_NE(links[0].find("no-such-page.md"), std::string::npos);
  EXPECT_TRUE(BrokenLinks(kRoot / "docs/made_up.md", page, {"no-such-page.md"}).empty());  // coming
  EXPECT_EQ(BrokenLinks(kRoot / "README.md", page, {"no-such-page.md"}).size(), 2u);       // not in docs/
  const std::vector<Invocation> invs = Invocations("made_up.md", page);
  ASSERT_EQ(invs.size(), 4u);
  const std::vector<std::string> bad = UnknownCommands(invs);
  ASSERT_EQ(bad.size(), 3u) << ::testing::PrintToString(bad);
  EXPECT_NE(bad[0].find("no-such-command"), std::string::npos);
  EXPECT_NE(bad[1].find("explode"), std::string::npos);
  EXPECT_NE(bad[2].find("--no-such-option"), std::string::npos);
  std::vector<std::pair<std::string, int>> sources, sections;
  Citations("x.cpp", "int a[3];  /" "/ after Murray [1], see [999] and DOMAIN.md §77\n", sources, sections);
  ASSERT_EQ(sources.size(), 2u);
  EXPECT_EQ(sources[1].second, 999);
  ASSERT_EQ(sections.size(), 1u);
  EXPECT_EQ(sections[0].second, 77);
}

TEST(Docs, EveryRelativeLinkLeadsToAFile) {
  // a listed page that has landed is simply linked (its entry is then stale, not wrong: the pages
  // land from other branches, so the check must not fail the merge that brings one)
  const std::set<std::string> coming = ComingPages();
  int links = 0;
  for (const fs::path& p : Pages()) {
    const std::string text = Slurp(p);
    for (const std::string& b : BrokenLinks(p, text, coming)) ADD_FAILURE() << b;
    for (size_t at = text.find("]("); at != std::string::npos; at = text.find("](", at + 1)) ++links;
  }
  EXPECT_GT(links, 20);
  RecordProperty("links", links);
}

TEST(Docs, EveryIrsimCommandInACodeBlockIsKnown) {
  size_t n = 0;
  for (const fs::path& p : Pages()) {
    const std::vector<Invocation> invs = Invocations(Relative(p), Slurp(p));
    n += invs.size();
    for (const std::string& b : UnknownCommands(invs)) ADD_FAILURE() << b;
  }
  EXPECT_GT(n, 20u);
  RecordProperty("commands", static_cast<int>(n));
}

// every [n] and DOMAIN.md §n in the code, the content and the docs is in the bibliography
TEST(Docs, EveryCitationResolvesInTheBibliography) {
  const Bibliography b = ReadBibliography();
  ASSERT_GT(b.sources.size(), 100u);
  ASSERT_EQ(b.sections.size(), 12u);
  std::vector<std::pair<std::string, int>> sources, sections;
  for (const char* dir : {"sim", "assessment", "curricula", "app", "content", "tests", "docs"})
    for (const auto& e : fs::recursive_directory_iterator(kRoot / dir)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".cpp" || ext == ".h" || ext == ".json" || ext == ".md"))
        Citations(e.path(), Slurp(e.path()), sources, sections);
    }
  Citations(kRoot / "README.md", Slurp(kRoot / "README.md"), sources, sections);
  for (const auto& [where, n] : sources)
    if (!b.sources.count(n)) ADD_FAILURE() << where << ": [" << n << "] is not in docs/bibliography.md";
  for (const auto& [where, n] : sections)
    if (!b.sections.count(n)) ADD_FAILURE() << where << ": DOMAIN.md §" << n << " is not a section of docs/bibliography.md";
  EXPECT_GT(sources.size(), 20u);
  RecordProperty("citations", static_cast<int>(sources.size() + sections.size()));
}
