// Built-in frame layouts for publicly documented gyro datagrams (sources and facts:
// shared/notes/field-facts.md). Byte offsets count from 0; all multi-byte values big-endian.
//
// The STIM300 family: Sensonor STIM300 normal-mode datagrams, one preset per datagram content
// (protocol/stim300_datagram.hpp has the block structure, the units and the derived offsets):
//   preset                       id    bytes  CRC dummy bytes
//   stim300_rate                 0x90  18     2   rates
//   stim300_rate_acc             0x91  28     0   + accelerations
//   stim300_rate_incl            0x92  28     0   + inclinations
//   stim300_rate_acc_incl        0x93  38     2   + accelerations, inclinations
//   stim300_rate_temp            0x94  25     3   + gyro temperatures
//   stim300_rate_acc_temp        0xA5  42     2   + accelerations, gyro and acc temperatures
//   stim300_rate_incl_temp       0xA6  42     2   + inclinations, gyro and incl temperatures
//   stim300_rate_acc_incl_temp   0xA7  59     1   + acc, incl, and all three temperatures
// Fields: rate_x, rate_y, rate_z (int24, 2^-14 deg/s: the angular-rate output unit; in
// incremental-angle mode the same bits mean 2^-21 deg and no preset applies), gyro_status;
// acc_x/y/z, acc_status; incl_x/y/z, incl_status; gyro_temp_x/y/z, gyro_temp_status;
// acc_temp_*, incl_temp_*; counter (modulo 256), latency (us). Every status byte has role status
// with the default rule (0 = all OK): a fault of any block sets the gateway's gyro status. The
// three gyro temperatures have role temperature (the model gets their mean); accelerations,
// inclinations and the other temperatures have role other (described, not decoded; the
// accelerations' scale is that of a 10 g part). CRC-32/MPEG-2 over every byte before it, padded
// with zero bytes to a multiple of 4; optional suffix CR LF. The 0x90 datagram, for example:
//   0 identifier | 1-3, 4-6, 7-9 rate X, Y, Z | 10 gyro status | 11 counter | 12-13 latency |
//   14-17 CRC over bytes 0-13 + 2 zero bytes
//
// "kvh_dsp1760": KVH DSP-1760 normal-mode message, 36 bytes
//   0-3    header FE 81 FF 55 (sync)
//   4-15   rates X, Y, Z float32. Assumption: the unit is deg/s, i.e. the gyro is configured
//          for rate output (=rotfmt RATE) in degrees (=rotunits DEG). In delta-angle or radian
//          configurations the same bytes mean something else: use a config layout then.
//   16-27  reserved here (accelerations on the IMU variants; not decoded)
//   28     status (bit n set: axis n valid). "All OK" for the gateway: bits 0 and 1 set (X
//          and Y valid), status_ok_mask 0x03 = value. The gateway publishes X, Y and (in its z
//          frame) Z, but the rule leaves bit 2 out so that the preset also fits two-axis units:
//          for a three-axis unit whose Z validity must count, use a layout with mask 0x07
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
// "epson_g370pdf1_burst32": the same burst with 32-bit temperature, gyro and accel outputs
// (the IMU's 32-bit output selected for them), 36 bytes
//   0      0x80 | 1-2 ND/EA flags uint16 (as above) | 3-6 temperature int32 (scale and offset
//   of the 16-bit value / 65536: the 32-bit value is the 16-bit one with 16 more bits below)
//   7-18   gyro X, Y, Z int32, 0.0151515 / 65536 deg/s per LSB
//   19-30  accel X, Y, Z int32, 0.4 / 65536 mG per LSB (role other) | 31-32 COUNT uint16
//   33-34  checksum: 16-bit sum of the big-endian words in bytes 1-32 | 35 0x0D
//
// Epson presets: the gateway does not configure the IMU. It must be set to send bursts on its
// own (UART auto mode, with the flags, temperature, gyro, accel and COUNT outputs enabled and
// no others, at the bit width of the preset) before the gateway reads it.
//
// Pure functions; callable from any thread.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "protocol/frame_layout.hpp"
#include "protocol/stim300_datagram.hpp"

namespace gyrogate::protocol {

inline constexpr double kStim300RateScaleDpsPerLsb = stim300::kRateLsbDps;  // 2^-14 deg/s
inline constexpr double kEpsonG370Pdf1GyroScaleDpsPerLsb = 0.0151515;
inline constexpr double kEpsonG370Pdf1TempScaleDegCPerLsb = -0.0037918;
inline constexpr double kEpsonG370Pdf1TempOffsetDegC = 25.0 + 2634.0 * 0.0037918;
inline constexpr double kEpsonG370Pdf1AccelScaleMgPerLsb = 0.4;

// The STIM300 datagram `id` (the table above); stim300_rate_layout() is 0x90.
[[nodiscard]] FrameLayout stim300_layout(stim300::DatagramId id);
[[nodiscard]] FrameLayout stim300_rate_layout();
[[nodiscard]] FrameLayout kvh_dsp1760_layout();
[[nodiscard]] FrameLayout epson_g370pdf1_burst_layout();
[[nodiscard]] FrameLayout epson_g370pdf1_burst32_layout();

// The names find_frame_preset() knows, in a stable order.
[[nodiscard]] std::span<const std::string_view> frame_preset_names();

// A reader's name for a built-in preset's frames, for messages ("STIM300 datagram 0x93 (rates,
// accelerations, inclinations)", "KVH DSP-1760 message", ...); the name itself for any other.
[[nodiscard]] std::string_view frame_preset_title(std::string_view name);

// The preset called `name` (exact). For an unknown name: std::nullopt, and *error (if not
// null) is set to "unknown frame preset 'x'; known presets: stim300_rate, kvh_dsp1760, ...".
[[nodiscard]] std::optional<FrameLayout> find_frame_preset(std::string_view name,
                                                           std::string* error = nullptr);

}  // namespace gyrogate::protocol
