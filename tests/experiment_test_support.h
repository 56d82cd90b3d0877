// Helpers shared by the tests that load and run whole experiment configs in process
// (test_auto_strategy.cc, test_continuation.cc, test_error_estimate.cc, test_initial_guess.cc,
// test_whole_body_experiments.cc).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiments/experiment.h"

namespace geo::tests {

/// Loads `config` and runs the experiment: the result document of its first run.
inline nlohmann::json solve_first_run(const nlohmann::json& config) {
  Experiment ex = load_experiment(config);
  return run_experiment(ex, {}, nullptr)["runs"][0];
}

/// The path of the ConfigError that loading `config` (load_experiment) throws; "" when it loads.
inline std::string error_path(const nlohmann::json& config) {
  try {
    load_experiment(config);
  } catch (const ConfigError& e) {
    return e.path();
  }
  return "";
}

}  // namespace geo::tests
