#pragma once

#include <string>

namespace geo {

/// "Linux 6.1.0-18-amd64 x86_64; Intel(R) Xeon(R) ...; 2 cores": what a result was computed on.
std::string machine_description();

/// The current UTC time, ISO 8601 (2026-12-13T08:15:00Z).
std::string utc_timestamp();

}  // namespace geo
