// libFuzzer target: the three frame presets' FrameDecoder, stream cut at input-derived positions.
// The invariants are those of frame_decoder_check.hpp; a violation prints what failed and traps, so
// libFuzzer keeps the input as a crash.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <span>

#include "frame_decoder_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (const auto failure =
          gyrogate::fuzz::check_frame_decoder(std::span<const std::uint8_t>(data, size))) {
    std::fprintf(stderr, "frame_decoder: invariant violated: %s\n", failure->c_str());
    __builtin_trap();
  }
  return 0;
}
