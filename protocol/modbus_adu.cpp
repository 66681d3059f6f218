#include "protocol/modbus_adu.hpp"

#include <algorithm>
#include <string_view>

#include "protocol/checksum.hpp"

namespace gyrogate::protocol {
namespace {

std::uint16_t big_endian_u16(std::span<const std::uint8_t> bytes, std::size_t at) {
  return static_cast<std::uint16_t>((bytes[at] << 8) | bytes[at + 1]);
}

std::string hex(unsigned value, int digits) {
  static constexpr std::string_view kDigits = "0123456789ABCDEF";
  std::string out = "0x";
  for (int i = digits - 1; i >= 0; --i) out += kDigits[(value >> (4 * i)) & 0xFU];
  return out;
}

bool crc_matches(std::span<const std::uint8_t> frame) {
  const std::size_t n = frame.size();
  const std::array<std::uint8_t, 2> crc = modbus_rtu_crc_bytes(frame.first(n - 2));
  return frame[n - 2] == crc[0] && frame[n - 1] == crc[1];
}

ModbusRejection illegal_value(std::string reason) {
  return ModbusRejection{ModbusExceptionCode::kIllegalDataValue, std::move(reason)};
}

std::string function_name(std::uint8_t function) { return "function " + hex(function, 2); }

// The length of the supported-function frame at the front of `bytes` when the bytes for it
// are there (0 otherwise), without checking its CRC.
std::size_t supported_frame_length(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 2) return 0;
  const std::uint8_t function = bytes[1];
  if (function == kModbusFcReadHoldingRegisters || function == kModbusFcReadInputRegisters ||
      function == kModbusFcWriteSingleRegister) {
    return bytes.size() >= 8 ? 8 : 0;
  }
  if (function == kModbusFcWriteMultipleRegisters && bytes.size() >= 7) {
    const std::size_t length = 9 + std::size_t{bytes[6]};
    return bytes.size() >= length ? length : 0;
  }
  return 0;
}

// The offset (> 0) of the first complete, CRC-correct frame of a supported function after the
// front of `bytes`, or 0 when there is none.
std::size_t later_complete_frame(std::span<const std::uint8_t> bytes) {
  for (std::size_t k = 1; k + kModbusRtuMinAduLength <= bytes.size(); ++k) {
    const std::span<const std::uint8_t> rest = bytes.subspan(k);
    const std::size_t length = supported_frame_length(rest);
    if (length != 0 && crc_matches(rest.first(length))) return k;
  }
  return 0;
}

// kNeedMore, unless a complete frame follows the front: then the front is noise.
ModbusRtuFrame need_more_or_noise(std::span<const std::uint8_t> buffered) {
  ModbusRtuFrame out;
  if (const std::size_t k = later_complete_frame(buffered); k != 0) {
    out.status = ModbusFrameStatus::kInvalid;
    out.reason = "a complete frame follows at byte " + std::to_string(k) +
                 ": the bytes before it are not a frame";
  }
  return out;
}

}  // namespace

ModbusTcpFrame frame_modbus_tcp(std::span<const std::uint8_t> buffered) {
  ModbusTcpFrame out;
  if (buffered.size() >= 4) {
    const std::uint16_t protocol_id = big_endian_u16(buffered, 2);
    if (protocol_id != 0) {
      out.status = ModbusFrameStatus::kInvalid;
      out.reason = "MBAP protocol id " + hex(protocol_id, 4) + " is not 0 (Modbus)";
      return out;
    }
  }
  if (buffered.size() < 6) return out;
  const std::uint16_t length = big_endian_u16(buffered, 4);
  if (length < kModbusMbapMinLength || length > kModbusMbapMaxLength) {
    out.status = ModbusFrameStatus::kInvalid;
    out.reason = "MBAP length " + std::to_string(length) + " is out of range [" +
                 std::to_string(kModbusMbapMinLength) + ", " +
                 std::to_string(kModbusMbapMaxLength) + "]";
    return out;
  }
  const std::size_t total = 6 + std::size_t{length};
  if (buffered.size() < total) return out;
  out.status = ModbusFrameStatus::kComplete;
  out.length = total;
  out.transaction_id = big_endian_u16(buffered, 0);
  out.unit_id = buffered[6];
  return out;
}

std::span<const std::uint8_t> modbus_tcp_pdu(std::span<const std::uint8_t> adu) {
  return adu.subspan(kModbusMbapHeaderLength);
}

std::array<std::uint8_t, 2> modbus_rtu_crc_bytes(std::span<const std::uint8_t> bytes) {
  const std::uint32_t crc = compute_checksum(ChecksumKind::kCrc16Modbus, bytes);
  return {static_cast<std::uint8_t>(crc & 0xFFU), static_cast<std::uint8_t>((crc >> 8) & 0xFFU)};
}

