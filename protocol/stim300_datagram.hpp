// Wire format of the Sensonor STIM300's normal-mode datagrams (constexpr values only).
//
// Sources (shared/notes/field-facts.md; read, not copied): the STIM300 datasheet TS1524 as
// summarised by vortexntnu/stim300-driver (`src/stim300_constants.h`: identifiers, dummy bytes,
// `src/datagram_parser.cpp`: block order) and geirhovland/stim300 (`stim300_read.py`: byte
// offsets of the full datagram, checked against the ones derived here). Older datasheet
// revisions (B, C) used 0x94-0x97 for the temperature datagrams with other contents; these are
// the identifiers of revision D and later.
//
// A datagram is, in this order (every multi-byte value big-endian, two's complement if signed):
//   identifier                1 byte   (the datagram content, DatagramId below)
//   gyro block                10 bytes: rate X, Y, Z int24 (kRateLsbDps), status byte
//   accelerometer block       10 bytes: X, Y, Z int24 (kAcc10gLsbG), status byte  [acc]
//   inclinometer block        10 bytes: X, Y, Z int24 (kInclLsbG), status byte    [incl]
//   temperature blocks        7 bytes per sensor present above, same order (gyro, acc, incl):
//                             X, Y, Z int16 (kTempLsbDegC), status byte           [temp]
//   counter                   1 byte, +1 per datagram, modulo 256
//   latency                   2 bytes, unsigned, microseconds (sampling to transmission)
//   CRC                       4 bytes: CRC-32, poly 0x04C11DB7, init 0xFFFFFFFF, not reflected,
//                             no final XOR, over every byte before it followed by zero dummy
//                             bytes up to a multiple of 4 (kCrc32Mpeg2, pad_to_multiple 4)
//   CR LF                     optional, when the unit is configured with it; not in length()
// A status byte is 0 when everything it covers is OK (any bit set: a fault of that block).
// AUX datagrams (0x98-0x9F, 0xAD-0xAF: one more 4-byte block) and the configuration datagrams
// (0xBC, 0xBD) are not covered here.
#pragma once

#include <cstddef>
#include <cstdint>

