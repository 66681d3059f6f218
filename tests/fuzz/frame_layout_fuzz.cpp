// libFuzzer target: the declarative frame layout parser: the input as a [frame.layout] table of
// config::load_settings(). The invariants are those of frame_layout_check.hpp; a violation prints
// what failed and traps, so libFuzzer keeps the input as a crash.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <span>

#include "frame_layout_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (const auto failure =
          gyrogate::fuzz::check_frame_layout(std::span<const std::uint8_t>(data, size))) {
    std::fprintf(stderr, "frame_layout: invariant violated: %s\n", failure->c_str());
    __builtin_trap();
  }
  return 0;
}
