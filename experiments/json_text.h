#pragma once
/// The text of a result file: JSON indented one space per level (as `json::dump(1)`), except that
/// an array whose elements are all scalars is written on one line. A trajectory's sample (the n
/// values of q at one time) is then one line, and a result file is about 40% smaller than with
/// one number per line; the values are the same shortest round-trip decimals either way
/// (docs/reference.md, "Result").

#include <string>

#include <nlohmann/json.hpp>

namespace geo {

/// `value` as text, without a final newline. Throws nlohmann::json::type_error on a string
/// that is not UTF-8, as json::dump does.
std::string format_json(const nlohmann::json& value);

}  // namespace geo
