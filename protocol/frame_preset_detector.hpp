// Recognises a gyro that sends the frames of another built-in preset than the configured one
// (a STIM300 set to datagram 0x93 read with the 0x90 preset): fed the bytes the configured
// decoder could not use, it runs one decoder per other preset over them and names the first
// preset whose frames (sync, length, checksum, trailer all valid) it found kFramesToRecognise
// times.
//
// Candidates: every preset of frame_preset_names() whose layout differs from the configured one
// (names aside; a custom layout equal to a preset does not have that preset for a candidate).
// Pure logic: no clock, no I/O. Constructing it allocates (one decoder per candidate); feed()
// and reset() do not. One thread at a time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "protocol/frame_decoder.hpp"
#include "protocol/frame_layout.hpp"

namespace gyrogate::protocol {

class FramePresetDetector {
 public:
  // Valid frames of one candidate that recognise it (a CRC-32 or a 16-bit sum with sync and
  // trailer checked: random bytes do not pass three times).
  static constexpr std::uint64_t kFramesToRecognise = 3;

  explicit FramePresetDetector(const FrameLayout& configured);

  // Bytes the configured decoder skipped (in stream order; gaps between calls are allowed, a
  // frame split across a gap is simply not found). Nothing happens once a preset is recognised.
  void feed(std::span<const std::uint8_t> bytes);

  // The preset recognised since construction or the last reset() (a name of
  // frame_preset_names(), static storage), or empty.
  [[nodiscard]] std::string_view recognised() const { return recognised_; }
  // Bytes fed since construction or the last reset().
  [[nodiscard]] std::uint64_t bytes_fed() const { return bytes_fed_; }

  // Forgets what was fed (the configured decoder found frames again).
  void reset();

 private:
  struct Candidate {
    std::string_view name;
    FrameDecoder decoder;
  };
  std::vector<Candidate> candidates_;
  std::string_view recognised_;
  std::uint64_t bytes_fed_ = 0;
};

}  // namespace gyrogate::protocol
