// libFuzzer target: `geodesic report`'s readers of result and JSON Lines files (fuzz/harness.h,
// report_bytes).
#include <cstddef>
#include <cstdint>

#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  geo::fuzz::report_bytes(data, size);
  return 0;
}
