// Turns samples into frame bytes for one layout: the inverse of FrameDecoder, used by the
// simulator and the tests.
//
// Every frame is written whole: sync, fields, trailer, checksum (computed last, over the final
// bytes), reserved bytes 0, and the optional suffix when asked for. Per role:
// - rates and temperature (every temperature field gets temp_degC, so that their mean is it):
//   raw = round((value - physical_offset) / scale) for integer types,
//   the nearest float for float32. A value outside the type's range is clamped to the range
//   (NaN to 0) and reported in EncodeReport::saturated_roles.
// - counter: written modulo the field's counter modulus (wrapping is what counters do; not
//   reported as saturation).
// - status (every status field), latency: clamped to the type's range, reported when clamped.
// - other: written as raw 0.
// The has_* flags of the sample are ignored: each field of the layout is written from the
// corresponding member.
//
// Immutable after construction: encode() may be called from any number of threads at once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "protocol/frame_layout.hpp"
#include "protocol/gyro_sample.hpp"

namespace gyrogate::protocol {

struct EncodeReport {
  std::size_t bytes_written = 0;      // 0 if the output span was too small (nothing written)
  std::uint32_t saturated_roles = 0;  // bit (1 << role) for each field that was clamped

  [[nodiscard]] bool saturated() const { return saturated_roles != 0; }
  [[nodiscard]] bool saturated(FrameFieldRole role) const {
    return (saturated_roles & (1U << static_cast<unsigned>(role))) != 0;
  }
};

class FrameEncoder {
 public:
  // Precondition: layout.validate() is std::nullopt; otherwise throws std::invalid_argument
  // with that message. With append_optional_suffix, each frame is followed by the layout's
  // optional suffix (STIM300: CR LF).
  explicit FrameEncoder(const FrameLayout& layout, bool append_optional_suffix = false);

  // Bytes per encoded frame: the layout length, plus the suffix if appended.
  [[nodiscard]] std::size_t encoded_size() const { return encoded_size_; }
  [[nodiscard]] const FrameLayout& layout() const { return layout_; }

  // Writes one frame to out[0, encoded_size()). Writes nothing if out is smaller.
  [[nodiscard]] EncodeReport encode(const GyroSample& sample, std::span<std::uint8_t> out) const;
  // Appends one frame to `stream`.
  EncodeReport append(const GyroSample& sample, std::vector<std::uint8_t>& stream) const;

 private:
  FrameLayout layout_;
  bool append_suffix_ = false;
  std::size_t encoded_size_ = 0;
  std::uint64_t counter_modulus_ = 0;
};

}  // namespace gyrogate::protocol
