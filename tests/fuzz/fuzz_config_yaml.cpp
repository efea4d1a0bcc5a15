// libFuzzer target: earol::fuzz::config_yaml (tests/fuzz/fuzz_entries.hpp).
#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  earol::fuzz::config_yaml(data, size);
  return 0;
}
