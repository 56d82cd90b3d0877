// `geodesic list` and the committed reference: docs/reference.md is byte for byte what
// `geodesic list --markdown` prints (so the documentation cannot drift from the registrations and
// experiments/reference.cc), the text form lists the same parts wrapped to the terminal, and
// every status core/status.cc names is documented.

#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/cli_test_support.h"

namespace {

namespace fs = std::filesystem;
using geo::cli_test::CliRun;
using geo::cli_test::lines_of;
using geo::cli_test::read_text;
using geo::cli_test::run_geodesic;
using geo::cli_test::TempDir;

/// `geodesic <args>` with stdout and stderr captured.
CliRun geodesic(const std::vector<std::string>& args) {
  const TempDir dir("geo_reference_test");
  return run_geodesic(args, dir.path());
}

/// Terminal columns of a UTF-8 line: code points, less the combining marks U+0300 … U+036F.
size_t columns(const std::string& s) {
  size_t n = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if ((c & 0xC0) == 0x80) continue;
    const auto next = i + 1 < s.size() ? static_cast<unsigned char>(s[i + 1]) : 0;
    if (c == 0xCC || (c == 0xCD && next <= 0xAF)) continue;
    ++n;
  }
  return n;
}

/// The entries of the Markdown reference: its "### `name`" headings.
std::vector<std::string> markdown_entries(const std::string& markdown) {
  std::vector<std::string> names;
  const std::regex heading("^### `([a-z0-9_]+)`$");
  for (const std::string& line : lines_of(markdown)) {
    std::smatch m;
    if (std::regex_match(line, m, heading)) names.push_back(m[1]);
  }
  return names;
}

