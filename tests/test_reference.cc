// The documented keys of every part (core/registry.h's ParamDoc rows, which `geodesic list` and
// docs/reference.md print) against the factories that read them: every key a factory reads is
// documented, every documented literal default is the factory's, and every documented key is
// accepted. With tests/test_cli_reference.cc (docs/reference.md is `geodesic list --markdown`)
// the reference cannot drift from the code.
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/params.h"
#include "core/status.h"
#include "experiments/reference.h"
#include "metrics/metric.h"
#include "robots/robot_model.h"
#include "solvers/bvp_solver.h"
#include "solvers/integrator.h"
#include "solvers/rk4.h"
#include "test_support.h"

namespace geo {
namespace {

using nlohmann::json;
using tests::make_robot;

/// The keys a row documents: "rtol, atol" → {rtol, atol}.
std::vector<std::string> keys_of(const ParamDoc& row) {
  std::vector<std::string> keys;
  size_t from = 0;
  while (from <= row.name.size()) {
    size_t to = row.name.find(", ", from);
    if (to == std::string::npos) to = row.name.size();
    keys.push_back(row.name.substr(from, to - from));
    from = to + 2;
  }
  return keys;
}

/// The top-level keys documented by `rows` (`links[i].mass` documents `links`).
std::set<std::string> top_level_keys(const std::vector<ParamDoc>& rows) {
  std::set<std::string> keys;
  for (const ParamDoc& row : rows) {
    for (const std::string& key : keys_of(row)) keys.insert(key.substr(0, key.find_first_of(".[")));
  }
  return keys;
}

/// The documented default as JSON, when it is a literal; null otherwise (`required`, `the tip`).
json literal_default(const ParamDoc& row) {
  json value = json::parse(row.default_value, nullptr, /*allow_exceptions=*/false);
  return value.is_discarded() ? json() : value;
}

/// The row of `entry` documenting `key`.
template <class Entry>
const ParamDoc& key_row(const Entry& entry, const std::string& key) {
  for (const ParamDoc& row : entry.params) {
    if (row.name == key) return row;
  }
  throw std::logic_error(entry.name + " documents no " + key);
}

template <class RegistryT>
void expect_described(const RegistryT& registry) {
  std::set<std::string> names;
  for (const auto& entry : registry.entries()) {
    EXPECT_TRUE(names.insert(entry.name).second) << registry.kind() << " " << entry.name;
    EXPECT_GE(entry.description.size(), 20u) << registry.kind() << " " << entry.name;
    std::set<std::string> keys;
    for (const ParamDoc& row : entry.params) {
      EXPECT_FALSE(row.meaning.empty()) << entry.name << "." << row.name;
      for (const std::string& key : keys_of(row)) {
        EXPECT_FALSE(key.empty()) << entry.name << ": " << row.name;
        EXPECT_TRUE(keys.insert(key).second) << entry.name << "." << key << " documented twice";
      }
    }
  }
}

TEST(Reference, EveryPartHasADescriptionAndDistinctKeys) {
  expect_described(robot_registry());
  expect_described(metric_registry());
  expect_described(integrator_registry());
  expect_described(bvp_registry());
}

/// Whether `filled` holds `literal`: equal, or for objects, every key of `literal` held (the
/// filled object also records the defaults its own reader filled in).
bool holds(const json& filled, const json& literal) {
  if (!literal.is_object() || !filled.is_object()) return filled == literal;
  for (const auto& [key, value] : literal.items()) {
    if (!filled.contains(key) || !holds(filled[key], value)) return false;
  }
  return true;
}

/// `filled` (what a factory read from an empty object, defaults included) against the entry's
/// rows: each key read is documented, and where the row's default is a literal, it is the value
/// the factory used.
template <class Entry>
void expect_documents(const Entry& entry, const json& filled, const std::string& context) {
  const std::set<std::string> documented = top_level_keys(entry.params);
  for (const auto& [key, value] : filled.items()) {
    EXPECT_TRUE(documented.count(key))
        << context << " reads \"" << key << "\", which its registration does not document";
  }
  for (const ParamDoc& row : entry.params) {
    const std::vector<std::string> keys = keys_of(row);
    const json literal = literal_default(row);
    if (keys.size() != 1 || literal.is_null() || !filled.contains(keys[0])) continue;
    EXPECT_TRUE(holds(filled[keys[0]], literal))
        << context << "." << keys[0] << ": documented default " << row.default_value
        << ", the code's " << filled[keys[0]];
  }
}

std::unique_ptr<Integrator> rk4() { return std::make_unique<Rk4>(10); }

TEST(Reference, IntegratorKeysAreTheDocumentedOnes) {
  for (const auto& entry : integrator_registry().entries()) {
    const json empty = json::object();
    json filled;
    Params params(empty, "integrator", &filled);
    ASSERT_NO_THROW(entry.make(params)) << entry.name;
    expect_documents(entry, filled, entry.name);
    // Each documented key, set alone to its documented default, is accepted.
    for (const ParamDoc& row : entry.params) {
      const json literal = literal_default(row);
      if (keys_of(row).size() != 1 || literal.is_null()) continue;
      const json node = {{row.name, literal}};
      Params one(node, "integrator", nullptr);
      EXPECT_NO_THROW({
        entry.make(one);
        one.finish();
      }) << entry.name
         << "." << row.name << " = " << literal;
    }
  }
}

TEST(Reference, BvpStrategyKeysAreTheDocumentedOnes) {
  for (const auto& entry : bvp_registry().entries()) {
    // Every key read by default, continuation's default inner strategy included (recorded at
    // `inner`, not among continuation's own keys).
    const json empty = json::object();
    json filled;
    Params params(empty, "bvp", &filled);
    ASSERT_NO_THROW(entry.make(params, 3, rk4())) << entry.name;
    expect_documents(entry, filled, entry.name);
    for (const ParamDoc& row : entry.params) {
      const json literal = literal_default(row);
      if (keys_of(row).size() != 1 || literal.is_null()) continue;
      const json node = {{row.name, literal}};
      Params one(node, "bvp", nullptr);
      EXPECT_NO_THROW({
        entry.make(one, 3, rk4());
        one.finish();
      }) << entry.name
         << "." << row.name << " = " << literal;
    }
  }
}

TEST(Reference, MetricKeysAreTheDocumentedOnes) {
  // Each metric on the robots it fits: closed form and multibody where both apply.
  const std::vector<std::pair<std::string, json>> cases{
      {"arc_length", {{"model", "paper_mobile_3r"}}},
      {"arc_length", {{"model", "paper_arm"}}},
      {"pose", {{"model", "paper_arm"}}},
      {"kinetic_energy", {{"model", "paper_mobile_3r"}}},
      {"kinetic_energy", {{"model", "paper_arm"}}},
      {"paper_wheel", {{"model", "differential_drive"}}},
      {"wheel_arc_length", {{"model", "differential_drive"}}},
      {"penalty", {{"model", "paper_mobile_manipulator"}}},
  };
  std::set<std::string> covered;
  for (const auto& [type, robot_node] : cases) {
    const auto robot = make_robot(robot_node);
    const auto& entry = metric_registry().find(type, "metric.type");
    covered.insert(type);
    // The penalty's default base metric is recorded at `metric`, not among its own keys.
    const json node = type == "penalty" ? json{{"penalty", 1.0}} : json::object();
    json filled;
    Params params(node, "metric", &filled);
    ASSERT_NO_THROW(entry.make(params, *robot)) << type << " on " << robot_node;
    filled.erase("penalty");
    expect_documents(entry, filled, type + " on " + robot_node["model"].get<std::string>());
  }
  for (const auto& entry : metric_registry().entries()) {
    EXPECT_TRUE(covered.count(entry.name)) << "no case for metric " << entry.name;
  }
}

TEST(Reference, RobotKeysAreTheDocumentedOnes) {
  const auto& dh = robot_registry().find("dh", "");
  const auto& urdf = robot_registry().find("urdf", "");
  for (const auto& entry : robot_registry().entries()) {
    if (entry.name == "urdf" || entry.name == "dh") continue;  // both have required keys
    const json empty = json::object();
    json filled;
    Params params(empty, "robot", &filled);
    ASSERT_NO_THROW(entry.make(params, "")) << entry.name;
    // A built-in is a dh or urdf object read from its file: its keys are those of that kind.
    const bool builtin = entry.params.size() == 1 && entry.params[0].name == "any key of the file";
    if (!builtin) {
      expect_documents(entry, filled, entry.name);
      continue;
    }
    const std::set<std::string> dh_keys = top_level_keys(dh.params);
    const std::set<std::string> urdf_keys = top_level_keys(urdf.params);
    for (const auto& [key, value] : filled.items()) {
      EXPECT_TRUE(dh_keys.count(key) || urdf_keys.count(key))
          << entry.name << "'s file has \"" << key << "\", which neither dh nor urdf documents";
    }
  }
}

TEST(Reference, EveryStatusHasAMeaning) {
  const std::vector<StatusDoc> statuses = status_docs();
  ASSERT_GE(statuses.size(), 12u);
  EXPECT_EQ(statuses.front().name, "not_run");
  for (const StatusDoc& s : statuses) {
    EXPECT_FALSE(s.meaning.empty()) << s.name << " has no row in experiments/reference.cc";
    EXPECT_EQ(SolveStatusFromString(s.name), s.status) << s.name;
  }
}

/// The keys of a shipped config's object `node` at `path` must be among `documented`.
void expect_keys(const json& node, const std::set<std::string>& documented,
                 const std::string& path) {
  for (const auto& [key, value] : node.items()) {
    EXPECT_TRUE(documented.count(key)) << path << "." << key << " is not documented";
  }
}

template <class RegistryT>
std::set<std::string> part_keys(const RegistryT& registry, const std::string& name,
                                const char* selector) {
  std::set<std::string> keys = top_level_keys(registry.find(name, "").params);
  keys.insert(selector);
  return keys;
}

TEST(Reference, EveryKeyOfTheShippedConfigsIsDocumented) {
  // Top level and runs[i]: experiment_fields(); parts: their registrations.
  std::set<std::string> top, run;
  for (const ParamDoc& row : experiment_fields()) {
    for (const std::string& key : keys_of(row)) {
      if (key.rfind("runs[i].", 0) == 0) {
        const std::string rest = key.substr(8);
        run.insert(rest.substr(0, rest.find_first_of(".[")));
      } else {
        top.insert(key.substr(0, key.find_first_of(".[")));
      }
    }
  }
  const auto check_metric = [](const json& m, const std::string& path) {
    expect_keys(m, part_keys(metric_registry(), m.at("type").get<std::string>(), "type"), path);
  };
  // The shipped configs, next to this file (CMake compiles with absolute source paths).
  int configs = 0;
  for (const auto& file : std::filesystem::directory_iterator(
           std::filesystem::path(__FILE__).parent_path().parent_path() / "experiments" /
           "configs")) {
    if (file.path().extension() != ".json") continue;
    ++configs;
    const std::string name = file.path().filename().string();
    std::ifstream in(file.path());
    const json config = json::parse(in);
    expect_keys(config, top, name);
    const json& robot = config.at("robot");
    const std::string model = robot.at("model").get<std::string>();
    const auto& robot_entry = robot_registry().find(model, "");
    if (robot_entry.params.size() != 1 || robot_entry.params[0].name != "any key of the file")
      expect_keys(robot, part_keys(robot_registry(), model, "model"), name + ".robot");
    check_metric(config.at("metric"), name + ".metric");
    for (const json& m : config.value("measure_metrics", json::array()))
      check_metric(m, name + ".measure_metrics");
    for (const json& r : config.at("runs")) {
      const std::string path = name + ".runs[" + r.value("label", "?") + "]";
      expect_keys(r, run, path);
      if (r.contains("metric")) check_metric(r["metric"], path + ".metric");
      if (r.contains("bvp")) {
        std::set<std::string> keys =
            part_keys(bvp_registry(), r["bvp"].at("type").get<std::string>(), "type");
        keys.insert("initial_guess");  // runs[i].bvp.initial_guess, read by the experiment
        expect_keys(r["bvp"], keys, path + ".bvp");
      }
      if (r.contains("integrator")) {
        expect_keys(
            r["integrator"],
            part_keys(integrator_registry(), r["integrator"].at("type").get<std::string>(), "type"),
            path + ".integrator");
      }
    }
  }
  EXPECT_GE(configs, 10);
}

}  // namespace
}  // namespace geo
