// CRC-16/MODBUS (poly 0x8005 reflected = 0xA001, init 0xFFFF, no final xor), one byte per table
// look-up: the one implementation behind ChecksumKind::kCrc16Modbus (gyro frames), the Modbus RTU
// frame check (modbus_rtu_crc_bytes) and the RTU framer's running CRC. Pure; any thread.
#pragma once

#include <array>
#include <cstdint>

namespace gyrogate::protocol {

inline constexpr std::uint16_t kCrc16ModbusInit = 0xFFFF;

namespace detail {
constexpr std::array<std::uint16_t, 256> make_crc16_modbus_table() {
  std::array<std::uint16_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t crc = i;
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 1U) != 0 ? (crc >> 1) ^ 0xA001U : crc >> 1;
    table[i] = static_cast<std::uint16_t>(crc);
  }
  return table;
}
inline constexpr std::array<std::uint16_t, 256> kCrc16ModbusTable = make_crc16_modbus_table();
}  // namespace detail

// The CRC after `byte`, from the CRC before it (kCrc16ModbusInit before the first byte).
[[nodiscard]] constexpr std::uint16_t crc16_modbus_step(std::uint16_t crc, std::uint8_t byte) {
  return static_cast<std::uint16_t>((crc >> 8) ^ detail::kCrc16ModbusTable[(crc ^ byte) & 0xFFU]);
}

static_assert(crc16_modbus_step(crc16_modbus_step(kCrc16ModbusInit, 0x01), 0x03) != 0,
              "the table is built at compile time");

}  // namespace gyrogate::protocol
