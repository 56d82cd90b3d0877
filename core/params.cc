#include "core/params.h"

#include <cmath>
#include <limits>
#include <set>
#include <sstream>

namespace geo {

namespace {

std::string type_name(const nlohmann::json& value) { return value.type_name(); }

/// Follows a parse through its callback events to name the field being read when it fails,
/// and rejects a key that appears twice in one object (JSON parsers keep the last silently).
class FieldTracker {
 public:
  bool on_event(nlohmann::json::parse_event_t event, const nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if ((event == E::value || event == E::object_start || event == E::array_start) &&
        !frames_.empty() && frames_.back().array) {
      ++frames_.back().started;
    }
    switch (event) {
      case E::object_start:
        frames_.push_back({false, "", 0, {}});
        break;
      case E::array_start:
        frames_.push_back({true, "", 0, {}});
        break;
      case E::object_end:
      case E::array_end:
        frames_.pop_back();
        break;
      case E::key:
        frames_.back().key = parsed.get<std::string>();
        if (!frames_.back().keys.insert(frames_.back().key).second) {
          throw ConfigError(path(), "appears twice in one object; give each field once");
        }
        break;
      case E::value:
        break;
    }
    return true;
  }

  /// The path of the value the parser was reading (the next element of the innermost array).
  std::string path() const {
    std::string out;
    for (size_t i = 0; i < frames_.size(); ++i) {
      const Frame& f = frames_[i];
      if (f.array) {
        const int index = (i + 1 == frames_.size()) ? f.started : f.started - 1;
        out += "[" + std::to_string(index) + "]";
      } else if (!f.key.empty()) {
        out += (out.empty() ? "" : ".") + f.key;
      }
    }
    return out;
  }

 private:
  struct Frame {
    bool array;
    std::string key;
    int started;
    std::set<std::string> keys;
  };
  std::vector<Frame> frames_;
};

}  // namespace

nlohmann::json parse_config(const std::string& text, const std::string& source) {
  FieldTracker tracker;
  try {
    return nlohmann::json::parse(
        text, [&tracker, &source](int depth, nlohmann::json::parse_event_t event,
                                  nlohmann::json& parsed) {
          if (depth > kMaxConfigDepth) {
            throw ConfigError(source, "nested deeper than " + std::to_string(kMaxConfigDepth) +
                                          " levels: not a config");
          }
          return tracker.on_event(event, parsed);
        });
  } catch (const nlohmann::json::parse_error& e) {
    throw ConfigError(source, std::string("malformed JSON: ") + e.what());
  } catch (const nlohmann::json::out_of_range&) {
    const std::string path = tracker.path();
    throw ConfigError(path.empty() ? source : path,
                      "expected a finite number (this one overflows a double)");
  }
}

std::string join_alternatives(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += (i + 1 == names.size()) ? " or " : ", ";
    out += "\"" + names[i] + "\"";
  }
  return out;
}

std::vector<std::string> Params::keys() const {
  std::vector<std::string> out;
  for (const auto& item : node_.items()) out.push_back(item.key());
  return out;
}

Params::Params(const nlohmann::json& node, std::string path, nlohmann::json* filled)
    : node_(node), path_(std::move(path)), filled_(filled) {
  if (!node_.is_object()) {
    throw ConfigError(path_, "expected an object, got " + type_name(node_));
  }
  if (filled_ != nullptr && !filled_->is_object()) *filled_ = nlohmann::json::object();
}

