#pragma once

#include <cstddef>
#include <initializer_list>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace geo {

/// Invalid configuration: `path` names the offending field (`runs[0].integrator.steps`) and the
/// message says what is wrong and what was expected. what() is "path: message".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& path, const std::string& message)
      : std::runtime_error(path.empty() ? message : path + ": " + message), path_(path) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Strict reader of one JSON object of a config. Every getter validates type and range and
/// throws ConfigError naming the field; every value read, defaults included, is copied into
/// `filled`, so a result can record the configuration exactly as it was used. finish() rejects
/// keys nobody asked for: a typo must not silently change an experiment.
class Params {
 public:
  /// `node` must outlive this reader. `filled` may be null when nothing is recorded.
  Params(const nlohmann::json& node, std::string path, nlohmann::json* filled);

  const std::string& path() const { return path_; }
  std::string field(const std::string& key) const;
  /// Whether `key` is present; it counts as an accepted key of this object from now on.
  bool has(const std::string& key);

  double number(const std::string& key);
  double number(const std::string& key, double fallback);
  /// A finite number > 0.
  double positive(const std::string& key, double fallback);
  /// A number in [lo, hi] (a tolerance, a time limit: every value outside is meaningless).
  double bounded(const std::string& key, double fallback, double lo, double hi);
  /// An integer in [min, max].
  int integer(const std::string& key, int fallback, int min, int max);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key);
  std::string string(const std::string& key, const std::string& fallback);
  /// A string from `choices`; the error lists them.
  std::string choice(const std::string& key, std::initializer_list<const char*> choices,
                     const std::string& fallback);
  /// A vector of finite numbers; expected_size < 0 accepts any length >= 1.
  Eigen::VectorXd vector(const std::string& key, int expected_size);
  /// The nested object at `key` (required).
  Params object(const std::string& key);
  /// The nested object at `key`, or `fallback` (which must outlive the reader) when it is
  /// absent; either way its keys are recorded at `key`, as given.
  Params object(const std::string& key, const nlohmann::json& fallback);
  /// The array of objects at `key` (required, 1 to `max_count` elements), each with a reader
  /// recording into the filled config; the readers must not outlive this one's node.
  std::vector<Params> objects(const std::string& key, size_t max_count);
  /// The raw JSON at `key` (required), marked as used; for arrays the caller walks itself.
  const nlohmann::json& raw(const std::string& key);

  /// The keys of the object, in order (none is marked as used).
  std::vector<std::string> keys() const;
  /// A reader of another object `node` (which must outlive it) at this object's path, recording
  /// into the same filled config: for objects assembled from several sources (a built-in robot
  /// file with the config's overrides).
  Params reread(const nlohmann::json& node) const { return Params(node, path_, filled_); }

  /// Throws on any key that no getter asked for, listing the accepted ones.
  void finish() const;

 private:
  const nlohmann::json& require(const std::string& key);
  void record(const std::string& key, const nlohmann::json& value);

  const nlohmann::json& node_;
  std::string path_;
  nlohmann::json* filled_;
  std::set<std::string> used_;
};

/// The meaningful ranges of tolerances and time limits (docs/ and the README's config table):
/// a tolerance below kMinTol is below double round-off on joint angles of order 1, one above
/// kMaxTol accepts a plan that misses its goal; a run may take from kMinTimeS to kMaxTimeS.
inline constexpr double kMinTol = 1e-15, kMaxTol = 1e-2;
inline constexpr double kMinTimeS = 1e-3, kMaxTimeS = 86400.0;

/// A config is at most this many bytes and nests at most this deep (the deepest shipped one
/// nests 6 levels).
inline constexpr std::size_t kMaxConfigBytes = 16u << 20;
inline constexpr int kMaxConfigDepth = 64;

/// Parses a config document. Malformed JSON throws ConfigError at path `source` (the file);
/// a number JSON can hold but a double cannot (1e999) throws at the field that holds it.
nlohmann::json parse_config(const std::string& text, const std::string& source);

/// "a, b or c", for messages that list valid names.
std::string join_alternatives(const std::vector<std::string>& names);

}  // namespace geo
