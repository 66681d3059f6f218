// 32-bit values (float32, uint32, int32) in two 16-bit Modbus registers, in the four orders
// libmodbus names (modbus_get_float_abcd, ..._badc, ..._cdab, ..._dcba).
//
// A, B, C, D are the bytes of the value's big-endian representation: A is the most significant
// byte (for a float32, the IEEE-754 binary32 bits: A holds the sign and the high exponent
// bits), D the least significant. A register is a uint16 as the application sees it (libmodbus'
// tab_registers); on the wire each register goes high byte first. Register r0 is the lower
// address:
//
//   order  r0 (high, low)  r1 (high, low)   wire bytes    1.0f = 0x3F800000
//   ABCD   A B             C D              A B C D       r0 0x3F80  r1 0x0000
//   BADC   B A             D C              B A D C       r0 0x803F  r1 0x0000
//   CDAB   C D             A B              C D A B       r0 0x0000  r1 0x3F80
//   DCBA   D C             B A              D C B A       r0 0x0000  r1 0x803F
//
// These are the semantics of libmodbus 3.1.6's modbus_get_float_{abcd,badc,cdab,dcba}, which
// the tests check against the library itself. Beware: the 3.1.6 SETTERS (modbus_set_float_*)
// do not match their names on a little-endian host: they store the bytes A B C D in memory
// order, so the register values come out byte-swapped within each word (modbus_set_float_abcd
// gives what is BADC here, _badc gives ABCD, _cdab gives DCBA, _dcba gives CDAB). This is
// libmodbus issue #757 / #807 (setters and getters not inverse). Use the encoders below, not
// the libmodbus setters.
//
// ABCD (big-endian, "high word first") is what the Modbus application protocol implies and the
// default of most clients; CDAB ("word swapped") is the other common choice.
//
// Pure functions, no state: callable from any thread.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace gyrogate::protocol {

// The numeric values are the holding-register encoding (0..3).
enum class ModbusWordOrder : std::uint8_t { kABCD = 0, kBADC = 1, kCDAB = 2, kDCBA = 3 };

inline constexpr std::array<ModbusWordOrder, 4> kModbusWordOrders = {
    ModbusWordOrder::kABCD, ModbusWordOrder::kBADC, ModbusWordOrder::kCDAB, ModbusWordOrder::kDCBA};

// "ABCD", "BADC", "CDAB", "DCBA".
[[nodiscard]] std::string_view to_string(ModbusWordOrder order);
// The order named exactly (upper case) as to_string() spells it; std::nullopt otherwise.
[[nodiscard]] std::optional<ModbusWordOrder> parse_modbus_word_order(std::string_view name);
// The order whose register value is `value` (0..3); std::nullopt otherwise.
[[nodiscard]] std::optional<ModbusWordOrder> modbus_word_order_from_register(std::uint16_t value);

// Two registers {r0, r1} holding `value` in `order`, and back.
[[nodiscard]] std::array<std::uint16_t, 2> encode_modbus_uint32(std::uint32_t value,
                                                                ModbusWordOrder order);
[[nodiscard]] std::uint32_t decode_modbus_uint32(std::uint16_t r0, std::uint16_t r1,
                                                 ModbusWordOrder order);
// Two's complement.
[[nodiscard]] std::array<std::uint16_t, 2> encode_modbus_int32(std::int32_t value,
                                                               ModbusWordOrder order);
[[nodiscard]] std::int32_t decode_modbus_int32(std::uint16_t r0, std::uint16_t r1,
                                               ModbusWordOrder order);
// The float's bits as they are (a NaN keeps its payload and sign).
[[nodiscard]] std::array<std::uint16_t, 2> encode_modbus_float32(float value,
                                                                 ModbusWordOrder order);
[[nodiscard]] float decode_modbus_float32(std::uint16_t r0, std::uint16_t r1,
                                          ModbusWordOrder order);

}  // namespace gyrogate::protocol
