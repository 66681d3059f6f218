// Modbus request framing (TCP and RTU) and request PDU parsing, for the gateway's Modbus server:
// what the server checks BEFORE libmodbus' modbus_reply() sees a byte, so that modbus_reply()
// only ever gets a well-formed request of a supported function (libmodbus 3.1.6 trusts the
// request's lengths and byte counts; see /work/shared/notes/field-facts.md).
//
// Supported function codes: 0x03 read holding registers, 0x04 read input registers, 0x06 write
// single register, 0x10 write multiple registers. Any other is answered with exception 0x01
// ILLEGAL FUNCTION.
//
// Modbus TCP (MBAP header, 7 bytes, then the PDU without its unit id):
//   bytes 0-1 transaction id (echoed), 2-3 protocol id (must be 0), 4-5 length = the bytes that
//   follow (unit id + PDU) in [2, 254], 6 unit id. An ADU is 6 + length bytes (8..260).
//   frame_modbus_tcp() looks at the bytes buffered for one connection and says: need more,
//   complete ADU of N bytes at the front, or invalid (a protocol id other than 0 or a length
//   out of range: the byte stream cannot be resynchronised, so close the connection).
//
// Modbus RTU (address, PDU, CRC-16/MODBUS low byte first; at most 256 bytes):
//   The length comes from the function code: 0x03, 0x04, 0x06: 8 bytes; 0x10: 9 + byte count
//   (byte 6). Any other function code: the shortest length in [4, 256] whose last two bytes are
//   the CRC of the bytes before them (the server answers such a frame with exception 0x01).
//   frame_modbus_rtu() looks at the bytes buffered from the line and says: need more, complete
//   frame of N bytes at the front (CRC checked), or invalid (a bad CRC, an impossible length,
//   256 bytes without a CRC match, or a front that still needs bytes while a complete,
//   CRC-correct frame of a supported function already follows it): drop the FIRST byte and try
//   again (resynchronisation). A frame whose CRC fails is never answered (the Modbus serial line
//   rule). The one case framing cannot settle, noise at the front that asks for more bytes with
//   nothing whole behind it, is the caller's: RTU frames end in silence, so the server drops
//   what it holds when the line has been quiet too long (ModbusServerOptions::rtu_frame_gap).
//   frame_modbus_rtu() starts from scratch at each call (a CRC per candidate length): the
//   server frames its line with protocol/modbus_rtu_framer.hpp, which applies these rules after
//   every byte with bounded work per byte; this function stays their reference.
//
// PDU parsing (parse_modbus_pdu), in the Modbus specification's order; every failure is
// exception 0x03 ILLEGAL DATA VALUE ("the implied length is incorrect") except an unsupported
// function (0x01):
//   0x03 / 0x04: exactly 5 bytes (function, address, quantity); quantity 1..125.
//   0x06:        exactly 5 bytes (function, address, value); quantity is 1.
//   0x10:        at least 6 bytes (function, address, quantity, byte count); quantity 1..123;
//                byte count == 2 * quantity; exactly 6 + byte count bytes.
// Address ranges are not checked here: that is validate_read() / validate_holding_write() of
// protocol/modbus_register_map.hpp.
//
// Plain data and pure functions; no I/O, no state, no allocation except for a rejection's
// reason text: callable from any thread.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <variant>

#include "protocol/modbus_register_map.hpp"

