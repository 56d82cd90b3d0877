// libFuzzer target: the config loader (fuzz/harness.h, load_config_bytes).
#include <cstddef>
#include <cstdint>

#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  geo::fuzz::load_config_bytes(data, size);
  return 0;
}
