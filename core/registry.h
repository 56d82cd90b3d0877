#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/params.h"

namespace geo {

/// One documented key of a part's JSON object (or of the experiment, experiments/reference.h):
/// `geodesic list` prints these rows and docs/reference.md is generated from them, so a key is
/// documented in exactly one place, next to the factory that reads it. A row is one line:
///
///   {"steps", "equal steps per integration (per segment in multiple shooting)", "400"},
struct ParamDoc {
  std::string name;     ///< the key (`steps`), or a path in it (`links[i]`, `start.elbow`)
  std::string meaning;  ///< what it does and the values it takes (Markdown inline)
  /// The value used when the key is absent: a JSON literal (`400`, `"adams"`, `[1, 1, 1]`),
  /// which tests/test_reference.cc checks against the factory, or words (`required`, `none`,
  /// `the tip`); empty where a default does not apply.
  std::string default_value;
};

/// Named factories for one kind of part (robot model, metric, integrator, BVP strategy), so a
/// JSON config can pick parts by name and `geodesic list` can describe them and their keys.
template <class Product, class... Args>
class Registry {
 public:
  using Factory = std::function<std::unique_ptr<Product>(Args...)>;
  struct Entry {
    std::string name;
    std::string description;  ///< one or two sentences: what the part is
    Factory make;
    std::vector<ParamDoc> params;  ///< every key `make` reads, in a sensible reading order
  };

  Registry(std::string kind, std::vector<Entry> entries)
      : kind_(std::move(kind)), entries_(std::move(entries)) {}

  const std::string& kind() const { return kind_; }
  const std::vector<Entry>& entries() const { return entries_; }

  /// The entry called `name`; otherwise a ConfigError at `path` that lists the valid names.
  const Entry& find(std::string_view name, const std::string& path) const {
    std::vector<std::string> names;
    for (const Entry& e : entries_) {
      if (e.name == name) return e;
      names.push_back(e.name);
    }
    throw ConfigError(path, "unknown " + kind_ + " \"" + std::string(name) + "\"; expected " +
                                join_alternatives(names));
  }

 private:
  std::string kind_;
  std::vector<Entry> entries_;
};

}  // namespace geo
