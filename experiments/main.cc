// The `geodesic` command line: run experiment configs, compare results, list the registered parts.
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "experiments/batch.h"
#include "experiments/batch_mpi.h"
#include "experiments/batch_report.h"
#include "experiments/experiment.h"
#include "experiments/export.h"
#include "experiments/inspect.h"
#include "experiments/json_text.h"
#include "experiments/reference.h"
#include "experiments/report.h"
#include "metrics/metric.h"
#include "robots/robot_model.h"
#include "solvers/bvp_solver.h"
#include "solvers/integrator.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;       // I/O trouble writing the result
constexpr int kExitInvalid = 2;       // invalid input: nothing is written
constexpr int kExitNotConverged = 3;  // the result is written; some run did not converge

/// The whole of a config file, at most geo::kMaxConfigBytes (`geodesic run /dev/zero` must end):
/// false with `error` set when it cannot be read or is larger.
bool read_config(const std::string& path, std::string* text, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open the config file";
    return false;
  }
  text->clear();
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text->append(buffer, static_cast<size_t>(in.gcount()));
    if (text->size() > geo::kMaxConfigBytes) {
      *error = path + ": larger than the limit of " + std::to_string(geo::kMaxConfigBytes >> 20) +
               " MB for a config file";
      return false;
    }
  }
  return true;
}

/// An error message as one printable line of at most kMaxErrorChars bytes: control characters
/// and bytes that are not valid UTF-8 escaped (\n, \xNN), input echoed at length cut short.
std::string one_line(const std::string& message) {
  constexpr size_t kMaxErrorChars = 1000;
  std::string out;
  char hex[8];
  for (size_t i = 0; i < message.size() && out.size() < kMaxErrorChars;) {
    const auto c = static_cast<unsigned char>(message[i]);
    // The length of a valid UTF-8 sequence starting here, or 0.
    size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n > 1 && (i + n > message.size() || c == 0xC0 || c == 0xC1 || c > 0xF4)) n = 0;
    for (size_t k = 1; k < n; ++k) {
      if ((static_cast<unsigned char>(message[i + k]) >> 6) != 0x2) n = 0;
    }
    if (n == 1 && (c < 0x20 || c == 0x7F)) {
      out += c == '\n' ? "\\n" : c == '\r' ? "\\r" : c == '\t' ? "\\t" : "";
      if (c != '\n' && c != '\r' && c != '\t') {
        std::snprintf(hex, sizeof hex, "\\x%02X", c);
        out += hex;
      }
      ++i;
    } else if (n == 0) {
      std::snprintf(hex, sizeof hex, "\\x%02X", c);
      out += hex;
      ++i;
    } else {
      out.append(message, i, n);
      i += n;
    }
    if (out.size() >= kMaxErrorChars && i < message.size()) {
      out += " … (" + std::to_string(message.size() - i) + " more bytes)";
      break;
    }
  }
  return out;
}

int invalid(const std::string& message) {
  std::cerr << "error: " << one_line(message) << "\n";
  return kExitInvalid;
}

/// The temporary file write_atomically() is writing, for the signal handler: a fixed buffer (a
/// handler may not allocate), valid while g_temp_set is 1.
char g_temp_path[PATH_MAX];
volatile std::sig_atomic_t g_temp_set = 0;

/// SIGTERM, SIGINT, SIGHUP: removes the temporary result file being written, if any, and ends the
/// process with exit code 128 + the signal's number, so that an interrupted write leaves nothing
/// behind. Only async-signal-safe calls (unlink, _exit).
void remove_temp_and_exit(int sig) {
  if (g_temp_set) ::unlink(g_temp_path);
  ::_exit(128 + sig);
}

void install_interrupt_handlers() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  struct sigaction action = {};
  action.sa_handler = remove_temp_and_exit;
  sigemptyset(&action.sa_mask);
  for (const int sig : {SIGTERM, SIGINT, SIGHUP}) ::sigaction(sig, &action, nullptr);
}

/// Removes the temporary files `<path>.tmp.<pid>` that a process killed without a chance to
/// clean up (SIGKILL, a crash, a power cut) left behind: those whose pid is no live process on
/// this machine. The temporary file of a live writer of the same path is left alone.
void remove_stale_temps(const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  const std::string prefix = path.filename().string() + ".tmp.";
  for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!name.starts_with(prefix) || name.size() == prefix.size() ||
        name.size() > prefix.size() + 9)
      continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(pid, 0) == -1 && errno == ESRCH) {
      std::error_code ignored;
      std::filesystem::remove(it->path(), ignored);
    }
  }
}

