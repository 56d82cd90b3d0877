// Helpers shared by the command-line tests (test_cli.cc, test_cli_batch.cc): whole files in and
// out, and shell quoting for the commands they run.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace geo::cli_test {

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

/// `s` in single quotes for sh, embedded quotes escaped.
inline std::string shell_quote(const std::string& s) {
  std::string quoted = "'";
  for (char c : s) quoted += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

}  // namespace geo::cli_test
