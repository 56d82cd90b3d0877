// Helpers shared by the command-line tests (test_cli*.cc): whole files in and out, lines of
// text, shell quoting, temporary folders, and running the geodesic binary (GEODESIC_BIN, a
// definition of geo_cli_tests) with its streams captured.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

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

/// The lines of `text`, without their '\n' (a last line need not end in one).
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// `s` in single quotes for sh, embedded quotes escaped.
inline std::string shell_quote(const std::string& s) {
  std::string quoted = "'";
  for (char c : s) quoted += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

/// A fresh, empty directory under the system temp dir, <prefix>_<pid>_<n>, removed with
/// everything in it.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix) {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            (prefix + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The names of the files in `dir`, sorted.
inline std::vector<std::string> file_names(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// How a run of the binary ended, and what it printed.
struct CliRun {
  int exit_code = -1;  ///< 128 + the signal when a signal ended it; -1 when it did not run
  std::string out;
  std::string err;
};

/// Runs the geodesic binary with `args` (each quoted for sh) after `prefix` (e.g. an mpirun
/// command line), its stdout and stderr captured in the files `io_dir`/stdout and `io_dir`/stderr.
inline CliRun run_geodesic(const std::vector<std::string>& args,
                           const std::filesystem::path& io_dir, const std::string& prefix = "") {
  const std::filesystem::path out = io_dir / "stdout", err = io_dir / "stderr";
  std::string command = prefix + shell_quote(GEODESIC_BIN);
  for (const std::string& a : args) command.append(" ").append(shell_quote(a));
  command.append(" >").append(shell_quote(out.string()));
  command.append(" 2>").append(shell_quote(err.string()));
  const int status = std::system(command.c_str());
  CliRun r;
  if (status != -1 && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (status != -1 && WIFSIGNALED(status)) r.exit_code = 128 + WTERMSIG(status);
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

}  // namespace geo::cli_test
