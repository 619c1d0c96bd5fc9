// libFuzzer target: see fuzz/harness.hpp (sawopt::fuzz::evaluate_document) for what it checks.
#include <cstddef>
#include <cstdint>

#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sawopt::fuzz::evaluate_document(data, size);
  return 0;
}
