// The repository's own promises: the figures the README and docs/ show are committed, and only
// those (results/ stays small: .gitignore lists them, scripts/reproduce.sh draws the rest); every
// committed result is JSON (no NaN or Infinity, which Python's writer and Google Benchmark's
// emit unless told not to).
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

const fs::path kSource = fs::path(__FILE__).parent_path().parent_path();

std::string text_of(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The results/figures/... .png paths a Markdown file shows.
void add_cited(const fs::path& markdown, std::set<std::string>& cited) {
  static const std::regex kFigure(R"(results/figures/[A-Za-z0-9_/]+\.png)");
  const std::string text = text_of(markdown);
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kFigure);
       it != std::sregex_iterator(); ++it) {
    cited.insert(it->str());
  }
}

TEST(Repository, CommittedFiguresAreTheCitedOnes) {
  std::set<std::string> cited;
  add_cited(kSource / "README.md", cited);
  for (const auto& entry : fs::directory_iterator(kSource / "docs")) {
    if (entry.path().extension() == ".md") add_cited(entry.path(), cited);
  }
  ASSERT_FALSE(cited.empty());

  std::set<std::string> kept;  // the `!/results/figures/....png` exceptions of .gitignore
  std::istringstream lines(text_of(kSource / ".gitignore"));
  const std::string prefix = "!/results/figures/";
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(prefix, 0) == 0 && line.size() > 4 && line.substr(line.size() - 4) == ".png") {
      kept.insert(line.substr(2));
    }
  }
  EXPECT_EQ(kept, cited) << "the figures .gitignore keeps must be those README.md and docs/ show";
  for (const std::string& figure : cited) {
    EXPECT_TRUE(fs::is_regular_file(kSource / figure)) << figure << " is shown but missing";
  }
}

TEST(Repository, EveryCommittedResultIsJson) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(kSource / "results")) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    EXPECT_TRUE(nlohmann::json::accept(text_of(entry.path()))) << entry.path();
  }
  EXPECT_GT(files, 10);
}

}  // namespace
