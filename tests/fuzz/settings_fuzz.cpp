// libFuzzer target: config::load_settings() on any text. The invariants are those of
// settings_check.hpp; a violation prints what failed and traps, so libFuzzer keeps the input as a
// crash.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <span>

#include "settings_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (const auto failure =
          gyrogate::fuzz::check_settings(std::span<const std::uint8_t>(data, size))) {
    std::fprintf(stderr, "settings: invariant violated: %s\n", failure->c_str());
    __builtin_trap();
  }
  return 0;
}