namespace gyrogate::protocol {

// Function codes of the Modbus application protocol (libmodbus MODBUS_FC_*).
inline constexpr std::uint8_t kModbusFcReadHoldingRegisters = 0x03;
inline constexpr std::uint8_t kModbusFcReadInputRegisters = 0x04;
inline constexpr std::uint8_t kModbusFcWriteSingleRegister = 0x06;
inline constexpr std::uint8_t kModbusFcWriteMultipleRegisters = 0x10;

// The function codes gyrogate answers (the four above); any other gets exception 01.
[[nodiscard]] constexpr bool is_supported_modbus_function(std::uint8_t function) {
  return function == kModbusFcReadHoldingRegisters || function == kModbusFcReadInputRegisters ||
         function == kModbusFcWriteSingleRegister || function == kModbusFcWriteMultipleRegisters;
}

// TCP: MBAP header bytes (unit id included), the MBAP length field's range, the largest ADU.
inline constexpr std::size_t kModbusMbapHeaderLength = 7;
inline constexpr std::uint16_t kModbusMbapMinLength = 2;    // unit id + function code
inline constexpr std::uint16_t kModbusMbapMaxLength = 254;  // unit id + 253-byte PDU
inline constexpr std::size_t kModbusTcpMaxAduLength = 260;

// RTU: the address byte, the CRC bytes, the shortest and longest frames.
inline constexpr std::size_t kModbusRtuMinAduLength = 4;  // address, function, CRC
inline constexpr std::size_t kModbusRtuMaxAduLength = 256;
inline constexpr std::uint8_t kModbusRtuBroadcastAddress = 0;

enum class ModbusFrameStatus : std::uint8_t {
  kNeedMore,  // the front of the buffer may become a frame: wait for more bytes
  kComplete,  // a whole ADU of `length` bytes is at the front
  kInvalid,   // TCP: close the connection; RTU: drop the first byte and look again
};

struct ModbusTcpFrame {
  ModbusFrameStatus status = ModbusFrameStatus::kNeedMore;
  std::size_t length = 0;            // kComplete: the ADU's bytes (MBAP header included)
  std::uint16_t transaction_id = 0;  // kComplete
  std::uint8_t unit_id = 0;          // kComplete
  std::string reason;                // kInvalid: what is wrong, with the value
};

// The first ADU of the bytes buffered for one TCP connection (see the top of this file).
[[nodiscard]] ModbusTcpFrame frame_modbus_tcp(std::span<const std::uint8_t> buffered);

// The PDU of a complete TCP ADU: the bytes after the MBAP header. Precondition: `adu` is what
// frame_modbus_tcp() reported complete.
[[nodiscard]] std::span<const std::uint8_t> modbus_tcp_pdu(std::span<const std::uint8_t> adu);

struct ModbusRtuFrame {
  ModbusFrameStatus status = ModbusFrameStatus::kNeedMore;
  std::size_t length = 0;     // kComplete: the frame's bytes (address and CRC included)
  std::uint8_t address = 0;   // kComplete: the unit addressed (0 = broadcast)
  std::uint8_t function = 0;  // kComplete
  bool supported = false;     // kComplete: function is one of the four supported codes
  std::string reason;         // kInvalid: what is wrong, with the value
};

// The first frame of the bytes buffered from an RTU line (see the top of this file).
[[nodiscard]] ModbusRtuFrame frame_modbus_rtu(std::span<const std::uint8_t> buffered);

// The PDU of a complete RTU frame: without the address and the CRC. Precondition: `adu` is
// what frame_modbus_rtu() reported complete.
[[nodiscard]] std::span<const std::uint8_t> modbus_rtu_pdu(std::span<const std::uint8_t> adu);

// CRC-16/MODBUS of `bytes` as it goes on the wire after them: low byte first.
[[nodiscard]] std::array<std::uint8_t, 2> modbus_rtu_crc_bytes(std::span<const std::uint8_t> bytes);

// A parsed request of a supported function.
struct ModbusRequest {
  std::uint8_t function = 0;
  std::uint16_t address = 0;   // first register (0-based PDU address)
  std::uint16_t quantity = 0;  // registers read or written (1 for 0x06)
  // Writes (0x06, 0x10): the values in register order, quantity of them; reads: none.
  std::array<std::uint16_t, kModbusMaxWriteRegisters> values{};

  [[nodiscard]] bool is_read() const {
    return function == kModbusFcReadHoldingRegisters || function == kModbusFcReadInputRegisters;
  }
  // The values written (empty for a read).
  [[nodiscard]] std::span<const std::uint16_t> written() const {
    return is_read() ? std::span<const std::uint16_t>{}
                     : std::span<const std::uint16_t>(values.data(), quantity);
  }
  // The table a read addresses; meaningful only when is_read().
  [[nodiscard]] ModbusTable read_table() const {
    return function == kModbusFcReadInputRegisters ? ModbusTable::kInputRegisters
                                                   : ModbusTable::kHoldingRegisters;
  }
};

class [[nodiscard]] ModbusPduResult {
 public:
  ModbusPduResult(ModbusRequest request)  // NOLINT(runtime/explicit)
      : state_(request) {}
  ModbusPduResult(ModbusRejection rejection)  // NOLINT(runtime/explicit)
      : state_(std::move(rejection)) {}

  [[nodiscard]] bool ok() const { return std::holds_alternative<ModbusRequest>(state_); }
  // Only when ok().
  [[nodiscard]] const ModbusRequest& request() const { return std::get<ModbusRequest>(state_); }
  // Only when !ok(): the exception to answer with and why.
  [[nodiscard]] const ModbusRejection& rejection() const {
    return std::get<ModbusRejection>(state_);
  }

 private:
  std::variant<ModbusRequest, ModbusRejection> state_;
};

// A request PDU (function code first) checked as described at the top of this file.
[[nodiscard]] ModbusPduResult parse_modbus_pdu(std::span<const std::uint8_t> pdu);

}  // namespace gyrogate::protocol
