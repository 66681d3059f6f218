#include "protocol/modbus_word_order.hpp"

#include <bit>

namespace gyrogate::protocol {
namespace {

constexpr std::uint16_t swap_bytes(std::uint16_t w) {
  return static_cast<std::uint16_t>((w << 8) | (w >> 8));
}

}  // namespace

std::string_view to_string(ModbusWordOrder order) {
  switch (order) {
    case ModbusWordOrder::kABCD:
      return "ABCD";
    case ModbusWordOrder::kBADC:
      return "BADC";
    case ModbusWordOrder::kCDAB:
      return "CDAB";
    case ModbusWordOrder::kDCBA:
      return "DCBA";
  }
  return "?";
}

std::optional<ModbusWordOrder> parse_modbus_word_order(std::string_view name) {
  for (const ModbusWordOrder o : kModbusWordOrders) {
    if (name == to_string(o)) return o;
  }
  return std::nullopt;
}

std::optional<ModbusWordOrder> modbus_word_order_from_register(std::uint16_t value) {
  if (value >= kModbusWordOrders.size()) return std::nullopt;
  return kModbusWordOrders[value];
}

std::array<std::uint16_t, 2> encode_modbus_uint32(std::uint32_t value, ModbusWordOrder order) {
  const auto ab = static_cast<std::uint16_t>(value >> 16);
  const auto cd = static_cast<std::uint16_t>(value & 0xFFFFU);
  switch (order) {
    case ModbusWordOrder::kABCD:
      return {ab, cd};
    case ModbusWordOrder::kBADC:
      return {swap_bytes(ab), swap_bytes(cd)};
    case ModbusWordOrder::kCDAB:
      return {cd, ab};
    case ModbusWordOrder::kDCBA:
      return {swap_bytes(cd), swap_bytes(ab)};
  }
  return {ab, cd};
}

std::uint32_t decode_modbus_uint32(std::uint16_t r0, std::uint16_t r1, ModbusWordOrder order) {
  std::uint16_t ab = r0;
  std::uint16_t cd = r1;
  switch (order) {
    case ModbusWordOrder::kABCD:
      break;
    case ModbusWordOrder::kBADC:
      ab = swap_bytes(r0);
      cd = swap_bytes(r1);
      break;
    case ModbusWordOrder::kCDAB:
      ab = r1;
      cd = r0;
      break;
    case ModbusWordOrder::kDCBA:
      ab = swap_bytes(r1);
      cd = swap_bytes(r0);
      break;
  }
  return (std::uint32_t{ab} << 16) | cd;
}

std::array<std::uint16_t, 2> encode_modbus_int32(std::int32_t value, ModbusWordOrder order) {
  return encode_modbus_uint32(static_cast<std::uint32_t>(value), order);
}

std::int32_t decode_modbus_int32(std::uint16_t r0, std::uint16_t r1, ModbusWordOrder order) {
  return static_cast<std::int32_t>(decode_modbus_uint32(r0, r1, order));
}

std::array<std::uint16_t, 2> encode_modbus_float32(float value, ModbusWordOrder order) {
  return encode_modbus_uint32(std::bit_cast<std::uint32_t>(value), order);
}

float decode_modbus_float32(std::uint16_t r0, std::uint16_t r1, ModbusWordOrder order) {
  return std::bit_cast<float>(decode_modbus_uint32(r0, r1, order));
}

}  // namespace gyrogate::protocol
