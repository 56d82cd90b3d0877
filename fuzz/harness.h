// The fuzzed entry points (docs/hardening.md): arbitrary bytes through what the `geodesic`
// command line does with a file, each outcome the documented one or a failure the fuzzer (and
// sanitizers) report. Shared by the libFuzzer targets (fuzz_config.cc, fuzz_report.cc) and
// tests/test_fuzz_regressions.cc, which replays fuzz/regressions/ in every build.
#pragma once

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiments/batch_report.h"
#include "experiments/experiment.h"
#include "experiments/report.h"

namespace geo::fuzz {

/// How one input ended: loaded (or reported), or refused with a documented exception. Any other
/// exception escapes, and a crash, sanitizer report, leak or hang is the fuzzer's to find.
enum class Outcome { kAccepted, kRefused };

/// `geodesic run`'s loading of a config file (experiments/main.cc: read_config, parse_config,
/// load_experiment) without the solves: a file larger than kMaxConfigBytes is refused unread;
/// otherwise the document is parsed within kMaxConfigDepth and validated. ConfigError, the one
/// exception run_command catches, is the documented refusal.
inline Outcome load_config_bytes(const std::uint8_t* data, std::size_t size) {
  if (size > kMaxConfigBytes) return Outcome::kRefused;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const Experiment experiment = load_experiment(parse_config(text, "fuzz.json"), "");
    (void)experiment;
    return Outcome::kAccepted;
  } catch (const ConfigError&) {
    return Outcome::kRefused;
  }
}

/// `geodesic report`'s readers on the same bytes, read both ways: as a result document (.json:
/// nlohmann's parser, whose exceptions report_command names "not JSON", then report_markdown,
/// which throws std::invalid_argument on what is not a result) and as a batch's JSON Lines
/// (.jsonl: batch_report_markdown, which throws std::invalid_argument "SOURCE:LINE: ...").
/// Accepted when either reader accepts it.
inline Outcome report_bytes(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  bool accepted = false;
  nlohmann::json doc;
  bool parsed = true;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {  // parse_error, or out_of_range for 1e999
    parsed = false;
  }
  if (parsed) {
    try {
      accepted = !report_markdown(doc).empty();
    } catch (const std::invalid_argument&) {
    }
  }
  std::istringstream in(text);
  try {
    accepted = !batch_report_markdown(in, "fuzz.jsonl").empty() || accepted;
  } catch (const std::invalid_argument&) {
  }
  return accepted ? Outcome::kAccepted : Outcome::kRefused;
}

}  // namespace geo::fuzz