std::string Params::field(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool Params::has(const std::string& key) {
  used_.insert(key);
  return node_.contains(key);
}

const nlohmann::json& Params::require(const std::string& key) {
  used_.insert(key);
  if (!node_.contains(key)) throw ConfigError(field(key), "required field is missing");
  return node_.at(key);
}

void Params::record(const std::string& key, const nlohmann::json& value) {
  if (filled_ != nullptr) (*filled_)[key] = value;
}

double Params::number(const std::string& key) {
  const nlohmann::json& value = require(key);
  if (!value.is_number())
    throw ConfigError(field(key), "expected a number, got " + type_name(value));
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw ConfigError(field(key), "expected a finite number");
  record(key, x);
  return x;
}

double Params::number(const std::string& key, double fallback) {
  if (!has(key)) {
    record(key, fallback);
    return fallback;
  }
  return number(key);
}

double Params::positive(const std::string& key, double fallback) {
  const double x = number(key, fallback);
  if (!(x > 0.0)) {
    std::ostringstream msg;
    msg << "expected a positive number, got " << x;
    throw ConfigError(field(key), msg.str());
  }
  return x;
}

bool Params::boolean(const std::string& key, bool fallback) {
  used_.insert(key);
  bool b = fallback;
  if (has(key)) {
    const nlohmann::json& value = node_.at(key);
    if (!value.is_boolean())
      throw ConfigError(field(key), "expected true or false, got " + type_name(value));
    b = value.get<bool>();
  }
  record(key, b);
  return b;
}

double Params::bounded(const std::string& key, double fallback, double lo, double hi) {
  const double x = number(key, fallback);
  if (!(x >= lo && x <= hi)) {
    std::ostringstream msg;
    msg << "expected a number in [" << lo << ", " << hi << "], got " << x;
    throw ConfigError(field(key), msg.str());
  }
  return x;
}

int Params::integer(const std::string& key, int fallback, int min, int max) {
  used_.insert(key);
  int n = fallback;
  if (has(key)) {
    const nlohmann::json& value = node_.at(key);
    if (!value.is_number_integer()) {
      throw ConfigError(field(key), "expected an integer, got " +
                                        (value.is_number() ? value.dump() : type_name(value)));
    }
    // Unsigned JSON integers beyond long long would wrap in get<long long>().
    const bool too_large = value.is_number_unsigned() &&
                           value.get<unsigned long long>() > static_cast<unsigned long long>(max);
    const long long raw = too_large ? 0 : value.get<long long>();
    if (too_large || raw < min || raw > max) {
      std::ostringstream msg;
      msg << "expected an integer in [" << min << ", " << max << "], got " << value.dump();
      throw ConfigError(field(key), msg.str());
    }
    n = static_cast<int>(raw);
  }
  record(key, n);
  return n;
}

std::string Params::string(const std::string& key) {
  const nlohmann::json& value = require(key);
  if (!value.is_string())
    throw ConfigError(field(key), "expected a string, got " + type_name(value));
  record(key, value);
  return value.get<std::string>();
}

std::string Params::string(const std::string& key, const std::string& fallback) {
  if (!has(key)) {
    record(key, fallback);
    return fallback;
  }
  return string(key);
}

std::string Params::choice(const std::string& key, std::initializer_list<const char*> choices,
                           const std::string& fallback) {
  const std::string value = string(key, fallback);
  std::vector<std::string> names;
  for (const char* c : choices) {
    if (value == c) return value;
    names.emplace_back(c);
  }
  throw ConfigError(field(key),
                    "unknown value \"" + value + "\"; expected " + join_alternatives(names));
}

Eigen::VectorXd Params::vector(const std::string& key, int expected_size) {
  const nlohmann::json& value = require(key);
  if (!value.is_array()) {
    throw ConfigError(field(key), "expected an array of numbers, got " + type_name(value));
  }
  const int n = static_cast<int>(value.size());
  if (expected_size >= 0 && n != expected_size) {
    std::ostringstream msg;
    msg << "expected " << expected_size << " values, got " << n;
    throw ConfigError(field(key), msg.str());
  }
  if (n == 0) throw ConfigError(field(key), "expected a non-empty array");
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) {
    const nlohmann::json& item = value.at(static_cast<size_t>(i));
    const std::string item_path = field(key) + "[" + std::to_string(i) + "]";
    if (!item.is_number())
      throw ConfigError(item_path, "expected a number, got " + type_name(item));
    x[i] = item.get<double>();
    if (!std::isfinite(x[i])) throw ConfigError(item_path, "expected a finite number");
  }
  record(key, value);
  return x;
}

Params Params::object(const std::string& key) {
  const nlohmann::json& value = require(key);
  nlohmann::json* child = nullptr;
  if (filled_ != nullptr) child = &((*filled_)[key] = nlohmann::json::object());
  return Params(value, field(key), child);
}

Params Params::object(const std::string& key, const nlohmann::json& fallback) {
  if (has(key)) return object(key);
  nlohmann::json* child = nullptr;
  if (filled_ != nullptr) child = &((*filled_)[key] = nlohmann::json::object());
  return Params(fallback, field(key), child);
}

std::vector<Params> Params::objects(const std::string& key, size_t max_count) {
  const nlohmann::json& value = require(key);
  if (!value.is_array() || value.empty()) {
    throw ConfigError(field(key),
                      "expected a non-empty array of objects, got " +
                          (value.is_array() ? std::string("an empty array") : type_name(value)));
  }
  if (value.size() > max_count) {
    throw ConfigError(field(key), "expected at most " + std::to_string(max_count) +
                                      " elements, got " + std::to_string(value.size()));
  }
  nlohmann::json* filled = nullptr;
  if (filled_ != nullptr) {
    filled = &((*filled_)[key] = nlohmann::json::array());
    // Sized before the readers take element pointers: the array does not move afterwards.
    for (size_t i = 0; i < value.size(); ++i) filled->push_back(nlohmann::json::object());
  }
  std::vector<Params> out;
  out.reserve(value.size());
  for (size_t i = 0; i < value.size(); ++i) {
    out.emplace_back(value[i], field(key) + "[" + std::to_string(i) + "]",
                     filled != nullptr ? &(*filled)[i] : nullptr);
  }
  return out;
}

const nlohmann::json& Params::raw(const std::string& key) { return require(key); }

void Params::finish() const {
  std::vector<std::string> accepted(used_.begin(), used_.end());
  for (const auto& item : node_.items()) {
    if (used_.count(item.key()) == 0) {
      throw ConfigError(field(item.key()),
                        "unknown field; accepted here: " + join_alternatives(accepted));
    }
  }
}

}  // namespace geo