/// "cannot write PATH: <why>", from errno as the failed stream left it.
std::string cannot_write(const std::filesystem::path& path, int error_number) {
  return "cannot write " + path.string() +
         (error_number != 0 ? ": " + std::string(std::strerror(error_number)) : std::string());
}

/// Writes `text` to `path` through a temporary file `<path>.tmp.<pid>` and a rename, so a reader
/// never sees a half-written result: two writers of one path leave the complete text of the one
/// that renames last. SIGTERM, SIGINT or SIGHUP during the write removes the temporary file, and
/// stale ones of dead processes are removed first (remove_stale_temps). A missing folder is
/// created. "-" is standard output; an existing path that is not a regular file (a device, a
/// pipe) is written directly rather than replaced.
bool write_atomically(const std::filesystem::path& path, const std::string& text,
                      std::string* error) {
  std::error_code ec;
  if (path == "-") {
    std::cout << text << std::flush;
    if (!std::cout)
      *error =
          "cannot write the result to standard output (" + std::string(std::strerror(errno)) + ")";
    return static_cast<bool>(std::cout);
  }
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) {
    std::ofstream out(path, std::ios::binary);
    errno = 0;
    out << text;
    out.flush();
    if (!out) *error = cannot_write(path, errno);
    return static_cast<bool>(out);
  }
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  remove_stale_temps(path);
  const std::filesystem::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  install_interrupt_handlers();
  const std::string& tmp_name = tmp.native();
  if (tmp_name.size() < sizeof g_temp_path) {
    std::memcpy(g_temp_path, tmp_name.c_str(), tmp_name.size() + 1);
    g_temp_set = 1;
  }
  const auto give_up = [&](const std::string& why) {
    *error = why;
    std::filesystem::remove(tmp, ec);
    g_temp_set = 0;
    return false;
  };
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    errno = 0;
    out << text;
    out.flush();
    if (!out) return give_up(cannot_write(tmp, errno));
    out.close();
    if (!out) return give_up(cannot_write(tmp, errno));
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) return give_up("cannot move the result to " + path.string() + ": " + ec.message());
  g_temp_set = 0;
  return true;
}

int run_command(const std::string& config_path, std::string out_path, bool quiet, bool verbose) {
  std::string text, read_error;
  if (!read_config(config_path, &text, &read_error)) return invalid(read_error);
  geo::Experiment experiment;
  try {
    const std::string base_dir = std::filesystem::path(config_path).parent_path().string();
    experiment = geo::load_experiment(geo::parse_config(text, config_path), base_dir);
  } catch (const geo::ConfigError& e) {
    // A problem with the document as a whole has no field path: name the file instead.
    return invalid(e.path().empty() ? config_path + ": " + e.what() : e.what());
  }
  if (out_path.empty()) out_path = "results/" + experiment.name + ".json";

  const size_t total = experiment.runs.size();
  geo::Progress progress;
  progress.run_done = [&](size_t i, const geo::RunOutcome& o) {
    if (quiet) return;
    std::ostringstream line;
    line << "[" << i + 1 << "/" << total << "] " << o.label << ": " << geo::ToString(o.bvp.status)
         << " in " << o.bvp.solve_time_s * 1e3 << " ms";
    if (o.runtime_samples_s.size() > 1) line << " (median of " << o.runtime_samples_s.size() << ")";
    line << ", " << o.bvp.iterations << " iterations, " << o.bvp.rhs_evaluations
         << " rhs evaluations; " << o.bvp.message;
    std::cerr << line.str() << "\n";
  };
  if (verbose && !quiet) {
    progress.iteration = [&](size_t i, int iteration, double error) {
      std::cerr << "[" << i + 1 << "/" << total << "] " << experiment.runs[i].label
                << ": iteration " << iteration << ", boundary error " << error << "\n";
    };
    progress.repeat = [&](size_t i, int repeat, int repeats, double runtime_s) {
      std::cerr << "[" << i + 1 << "/" << total << "] " << experiment.runs[i].label << ": repeat "
                << repeat << "/" << repeats << " in " << runtime_s * 1e3 << " ms\n";
    };
  }
  if (!quiet) std::cerr << "experiment " << experiment.name << ": " << total << " run(s)\n";
  bool all_converged = false;
  const nlohmann::json result = geo::run_experiment(experiment, progress, &all_converged);
  std::string error;
  if (!write_atomically(out_path, geo::format_json(result) + "\n", &error)) {
    std::cerr << "error: " << error << "\n";
    return kExitFailure;
  }
  if (!quiet && out_path != "-") std::cerr << "wrote " << out_path << "\n";
  return all_converged ? kExitOk : kExitNotConverged;
}