TEST(CliReference, CommittedReferenceIsTheGeneratedOne) {
  const CliRun o = geodesic({"list", "--markdown"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_EQ(o.err, "");
  const std::string committed = read_text(fs::path(SOURCE_DIR) / "docs" / "reference.md");
  ASSERT_FALSE(committed.empty()) << "docs/reference.md is missing";
  // On a difference, the first differing line, so the message says what drifted.
  if (o.out != committed) {
    const std::vector<std::string> want = lines_of(o.out), have = lines_of(committed);
    size_t i = 0;
    while (i < want.size() && i < have.size() && want[i] == have[i]) ++i;
    ADD_FAILURE() << "docs/reference.md differs from `geodesic list --markdown` at line " << i + 1
                  << "; regenerate it: build/geodesic list --markdown > docs/reference.md\n"
                  << "generated: " << (i < want.size() ? want[i] : "<end>") << "\n"
                  << "committed: " << (i < have.size() ? have[i] : "<end>");
  }
}

TEST(CliReference, MarkdownHasEveryPartKindAndWellFormedTables) {
  const CliRun o = geodesic({"list", "--markdown"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  for (const char* section :
       {"\n## Experiment config\n", "\n## Robot models\n", "\n## Metrics\n", "\n## Integrators\n",
        "\n## BVP strategies\n", "\n## Result\n", "\n### Statuses\n"}) {
    EXPECT_NE(o.out.find(section), std::string::npos) << section;
  }
  // Every table row has its header's number of cells (an unescaped | would add one).
  size_t expected_cells = 0;
  for (const std::string& line : lines_of(o.out)) {
    if (line.rfind("| ", 0) != 0 && line.rfind("|---", 0) != 0) {
      expected_cells = 0;
      continue;
    }
    size_t bars = 0;
    for (size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '|' && (i == 0 || line[i - 1] != '\\')) ++bars;
    }
    if (expected_cells == 0) expected_cells = bars;
    EXPECT_EQ(bars, expected_cells) << line;
  }
  EXPECT_GE(markdown_entries(o.out).size(), 20u);
}

TEST(CliReference, TextListsTheSamePartsWrapped) {
  const CliRun text = geodesic({"list"});
  const CliRun markdown = geodesic({"list", "--markdown"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_EQ(text.err, "");
  for (const std::string& line : lines_of(text.out)) {
    // Wrapped to 100 columns, unless a single word is longer.
    if (line.find(' ', line.find_first_not_of(' ')) != std::string::npos) {
      EXPECT_LE(columns(line), 100u) << line;
    }
  }
  // Every entry of the Markdown reference is an entry line of the text: two spaces, the name, at
  // least two spaces, its description.
  for (const std::string& name : markdown_entries(markdown.out)) {
    EXPECT_NE(text.out.find("\n  " + name + "  "), std::string::npos) << name;
  }
  // The names align: every entry line's description starts in the same column.
  size_t column = 0;
  for (const std::string& name : markdown_entries(markdown.out)) {
    const size_t at = text.out.find("\n  " + name + "  ");
    if (at == std::string::npos) continue;
    const size_t start = text.out.find_first_not_of(' ', at + 3 + name.size()) - (at + 1);
    if (column == 0) column = start;
    EXPECT_EQ(start, column) << name;
  }
  // A parameter row: indented under its part, with its default.
  EXPECT_NE(text.out.find("\n      steps "), std::string::npos);
  // Its default closes its meaning (wrapping may break the line inside it).
  std::string flowed;
  for (char c : text.out) {
    if (c == '\n' || c == ' ') {
      if (!flowed.empty() && flowed.back() != ' ') flowed += ' ';
    } else {
      flowed += c;
    }
  }
  EXPECT_NE(flowed.find(" steps equal steps per integration"), std::string::npos);
  EXPECT_NE(flowed.find("(default: 400)"), std::string::npos);
}

TEST(CliReference, EveryStatusOfCoreStatusIsDocumented) {
  // The names as core/status.cc spells them, read from the source, not from the binary.
  const std::string source = read_text(fs::path(SOURCE_DIR) / "core" / "status.cc");
  const std::regex name_row("\\{SolveStatus::k[A-Za-z]+, \"([a-z_]+)\"\\}");
  std::vector<std::string> names;
  for (auto it = std::sregex_iterator(source.begin(), source.end(), name_row);
       it != std::sregex_iterator(); ++it) {
    names.push_back((*it)[1]);
  }
  ASSERT_GE(names.size(), 12u) << "no status table found in core/status.cc";
  const CliRun o = geodesic({"list", "--markdown"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const std::string statuses = o.out.substr(o.out.find("\n### Statuses\n"));
  for (const std::string& name : names) {
    const std::regex row("\n\\| `" + name + "` \\| [^|\n]{10,}");
    EXPECT_TRUE(std::regex_search(statuses, row)) << name << " has no documented meaning";
  }
}

TEST(CliReference, ExtendingGuideQuotesTheCompiledExample) {
  // Every block docs/extending.md marks as quoted is, verbatim, in the example it quotes, so the
  // guide shows code that compiles and is tested.
  const std::string guide = read_text(fs::path(SOURCE_DIR) / "docs" / "extending.md");
  const std::string example =
      read_text(fs::path(SOURCE_DIR) / "tests" / "test_example_extension.cc");
  ASSERT_FALSE(example.empty());
  const std::string marker = "<!-- quoted from tests/test_example_extension.cc";
  int quoted = 0;
  for (size_t at = guide.find(marker); at != std::string::npos; at = guide.find(marker, at + 1)) {
    const size_t open = guide.find("```cpp\n", at);
    ASSERT_NE(open, std::string::npos);
    const size_t begin = open + 7;
    const size_t end = guide.find("```", begin);
    ASSERT_NE(end, std::string::npos);
    const std::string block = guide.substr(begin, end - begin);
    EXPECT_GE(block.size(), 100u);
    EXPECT_NE(example.find(block), std::string::npos)
        << "docs/extending.md quotes a block that is not in tests/test_example_extension.cc:\n"
        << block;
    ++quoted;
  }
  EXPECT_GE(quoted, 3);
}

}  // namespace
