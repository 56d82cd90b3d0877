#pragma once

#include <optional>
#include <sstream>
#include <string>

#include "core/params.h"

namespace geo {

/// An option outside its range, as the options' Check() reports it (Ceres'
/// Solver::Options::IsValid): the option's key in its part's object and what is wrong.
struct OptionError {
  std::string field;
  std::string message;
  /// "field: message", the kInvalidInput message of a solve given such options.
  std::string text() const { return field + ": " + message; }
};

/// OptionError{field, the parts streamed one after the other}.
template <class... Parts>
OptionError option_error(std::string field, const Parts&... parts) {
  std::ostringstream message;
  (message << ... << parts);
  return OptionError{std::move(field), message.str()};
}

/// The options' IsValid(error) from their Check(): true without an error, else false with
/// "field: message" in *error (when given).
inline bool is_valid(const std::optional<OptionError>& error, std::string* text) {
  if (error && text != nullptr) *text = error->text();
  return !error;
}

/// Throws ConfigError at the option's field of `params` when `error` is set.
inline void throw_if(const std::optional<OptionError>& error, const Params& params) {
  if (error) throw ConfigError(params.field(error->field), error->message);
}

}  // namespace geo