ModbusRtuFrame frame_modbus_rtu(std::span<const std::uint8_t> buffered) {
  ModbusRtuFrame out;
  if (buffered.size() < 2) return out;
  const std::uint8_t function = buffered[1];
  std::size_t length = 0;
  if (function == kModbusFcReadHoldingRegisters || function == kModbusFcReadInputRegisters ||
      function == kModbusFcWriteSingleRegister) {
    length = 8;
  } else if (function == kModbusFcWriteMultipleRegisters) {
    if (buffered.size() < 7) return need_more_or_noise(buffered);
    length = 9 + std::size_t{buffered[6]};
    if (length > kModbusRtuMaxAduLength) {
      out.status = ModbusFrameStatus::kInvalid;
      out.reason = "function 0x10 byte count " + std::to_string(buffered[6]) +
                   " makes a frame longer than 256 bytes";
      return out;
    }
  } else {
    // Unknown function: the shortest plausible length whose CRC checks.
    const std::size_t limit = std::min(buffered.size(), kModbusRtuMaxAduLength);
    for (std::size_t n = kModbusRtuMinAduLength; n <= limit; ++n) {
      if (crc_matches(buffered.first(n))) {
        out.status = ModbusFrameStatus::kComplete;
        out.length = n;
        out.address = buffered[0];
        out.function = function;
        out.supported = false;
        return out;
      }
    }
    if (buffered.size() >= kModbusRtuMaxAduLength) {
      out.status = ModbusFrameStatus::kInvalid;
      out.reason = function_name(function) + ": no CRC-16/MODBUS match within 256 bytes";
      return out;
    }
    return need_more_or_noise(buffered);
  }
  if (buffered.size() < length) return need_more_or_noise(buffered);
  const std::span<const std::uint8_t> frame = buffered.first(length);
  if (!crc_matches(frame)) {
    const std::array<std::uint8_t, 2> crc = modbus_rtu_crc_bytes(frame.first(length - 2));
    out.status = ModbusFrameStatus::kInvalid;
    out.reason = function_name(function) + " frame of " + std::to_string(length) + " bytes: CRC " +
                 hex(static_cast<unsigned>(frame[length - 2] | (frame[length - 1] << 8)), 4) +
                 " received, " + hex(static_cast<unsigned>(crc[0] | (crc[1] << 8)), 4) +
                 " computed";
    return out;
  }
  out.status = ModbusFrameStatus::kComplete;
  out.length = length;
  out.address = buffered[0];
  out.function = function;
  out.supported = true;
  return out;
}

std::span<const std::uint8_t> modbus_rtu_pdu(std::span<const std::uint8_t> adu) {
  return adu.subspan(1, adu.size() - 3);
}

ModbusPduResult parse_modbus_pdu(std::span<const std::uint8_t> pdu) {
  if (pdu.empty()) return illegal_value("empty PDU (no function code)");
  const std::uint8_t function = pdu[0];
  if (!is_supported_modbus_function(function)) {
    return ModbusRejection{
        ModbusExceptionCode::kIllegalFunction,
        function_name(function) + " is not supported (only 0x03, 0x04, 0x06, 0x10)"};
  }
  const auto wrong_size = [&](std::size_t expected) {
    return illegal_value(function_name(function) + ": PDU of " + std::to_string(pdu.size()) +
                         " bytes, expected " + std::to_string(expected));
  };
  ModbusRequest request;
  request.function = function;
  if (function == kModbusFcWriteMultipleRegisters) {
    if (pdu.size() < 6) return wrong_size(6);
  } else if (pdu.size() != 5) {
    return wrong_size(5);
  }
  request.address = big_endian_u16(pdu, 1);

  if (function == kModbusFcWriteSingleRegister) {
    request.quantity = 1;
    request.values[0] = big_endian_u16(pdu, 3);
    return request;
  }
  const std::uint16_t quantity = big_endian_u16(pdu, 3);
  const std::uint16_t max_quantity = function == kModbusFcWriteMultipleRegisters
                                         ? kModbusMaxWriteRegisters
                                         : kModbusMaxReadRegisters;
  if (quantity < 1 || quantity > max_quantity) {
    return illegal_value(function_name(function) + ": quantity " + std::to_string(quantity) +
                         " is out of range [1, " + std::to_string(max_quantity) + "]");
  }
  request.quantity = quantity;
  if (function != kModbusFcWriteMultipleRegisters) return request;

  const std::size_t byte_count = pdu[5];
  if (byte_count != 2 * std::size_t{quantity}) {
    return illegal_value("function 0x10: byte count " + std::to_string(byte_count) +
                         " is not 2 * quantity " + std::to_string(quantity));
  }
  if (pdu.size() != 6 + byte_count) return wrong_size(6 + byte_count);
  for (std::size_t i = 0; i < quantity; ++i) request.values[i] = big_endian_u16(pdu, 6 + 2 * i);
  return request;
}

}  // namespace gyrogate::protocol
