// The user's documents (README.md, CHANGELOG.md and docs/*.md): every relative link and image
// names a file of the repository, every #anchor a heading of its page, and no text points outside
// the repository or at an issue tracker (nor does any text file under docs/).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/scratch_files.h"

namespace fs = std::filesystem;

namespace {

const fs::path kRoot = HRSSM_SOURCE_DIR;

using hrssm::test_support::read_all;

std::vector<fs::path> documents() {
  std::vector<fs::path> docs{kRoot / "README.md", kRoot / "CHANGELOG.md"};
  for (const auto& e : fs::directory_iterator(kRoot / "docs"))
    if (e.path().extension() == ".md") docs.push_back(e.path());
  std::sort(docs.begin(), docs.end());
  return docs;
}

// The text outside fenced code blocks and inline code spans (links there are examples).
std::string prose(const std::string& text) {
  std::string out;
  bool fenced = false;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("```", 0) == 0) {
      fenced = !fenced;
      out += "\n";
      continue;
    }
    if (fenced) {
      out += "\n";
      continue;
    }
    out += std::regex_replace(line, std::regex("`[^`]*`"), "``") + "\n";
  }
  return out;
}

// GitHub's anchor of a heading: lower case, punctuation dropped, spaces to '-'.
std::string anchor_of(const std::string& heading) {
  std::string a;
  for (unsigned char c : heading) {
    if (std::isalnum(c) || c == '-' || c == '_' || c >= 0x80) a += static_cast<char>(std::tolower(c));
    else if (c == ' ') a += '-';
  }
  return a;
}

std::set<std::string> anchors(const fs::path& page) {
  std::set<std::string> out;
  std::istringstream in(read_all(page));
  bool fenced = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("```", 0) == 0) fenced = !fenced;
    if (fenced || line.empty() || line[0] != '#') continue;
    const size_t text = line.find_first_not_of('#');
    if (text == std::string::npos) continue;
    std::string heading = line.substr(text);
    heading.erase(0, heading.find_first_not_of(' '));
    std::string base = anchor_of(heading), a = base;
    for (int n = 1; out.count(a); ++n) a = base + "-" + std::to_string(n);  // repeated headings
    out.insert(a);
  }
  return out;
}

// Every link target of a page: [text](target) and <img src="target">.
std::vector<std::string> link_targets(const std::string& text) {
  std::vector<std::string> out;
  const std::string body = prose(text);
  static const std::regex md(R"(\]\(([^)\s]+)(\s+"[^"]*")?\))"), img(R"(<img[^>]*\ssrc="([^"]+)\")");
  for (const auto* re : {&md, &img})
    for (std::sregex_iterator it(body.begin(), body.end(), *re), end; it != end; ++it) out.push_back((*it)[1].str());
  return out;
}

bool is_external(const std::string& target) {
  return target.rfind("http://", 0) == 0 || target.rfind("https://", 0) == 0 || target.rfind("mailto:", 0) == 0;
}

// What is wrong with one link of `page` ("" when it resolves).
std::string broken(const fs::path& page, const std::string& target) {
  if (is_external(target)) return "";
  const size_t hash = target.find('#');
  const std::string file = target.substr(0, hash);
  const fs::path resolved = file.empty() ? page : (page.parent_path() / file).lexically_normal();
  const std::string rel = resolved.lexically_relative(kRoot).string();
  if (rel.rfind("..", 0) == 0) return "points outside the repository";
  if (!fs::exists(resolved)) return "no such file";
  if (hash == std::string::npos || resolved.extension() != ".md") return "";
  return anchors(resolved).count(target.substr(hash + 1)) ? "" : "no such heading";
}

TEST(Docs, EveryRelativeLinkResolves) {
  int links = 0;
  for (const auto& page : documents()) {
    for (const auto& target : link_targets(read_all(page))) {
      ++links;
      const std::string why = broken(page, target);
      EXPECT_EQ(why, "") << page.lexically_relative(kRoot).string() << ": link '" << target << "'";
    }
  }
  EXPECT_GT(links, 20);  // the scan found the links at all
}

// The pages, and every text file committed under docs/ (run records and reports included): a
// user has neither this machine's folders nor its media.
std::vector<fs::path> text_files() {
  static const std::set<std::string> kText = {".md", ".json", ".jsonl", ".yaml", ".csv", ".html", ".tex"};
  std::vector<fs::path> files{kRoot / "README.md", kRoot / "CHANGELOG.md"};
  for (const auto& e : fs::recursive_directory_iterator(kRoot / "docs"))
    if (e.is_regular_file() && kText.count(e.path().extension().string())) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(Docs, NoPathOutsideTheRepositoryOrTrackerNumber) {
  static const std::regex outside(R"(\.\./shared|/work/|/tmp/|[Ii]ssue [0-9]|[Ss]ession [0-9])");
  const auto files = text_files();
  EXPECT_GT(files.size(), documents().size());  // the run records were found too
  for (const auto& page : files) {
    std::istringstream in(read_all(page));
    int n = 0;
    for (std::string line; std::getline(in, line);) {
      ++n;
      EXPECT_FALSE(std::regex_search(line, outside)) << page.lexically_relative(kRoot).string() << ":" << n << ": " << line;
    }
  }
}

TEST(Docs, ReadmeStaysShort) {
  const std::string readme = read_all(kRoot / "README.md");
  EXPECT_LE(std::count(readme.begin(), readme.end(), '\n'), 420);
}

// The checks themselves: a missing file, a missing heading and an outside path are caught.
TEST(Docs, CheckerCatchesBrokenLinks) {
  const fs::path readme = kRoot / "README.md";
  EXPECT_EQ(broken(readme, "docs/no-such-page.md"), "no such file");
  EXPECT_EQ(broken(readme, "#no-such-heading"), "no such heading");
  EXPECT_EQ(broken(readme, "../outside.md"), "points outside the repository");
  EXPECT_EQ(broken(readme, "LICENSE"), "");
  EXPECT_EQ(anchor_of("Reliability: exit codes, crashes, bad input"), "reliability-exit-codes-crashes-bad-input");
  const auto found = link_targets("see [a](x.md#y) and `[b](code.md)`\n```\n[c](fenced.md)\n```\n<img src=\"p.png\">");
  EXPECT_EQ(found, (std::vector<std::string>{"x.md#y", "p.png"}));
}

}  // namespace