/// "12.3 s", "4 min 5 s", "2 h 3 min".
std::string duration_text(double s) {
  std::ostringstream out;
  if (!std::isfinite(s)) return "?";
  if (s < 60) {
    out << static_cast<int>(std::lround(s)) << " s";
  } else if (s < 3600) {
    out << static_cast<int>(s / 60) << " min " << static_cast<int>(std::fmod(s, 60.0)) << " s";
  } else {
    out << static_cast<int>(s / 3600) << " h " << static_cast<int>(std::fmod(s, 3600.0) / 60)
        << " min";
  }
  return out.str();
}

/// `geodesic batch`: every run on every problem into a JSON Lines file (experiments/batch.h),
/// on `jobs` threads (0: every core, shared among the ranks on this node) and, under mpirun, on
/// every rank.
int batch_command(const std::string& config_path, std::string out_path, int jobs, bool jobs_given,
                  bool resume, bool quiet, geo::BatchTransport& transport) {
  const bool root = transport.rank() == 0;
  // Every step before the run ends with the ranks agreeing on its outcome: a rank that stopped
  // alone would leave the others waiting for it, and rank 0, whose file the others never touch,
  // decides alone whether the output may be written. Rank 0 says what is wrong; another rank
  // speaks only when rank 0 had no complaint (a problem file missing on that rank's machine).
  auto agree = [&](const std::string& problem) {
    if (transport.all(problem.empty())) return true;
    std::string root_failed = problem.empty() ? "0" : "1";
    transport.broadcast(root_failed);
    if (!problem.empty() && (root || root_failed == "0")) {
      std::cerr << "error: " << (root ? "" : "rank " + std::to_string(transport.rank()) + ": ")
                << one_line(problem) << "\n";
    }
    return false;
  };
  std::string problem;
  if (jobs <= 0 && jobs_given) {
    problem = "--jobs: expected a positive number of threads, got " + std::to_string(jobs);
  } else if (jobs > geo::kMaxBatchJobs) {
    problem =
        "--jobs: at most " + std::to_string(geo::kMaxBatchJobs) + ", got " + std::to_string(jobs);
  }
  if (!jobs_given) {
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    jobs = std::max(1, cores / std::max(1, transport.local_size()));
  }
  // Rank 0 reads the config and every rank loads its text, so that all load the same bytes.
  std::string path = config_path, text;
  transport.broadcast(path);
  if (problem.empty() && root) read_config(path, &text, &problem);
  if (!agree(problem)) return kExitInvalid;
  transport.broadcast(text);
  geo::Batch batch;
  try {
    const std::string base_dir = std::filesystem::path(path).parent_path().string();
    batch = geo::load_batch(geo::parse_config(text, path), base_dir);
  } catch (const geo::ConfigError& e) {
    problem = e.path().empty() ? path + ": " + e.what() : e.what();
  }
  if (out_path.empty() && problem.empty()) out_path = "results/" + batch.name + ".jsonl";
  std::error_code ec;
  if (root && problem.empty() && !resume && std::filesystem::exists(out_path, ec))
    problem = "--out: " + out_path + " exists: give --resume to continue it, or remove it";
  if (!agree(problem)) return kExitInvalid;
  geo::BatchOptions options;
  options.out_path = out_path;
  options.jobs = jobs;
  options.resume = resume;
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  if (!quiet && root) {
    std::cerr << "batch " << batch.name << ": " << batch.problems.size() << " problems x "
              << batch.labels.size() << " runs on " << transport.size() << " process(es) x " << jobs
              << " thread(s) into " << out_path << "\n";
    options.progress = [tty](const geo::BatchProgress& p) {
      const double rate = p.elapsed_s > 0 ? static_cast<double>(p.done) / p.elapsed_s : 0.0;
      const double eta = rate > 0 ? static_cast<double>(p.total - p.done) / rate : NAN;
      std::ostringstream line;
      line << p.done << "/" << p.total << " done";
      if (p.resumed > 0) line << " (+" << p.resumed << " resumed)";
      line << ", " << std::fixed << std::setprecision(1) << rate << "/s, " << p.failed
           << " failed, " << p.no_geodesic << " no geodesic, "
           << (p.finished ? "took " + duration_text(p.elapsed_s) : "ETA " + duration_text(eta));
      if (tty) {
        std::cerr << "\r" << line.str() << "\x1b[K" << (p.finished ? "\n" : "") << std::flush;
      } else {
        std::cerr << line.str() << "\n";
      }
    };
    options.progress_interval_s = tty ? 0.25 : 5.0;
  }
  geo::BatchProgress summary;
  geo::BatchError error;
  if (!geo::run_batch(batch, options, transport, &summary, &error)) {
    if (root && !error.message.empty()) std::cerr << "error: " << error.message << "\n";
    return error.invalid ? kExitInvalid : kExitFailure;
  }
  if (!quiet && root) std::cerr << "wrote " << out_path << "\n";
  return kExitOk;
}

