// libFuzzer target: earol::fuzz::bag (tests/fuzz/fuzz_entries.hpp).
#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  earol::fuzz::bag(data, size);
  return 0;
}