namespace gyrogate::protocol::stim300 {

// Datagram identifiers of normal mode (the first byte of every datagram).
enum class DatagramId : std::uint8_t {
  kRate = 0x90,             // rates
  kRateAcc = 0x91,          // rates, accelerations
  kRateIncl = 0x92,         // rates, inclinations
  kRateAccIncl = 0x93,      // rates, accelerations, inclinations
  kRateTemp = 0x94,         // rates, gyro temperatures
  kRateAccTemp = 0xA5,      // rates, accelerations, gyro and acc temperatures
  kRateInclTemp = 0xA6,     // rates, inclinations, gyro and incl temperatures
  kRateAccInclTemp = 0xA7,  // rates, acc, incl, and the three sensors' temperatures
};

inline constexpr double kRateLsbDps = 1.0 / 16384.0;   // 2^-14 deg/s (angular-rate output unit)
inline constexpr double kAcc10gLsbG = 1.0 / 524288.0;  // 2^-19 g, 10 g parts (2 g: 2^-21,
                                                       // 5 g: 2^-20, 30 g: 2^-18, 80 g: 2^-16)
inline constexpr double kInclLsbG = 1.0 / 4194304.0;   // 2^-22 g
inline constexpr double kTempLsbDegC = 1.0 / 256.0;    // 2^-8 degC

inline constexpr std::size_t kIdentifierBytes = 1;
inline constexpr std::size_t kInertialValueBytes = 3;                            // int24
inline constexpr std::size_t kInertialBlockBytes = 3 * kInertialValueBytes + 1;  // + status
inline constexpr std::size_t kTemperatureValueBytes = 2;                         // int16
inline constexpr std::size_t kTemperatureBlockBytes = 3 * kTemperatureValueBytes + 1;
inline constexpr std::size_t kCounterBytes = 1;
inline constexpr std::size_t kLatencyBytes = 2;
inline constexpr std::size_t kCrcBytes = 4;
inline constexpr std::size_t kCrcPadMultiple = 4;

// What a datagram holds besides the rates.
struct Content {
  bool acc = false;
  bool incl = false;
  bool temp = false;
};

[[nodiscard]] constexpr Content content_of(DatagramId id) {
  switch (id) {
    case DatagramId::kRate:
      return {false, false, false};
    case DatagramId::kRateAcc:
      return {true, false, false};
    case DatagramId::kRateIncl:
      return {false, true, false};
    case DatagramId::kRateAccIncl:
      return {true, true, false};
    case DatagramId::kRateTemp:
      return {false, false, true};
    case DatagramId::kRateAccTemp:
      return {true, false, true};
    case DatagramId::kRateInclTemp:
      return {false, true, true};
    case DatagramId::kRateAccInclTemp:
      return {true, true, true};
  }
  return {};
}

// Inertial sensor blocks (gyro, plus acc and incl when present): 1..3.
[[nodiscard]] constexpr std::size_t sensor_blocks(Content c) {
  return 1 + (c.acc ? 1 : 0) + (c.incl ? 1 : 0);
}
// First byte of the gyro, accelerometer, inclinometer block (acc/incl: when present).
inline constexpr std::size_t kGyroBlockOffset = kIdentifierBytes;
[[nodiscard]] constexpr std::size_t acc_block_offset(Content) {
  return kGyroBlockOffset + kInertialBlockBytes;
}
[[nodiscard]] constexpr std::size_t incl_block_offset(Content c) {
  return kGyroBlockOffset + (c.acc ? 2 : 1) * kInertialBlockBytes;
}
// First byte of the temperature blocks (gyro first), when c.temp.
[[nodiscard]] constexpr std::size_t temperature_blocks_offset(Content c) {
  return kGyroBlockOffset + sensor_blocks(c) * kInertialBlockBytes;
}
[[nodiscard]] constexpr std::size_t counter_offset(Content c) {
  return temperature_blocks_offset(c) + (c.temp ? sensor_blocks(c) * kTemperatureBlockBytes : 0);
}
[[nodiscard]] constexpr std::size_t latency_offset(Content c) {
  return counter_offset(c) + kCounterBytes;
}
[[nodiscard]] constexpr std::size_t crc_offset(Content c) {
  return latency_offset(c) + kLatencyBytes;
}
// Bytes per datagram, CR LF excluded.
[[nodiscard]] constexpr std::size_t length(Content c) { return crc_offset(c) + kCrcBytes; }
// Zero bytes appended to the crc_offset(c) covered bytes before the CRC is computed.
[[nodiscard]] constexpr std::size_t crc_dummy_bytes(Content c) {
  return (kCrcPadMultiple - crc_offset(c) % kCrcPadMultiple) % kCrcPadMultiple;
}

// The datasheet's figures, derived from the block structure above.
inline constexpr Content k0x90 = content_of(DatagramId::kRate);
inline constexpr Content k0x91 = content_of(DatagramId::kRateAcc);
inline constexpr Content k0x92 = content_of(DatagramId::kRateIncl);
inline constexpr Content k0x93 = content_of(DatagramId::kRateAccIncl);
inline constexpr Content k0x94 = content_of(DatagramId::kRateTemp);
inline constexpr Content k0xA5 = content_of(DatagramId::kRateAccTemp);
inline constexpr Content k0xA6 = content_of(DatagramId::kRateInclTemp);
inline constexpr Content k0xA7 = content_of(DatagramId::kRateAccInclTemp);
static_assert(length(k0x90) == 18 && counter_offset(k0x90) == 11 && crc_dummy_bytes(k0x90) == 2);
static_assert(length(k0x91) == 28 && counter_offset(k0x91) == 21 && crc_dummy_bytes(k0x91) == 0);
static_assert(length(k0x92) == 28 && incl_block_offset(k0x92) == 11 && crc_dummy_bytes(k0x92) == 0);
static_assert(length(k0x93) == 38 && counter_offset(k0x93) == 31 && latency_offset(k0x93) == 32 &&
              crc_offset(k0x93) == 34 && crc_dummy_bytes(k0x93) == 2);
static_assert(length(k0x94) == 25 && temperature_blocks_offset(k0x94) == 11 &&
              crc_dummy_bytes(k0x94) == 3);
static_assert(length(k0xA5) == 42 && counter_offset(k0xA5) == 35 && crc_dummy_bytes(k0xA5) == 2);
static_assert(length(k0xA6) == 42 && crc_dummy_bytes(k0xA6) == 2);
// 0xA7: gyro temperatures at 31-37, acc 38-44, incl 45-51; counter 52; CRC 55-58 (1 dummy byte).
static_assert(length(k0xA7) == 59 && temperature_blocks_offset(k0xA7) == 31 &&
              counter_offset(k0xA7) == 52 && crc_offset(k0xA7) == 55 &&
              crc_dummy_bytes(k0xA7) == 1);

}  // namespace gyrogate::protocol::stim300