/// `geodesic report`: one Markdown table per result file, to `out_path` (default stdout); a
/// batch's JSON Lines file (.jsonl) gets its summary (experiments/batch_report.h).
/// Every file is read and checked before anything is written.
int report_command(const std::vector<std::string>& result_paths, const std::string& out_path) {
  std::string text;
  for (const std::string& path : result_paths) {
    std::ifstream in(path);
    if (!in) return invalid(path + ": cannot open the result file");
    if (std::filesystem::path(path).extension() == ".jsonl") {
      try {
        if (!text.empty()) text += "\n";
        text += geo::batch_report_markdown(in, path);
      } catch (const std::invalid_argument& e) {
        return invalid(e.what());
      }
      continue;
    }
    std::stringstream content;
    content << in.rdbuf();
    try {
      if (!text.empty()) text += "\n";
      text += geo::report_markdown(nlohmann::json::parse(content.str()));
    } catch (const nlohmann::json::exception& e) {
      return invalid(path + ": not JSON: " + e.what());
    } catch (const std::invalid_argument& e) {
      return invalid(path + ": " + e.what());
    }
  }
  std::string error;
  if (!write_atomically(out_path.empty() ? "-" : out_path, text, &error)) {
    std::cerr << "error: " << error << "\n";
    return kExitFailure;
  }
  return kExitOk;
}

/// "0.1, -0.2,0.3" → the numbers; false with `error` set on a bad list.
bool parse_numbers(const std::string& text, const char* option, Eigen::VectorXd* out,
                   std::string* error) {
  std::vector<double> numbers;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      numbers.push_back(std::stod(item, &used));
      if (item.find_first_not_of(" \t", used) != std::string::npos) throw std::invalid_argument("");
    } catch (const std::exception&) {
      *error = std::string(option) + ": expected comma-separated numbers, got \"" + text + "\"";
      return false;
    }
  }
  if (numbers.empty()) {
    *error = std::string(option) + ": expected comma-separated numbers";
    return false;
  }
  *out =
      Eigen::Map<const Eigen::VectorXd>(numbers.data(), static_cast<Eigen::Index>(numbers.size()));
  return true;
}

/// `geodesic inspect`: G, its condition, the frame pose and the acceleration at one state.
int inspect_command(const std::string& config_path, const std::string& joints,
                    const std::string& velocity) {
  std::string text, read_error;
  if (!read_config(config_path, &text, &read_error)) return invalid(read_error);
  Eigen::VectorXd q, v;
  std::string error;
  if (!parse_numbers(joints, "--joints", &q, &error)) return invalid(error);
  if (!velocity.empty() && !parse_numbers(velocity, "--velocity", &v, &error))
    return invalid(error);
  nlohmann::json out;
  try {
    const std::string base_dir = std::filesystem::path(config_path).parent_path().string();
    out = geo::inspect(geo::parse_config(text, config_path), base_dir, q,
                       velocity.empty() ? std::nullopt : std::optional<Eigen::VectorXd>(v));
  } catch (const geo::ConfigError& e) {
    return invalid(e.path().empty() ? config_path + ": " + e.what() : e.what());
  }
  std::cout << geo::format_json(out) << std::endl;
  return std::cout ? kExitOk : kExitFailure;
}

/// `geodesic export`: one run's trajectory of a result file as CSV (experiments/export.h), written
/// atomically to `csv_path` ("-": stdout); nothing is written when anything is wrong.
int export_command(const std::string& result_path, const std::string& label,
                   const std::string& csv_path) {
  std::ifstream in(result_path, std::ios::binary);
  if (!in) return invalid(result_path + ": cannot open the result file");
  std::stringstream content;
  content << in.rdbuf();
  std::string csv;
  try {
    csv = geo::trajectory_csv(nlohmann::json::parse(content.str()), label);
  } catch (const nlohmann::json::exception& e) {
    return invalid(result_path + ": not JSON: " + e.what());
  } catch (const std::invalid_argument& e) {
    return invalid(result_path + ": " + e.what());
  }
  std::string error;
  if (!write_atomically(csv_path, csv, &error)) {
    std::cerr << "error: " << error << "\n";
    return kExitFailure;
  }
  return kExitOk;
}

