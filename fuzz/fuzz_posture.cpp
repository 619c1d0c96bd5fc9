// libFuzzer target: see fuzz/harness.hpp (sawopt::fuzz::posture_loader) for what it checks.
#include <cstddef>
#include <cstdint>

#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sawopt::fuzz::posture_loader(data, size);
  return 0;
}
