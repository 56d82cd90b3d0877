#include "experiments/json_text.h"

#include <algorithm>

namespace geo {
namespace {

using nlohmann::json;

bool is_scalar_array(const json& value) {
  return value.is_array() &&
         std::all_of(value.begin(), value.end(), [](const json& v) { return v.is_primitive(); });
}

void append(const json& value, int depth, std::string& out) {
  if (value.is_primitive() || value.empty() || is_scalar_array(value)) {
    if (!is_scalar_array(value)) {
      out += value.dump();
      return;
    }
    out += '[';
    for (auto it = value.begin(); it != value.end(); ++it) {
      if (it != value.begin()) out += ", ";
      out += it->dump();
    }
    out += ']';
    return;
  }
  const std::string inner(depth + 1, ' ');
  const bool object = value.is_object();
  out += object ? '{' : '[';
  bool first = true;
  for (auto it = value.begin(); it != value.end(); ++it) {
    out += first ? "\n" : ",\n";
    first = false;
    out += inner;
    if (object) {
      out += json(it.key()).dump();
      out += ": ";
    }
    append(*it, depth + 1, out);
  }
  out += '\n';
  out.append(depth, ' ');
  out += object ? '}' : ']';
}

}  // namespace

std::string format_json(const json& value) {
  std::string out;
  append(value, 0, out);
  return out;
}

}  // namespace geo