/// `geodesic list`: every part with its keys, the experiment's keys, the result's fields and the
/// statuses (experiments/reference.h), as text or as docs/reference.md.
int list_command(bool markdown) {
  std::cout << (markdown ? geo::reference_markdown() : geo::reference_text()) << std::flush;
  return std::cout ? kExitOk : kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"geodesic: geodesic trajectory planning workbench"};
  app.require_subcommand(1);

  std::string config_path, out_path;
  bool quiet = false, verbose = false;
  CLI::App* run = app.add_subcommand("run", "run an experiment config and write its result JSON");
  run->add_option("config", config_path, "experiment config (JSON)")->required();
  run->add_option("--out,-o", out_path, "result file (default results/<name>.json; - for stdout)");
  run->add_flag("--quiet,-q", quiet, "no progress lines on stderr");
  run->add_flag("--verbose,-v", verbose, "also a progress line per solver iteration");

  std::vector<std::string> result_paths;
  std::string report_out;
  CLI::App* report =
      app.add_subcommand("report", "print a Markdown table comparing the runs of result files");
  report->add_option("results", result_paths, "result files (JSON) of geodesic run")->required();
  report->add_option("--out,-o", report_out, "Markdown file (default - : stdout)");

  std::string inspect_config, inspect_joints, inspect_velocity;
  CLI::App* inspect = app.add_subcommand(
      "inspect", "print G, its condition number, the frame pose and the acceleration at a state");
  inspect->add_option("config", inspect_config, "experiment config (its robot and metric)")
      ->required();
  inspect->add_option("--joints,-q", inspect_joints, "joint coordinates, \"q1,...,qn\"")
      ->required();
  inspect->add_option("--velocity,-v", inspect_velocity, "joint velocities, \"v1,...,vn\"");

  std::string batch_config, batch_out;
  int batch_jobs = 0;
  bool batch_resume = false, batch_quiet = false;
  CLI::App* batch = app.add_subcommand(
      "batch", "run an experiment on every problem of a list into a JSON Lines file");
  batch->add_option("config", batch_config, "batch config: an experiment with problems (JSON)")
      ->required();
  batch->add_option("--out,-o", batch_out, "JSON Lines file (default results/<name>.jsonl)");
  batch->add_option("--jobs,-j", batch_jobs, "worker threads (default: every core)");
  batch->add_flag("--resume", batch_resume,
                  "continue the --out file of an interrupted batch of the same config");
  batch->add_flag("--quiet,-q", batch_quiet, "no progress line on stderr");

  std::string export_result, export_run, export_csv;
  CLI::App* export_cmd =
      app.add_subcommand("export", "write one run's trajectory of a result file as CSV");
  export_cmd->add_option("result", export_result, "result file (JSON) of geodesic run")->required();
  export_cmd->add_option("--run", export_run, "the run's label")->required();
  export_cmd->add_option("--csv", export_csv, "CSV file (- for stdout)")->required();

  bool list_markdown = false;
  CLI::App* list = app.add_subcommand(
      "list", "list robot models, metrics, integrators, BVP strategies, config and result fields");
  list->add_flag("--markdown", list_markdown,
                 "print the reference as Markdown (docs/reference.md)");

  // Under mpirun a batch runs on every rank (experiments/batch_mpi.h); MPI is started before
  // the arguments are read, so that every rank reads them.
  std::unique_ptr<geo::BatchTransport> transport = geo::make_batch_transport(&argc, &argv);
  const bool root = transport->rank() == 0;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (!root) return kExitInvalid;
    return invalid(e.what());
  }
  if (batch->parsed())
    return batch_command(batch_config, batch_out, batch_jobs, batch->count("--jobs") > 0,
                         batch_resume, batch_quiet, *transport);
  if (transport->size() > 1) {
    if (root) invalid("only batch runs on several MPI ranks");
    return kExitInvalid;
  }
  if (run->parsed()) return run_command(config_path, out_path, quiet, verbose);
  if (report->parsed()) return report_command(result_paths, report_out);
  if (inspect->parsed()) return inspect_command(inspect_config, inspect_joints, inspect_velocity);
  if (export_cmd->parsed()) return export_command(export_result, export_run, export_csv);
  if (list->parsed()) return list_command(list_markdown);
  return kExitFailure;
}
