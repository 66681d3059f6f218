// Built-in frame layouts for publicly documented gyro datagrams (sources and facts:
// shared/notes/field-facts.md). Byte offsets count from 0; all multi-byte values big-endian.
//
// "stim300_rate": Sensonor STIM300, normal-mode datagram 0x90 (rates only), 18 bytes
//   0      identifier 0x90 (sync)
//   1-3    rate X   int24, 2^-14 deg/s per LSB (angular-rate output unit; in incremental-angle
//   4-6    rate Y   int24   mode the same bits mean 2^-21 deg and this preset does not apply)
//   7-9    rate Z   int24
//   10     gyro status (0 = OK: the default rule, status_ok_mask 0xFFFF, status_ok_value 0)
//   11     counter, modulo 256
//   12-13  latency, microseconds
//   14-17  CRC-32/MPEG-2 over bytes 0-13 followed by 2 zero dummy bytes (pad to multiple of 4)
//   optional suffix CR LF (0x0D 0x0A), sent when the datagram is configured with it.
//
// "kvh_dsp1760": KVH DSP-1760 normal-mode message, 36 bytes
//   0-3    header FE 81 FF 55 (sync)
//   4-15   rates X, Y, Z float32. Assumption: the unit is deg/s, i.e. the gyro is configured
//          for rate output (=rotfmt RATE) in degrees (=rotunits DEG). In delta-angle or radian
//          configurations the same bytes mean something else: use a config layout then.
//   16-27  reserved here (accelerations on the IMU variants; not decoded)
//   28     status (bit n set: axis n valid). "All OK" for the gateway: bits 0 and 1 set (X
//          and Y valid; the gateway publishes only X and Y), status_ok_mask 0x03 = value
//   29     sequence number 0..127 (counter, modulo 128)
//   30-31  temperature int16, assumed whole degC (=tempunits C)
//   32-35  CRC-32/MPEG-2 over bytes 0-31 (poly 0x04C11DB7, init 0xFFFFFFFF, no final XOR)
//
// "epson_g370pdf1_burst": Epson M-G370PDF1 UART burst with 16-bit outputs, 22 bytes
//   0      0x80 (sync: the burst header / register address)
//   1-2    ND/EA flags uint16 (status). "All OK": the EA bit (bit 0, "error all") clear,
//          status_ok_mask 0x0001, status_ok_value 0; the ND (new data) bits may be anything
//   3-4    temperature int16: degC = (raw - 2634) * -0.0037918 + 25, i.e. scale -0.0037918
//          and physical_offset 25 + 2634 * 0.0037918 = 34.9876012
//   5-10   gyro X, Y, Z int16, 0.0151515 deg/s per LSB (G370PDF1 16-bit scale; other M-G3xx
//          parts have other scales)
//   11-16  accel X, Y, Z int16, 0.4 mG per LSB (role other: not decoded)
//   17-18  COUNT uint16, modulo 65536, assumed +1 per burst (set counter_step if the part
//          counts internal samples between bursts)
//   19-20  checksum: 16-bit sum of the big-endian words in bytes 1-18
//   21     0x0D (trailer / delimiter)
//
// Pure functions; callable from any thread.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "protocol/frame_layout.hpp"

namespace gyrogate::protocol {

inline constexpr double kStim300RateScaleDpsPerLsb = 1.0 / 16384.0;  // 2^-14 deg/s
inline constexpr double kEpsonG370Pdf1GyroScaleDpsPerLsb = 0.0151515;
inline constexpr double kEpsonG370Pdf1TempScaleDegCPerLsb = -0.0037918;
inline constexpr double kEpsonG370Pdf1TempOffsetDegC = 25.0 + 2634.0 * 0.0037918;
inline constexpr double kEpsonG370Pdf1AccelScaleMgPerLsb = 0.4;

[[nodiscard]] FrameLayout stim300_rate_layout();
[[nodiscard]] FrameLayout kvh_dsp1760_layout();
[[nodiscard]] FrameLayout epson_g370pdf1_burst_layout();

// The names find_frame_preset() knows, in a stable order.
[[nodiscard]] std::span<const std::string_view> frame_preset_names();

// The preset called `name` (exact). For an unknown name: std::nullopt, and *error (if not
// null) is set to "unknown frame preset 'x'; known presets: stim300_rate, kvh_dsp1760, ...".
[[nodiscard]] std::optional<FrameLayout> find_frame_preset(std::string_view name,
                                                           std::string* error = nullptr);

}  // namespace gyrogate::protocol
