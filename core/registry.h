#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/params.h"

namespace geo {

/// Named factories for one kind of part (robot model, metric, integrator, BVP strategy), so a
/// JSON config can pick parts by name and `geodesic list` can describe them.
template <class Product, class... Args>
class Registry {
 public:
  using Factory = std::function<std::unique_ptr<Product>(Args...)>;
  struct Entry {
    std::string name;
    std::string description;
    Factory make;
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
