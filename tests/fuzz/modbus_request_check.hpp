// The invariants of the modbus_request fuzz target, shared with tests/protocol/fuzz_regressions:
// the Modbus request path of the gateway's server (gateway/modbus_server.cpp) without sockets:
// framing as the server frames (TCP: frame_modbus_tcp() of protocol/modbus_adu.hpp on the
// connection's buffer; RTU: protocol::ModbusRtuFramer fed each read), PDU parsing,
// validate_read() and validate_holding_write()
// (protocol/modbus_register_map.hpp) with a ModbusUnlock, the accepted values and unlock state
// kept from one request to the next as the server keeps them.
//
// Input: byte 0 bit 0: RTU (else TCP); bit 1: the configuration starts unlocked; bits 2-3: the
// word order in force; bits 4-7: the size of the pieces the bytes arrive in. Byte 1: seconds the
// clock advances per request (the unlock window is 60 s). The rest: the bytes from the client.
// Checked:
// - framing: a complete ADU lies inside the buffer and has the length its header or function
//   implies (TCP: 6 + MBAP length, transaction and unit id from the header, every shorter prefix
//   needs more; RTU: 4..256 bytes, CRC correct, the function's own length when supported); a
//   request that needs more never needs more than one ADU can hold (the buffer stays bounded);
//   an invalid TCP front has a reason; RTU: every byte fed is in a frame, dropped or held, and
//   the framer's CRC work stays within its bound (2 * 254 steps per byte fed, plus one frame);
// - a parsed request matches its PDU (function, quantity limits, values); a rejected one has
//   exception code 1..4 and a reason;
// - an accepted read lies inside its table (the server copies that range for modbus_reply());
// - an accepted write yields values that pass validate_holding_values(); it touched a register
//   other than the unlock register only while unlocked (after its own unlock value); reading the
//   holding table back gives the values written (the unlock register its state, the command
//   register 0; 32-bit registers only when the word order did not change in the same write).
//
// Pure: no I/O, no global state, no clock read. Returns std::nullopt when every invariant holds,
// else what failed.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "protocol/modbus_adu.hpp"
#include "protocol/modbus_register_map.hpp"
#include "protocol/modbus_rtu_framer.hpp"
#include "protocol/modbus_unlock.hpp"

namespace gyrogate::fuzz {
namespace modbus_request_detail {

using protocol::ModbusExceptionCode;
using protocol::ModbusFrameStatus;
using protocol::ModbusHoldingValues;
using protocol::ModbusRejection;
using protocol::ModbusUnlock;
using Clock = ModbusUnlock::Clock;

inline std::uint16_t be16(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint16_t>((b[at] << 8) | b[at + 1]);
}

inline std::optional<std::string> check_rejection(const ModbusRejection& r,
                                                  const std::string& where) {
  const auto code = static_cast<unsigned>(r.code);
  if (code < 1 || code > 4) return where + ": exception code " + std::to_string(code);
  if (r.reason.empty()) return where + ": a rejection without a reason";
  return std::nullopt;
}

// What the server keeps between requests.
struct ServerState {
  ModbusHoldingValues holding;
  ModbusUnlock unlock;
  Clock::time_point now{std::chrono::hours(1000)};
  std::chrono::seconds step{0};
  std::size_t requests = 0;
};

inline std::optional<std::string> check_write(ServerState& state,
                                              const protocol::ModbusRequest& request,
                                              const std::string& where) {
  const std::span<const std::uint16_t> written = request.written();
  const protocol::ModbusWriteResult result = protocol::validate_holding_write(
      state.holding, request.address, written, state.unlock, state.now);
  if (!result.ok()) return check_rejection(result.rejection(), where + " write refused");
  const protocol::ModbusWriteAccepted& accepted = result.accepted();
  if (auto why = protocol::validate_holding_values(accepted.values)) {
    return where + ": an accepted write gives values that fail validate_holding_values(): " + *why;
  }
  const std::uint32_t begin = request.address;
  const std::uint32_t end = begin + static_cast<std::uint32_t>(written.size());
  if (end > protocol::kModbusHoldingRegisterCount) return where + ": accepted beyond the table";
  if (end > protocol::kModbusHoldingUnlock + 1U && !accepted.unlock.is_unlocked(state.now)) {
    return where + ": a configuration write accepted while locked";
  }
  if (begin != protocol::kModbusHoldingUnlock && !(accepted.unlock == state.unlock)) {
    return where + ": a write that skips the unlock register changed the unlock state";
  }
  const auto table =
      protocol::encode_holding_registers(accepted.values, accepted.unlock, state.now);
  const bool same_order = accepted.values.word_order == state.holding.word_order;
  for (std::uint32_t a = begin; a < end; ++a) {
    const std::uint16_t value = written[a - begin];
    std::uint16_t expected = value;
    if (a == protocol::kModbusHoldingUnlock) {
      expected = accepted.unlock.register_value(state.now);
    } else if (a == protocol::kModbusHoldingCommand) {
      expected = 0;
    } else {
      const protocol::ModbusRegister* reg = protocol::modbus_register_at(
          protocol::ModbusTable::kHoldingRegisters, static_cast<std::uint16_t>(a));
      if (reg == nullptr) return where + ": no register at " + std::to_string(a);
      if (reg->count > 1 && !same_order) continue;
    }
    if (table[a] != expected) {
      return where + ": holding register " + std::to_string(a) + " reads " +
             std::to_string(table[a]) + " after a write of " + std::to_string(value);
    }
  }
  if (accepted.values.word_order != state.holding.word_order && (begin > 8 || end <= 8)) {
    return where + ": the word order changed without a write of register 8";
  }
  state.holding = accepted.values;
  state.unlock = accepted.unlock;
  return std::nullopt;
}

// The server's serve_request() without the reply.
inline std::optional<std::string> check_request(ServerState& state,
                                                std::span<const std::uint8_t> pdu, bool broadcast,
                                                const std::string& where) {
  const protocol::ModbusPduResult parsed = protocol::parse_modbus_pdu(pdu);
  state.now += state.step;
  ++state.requests;
  if (!parsed.ok()) {
    if (!pdu.empty() && pdu[0] != protocol::kModbusFcReadHoldingRegisters &&
        pdu[0] != protocol::kModbusFcReadInputRegisters &&
        pdu[0] != protocol::kModbusFcWriteSingleRegister &&
        pdu[0] != protocol::kModbusFcWriteMultipleRegisters &&
        parsed.rejection().code != ModbusExceptionCode::kIllegalFunction) {
      return where + ": an unsupported function not refused as ILLEGAL FUNCTION";
    }
    return check_rejection(parsed.rejection(), where + " PDU refused");
  }
  const protocol::ModbusRequest& request = parsed.request();
  if (pdu.empty() || request.function != pdu[0]) return where + ": parsed another function";
  if (request.quantity < 1 || request.quantity > protocol::kModbusMaxReadRegisters ||
      (!request.is_read() && request.quantity > protocol::kModbusMaxWriteRegisters)) {
    return where + ": quantity " + std::to_string(request.quantity) + " accepted";
  }
  if (request.address != be16(pdu, 1)) return where + ": parsed another address";
  if (request.is_read()) {
    if (pdu.size() != 5 || request.quantity != be16(pdu, 3)) {
      return where + ": a read PDU of " + std::to_string(pdu.size()) + " bytes accepted";
    }
    if (broadcast) return std::nullopt;
    const protocol::ModbusTable table = request.read_table();
    if (auto refused = protocol::validate_read(table, request.address, request.quantity)) {
      return check_rejection(*refused, where + " read refused");
    }
    const std::uint32_t size = table == protocol::ModbusTable::kInputRegisters
                                   ? protocol::kModbusInputRegisterCount
                                   : protocol::kModbusHoldingRegisterCount;
    if (std::uint32_t{request.address} + request.quantity > size) {
      return where + ": a read of " + std::to_string(request.quantity) + " registers at " +
             std::to_string(request.address) + " accepted beyond the table";
    }
    return std::nullopt;
  }
  if (request.written().size() != request.quantity) return where + ": values and quantity differ";
  const std::size_t value_bytes = pdu.size() - (request.function == 0x06 ? 3 : 6);
  if (value_bytes != 2 * std::size_t{request.quantity}) {
    return where + ": a write PDU of " + std::to_string(pdu.size()) + " bytes accepted";
  }
  for (std::size_t i = 0; i < request.quantity; ++i) {
    if (request.written()[i] != be16(pdu, pdu.size() - value_bytes + 2 * i)) {
      return where + ": value " + std::to_string(i) + " differs from the PDU";
    }
  }
  return check_write(state, request, where);
}

// What a framing step says after the bytes of one read: go on, stop (the server closes the TCP
// connection: a header that cannot be resynchronised), or an invariant failed.
struct StepEnd {
  bool closed = false;
  std::optional<std::string> failure;
};

// TCP: the connection's buffer framed by frame_modbus_tcp(), as ModbusServer::Loop::serve_client()
// does.
class TcpFraming {
 public:
  StepEnd operator()(ServerState& state, std::span<const std::uint8_t> chunk) {
    buffer_.insert(buffer_.end(), chunk.begin(), chunk.end());
    std::size_t used = 0;
    for (;;) {
      const std::span<const std::uint8_t> rest = std::span(buffer_).subspan(used);
      const protocol::ModbusTcpFrame frame = protocol::frame_modbus_tcp(rest);
      const std::string where = "TCP request " + std::to_string(state.requests) + " (buffer byte " +
                                std::to_string(used) + ")";
      if (frame.status == ModbusFrameStatus::kNeedMore) {
        if (rest.size() >= protocol::kModbusTcpMaxAduLength) {
          return {false, where + ": needs more after " + std::to_string(rest.size()) + " bytes"};
        }
        break;
      }
      if (frame.status == ModbusFrameStatus::kInvalid) {
        if (frame.reason.empty()) return {false, where + ": invalid without a reason"};
        return {true, std::nullopt};  // the server closes the connection
      }
      if (frame.length < 8 || frame.length > protocol::kModbusTcpMaxAduLength ||
          frame.length > rest.size() || frame.length != 6 + std::size_t{be16(rest, 4)} ||
          frame.transaction_id != be16(rest, 0) || frame.unit_id != rest[6] || be16(rest, 2) != 0) {
        return {false, where + ": complete ADU of " + std::to_string(frame.length) +
                           " bytes does not match its header"};
      }
      for (std::size_t n = 0; n < frame.length; ++n) {
        if (protocol::frame_modbus_tcp(rest.first(n)).status != ModbusFrameStatus::kNeedMore) {
          return {false,
                  where + ": the first " + std::to_string(n) + " bytes of an ADU do not need more"};
        }
      }
      const std::span<const std::uint8_t> adu = rest.first(frame.length);
      const std::span<const std::uint8_t> pdu = protocol::modbus_tcp_pdu(adu);
      if (pdu.size() + protocol::kModbusMbapHeaderLength != adu.size()) {
        return {false, where + ": PDU of " + std::to_string(pdu.size()) + " bytes"};
      }
      if (auto e = check_request(state, pdu, false, where)) return {false, std::move(e)};
      used += frame.length;
    }
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(used));
    return {};
  }

 private:
  std::vector<std::uint8_t> buffer_;
};

// RTU: the line framed by protocol::ModbusRtuFramer, as ModbusServer::Loop::serve_rtu() does:
// each read's bytes given to next() until it has no frame left; frames of another unit skipped.
// Checked on top of the requests: every frame is one frame_modbus_rtu() would report (length,
// CRC, address, function, supported, the function's own length), the bytes held stay below one
// ADU, every byte fed is in a frame, dropped or held, and the work per byte stays within the
// framer's bound.
class RtuFraming {
 public:
  StepEnd operator()(ServerState& state, std::span<const std::uint8_t> chunk) {
    std::span<const std::uint8_t> input = chunk;
    while (const std::optional<protocol::ModbusRtuFramer::Frame> frame = framer_.next(input)) {
      const std::span<const std::uint8_t> adu = frame->adu;
      const std::string where = "RTU request " + std::to_string(state.requests) +
                                " (frame ending at stream byte " +
                                std::to_string(framer_.counters().bytes_fed) + ")";
      if (auto e = check_frame(*frame, where)) return {false, std::move(e)};
      framed_bytes_ += adu.size();
      const std::span<const std::uint8_t> pdu = protocol::modbus_rtu_pdu(adu);
      if (pdu.size() + 3 != adu.size() || pdu.empty() || pdu[0] != frame->function) {
        return {false, where + ": PDU of " + std::to_string(pdu.size()) + " bytes"};
      }
      const bool broadcast = frame->address == protocol::kModbusRtuBroadcastAddress;
      if (!broadcast && frame->address != state.holding.unit_id) continue;  // another unit's
      if (auto e = check_request(state, pdu, broadcast, where)) return {false, std::move(e)};
    }
    const protocol::ModbusRtuFramer::Counters& c = framer_.counters();
    const std::string where = "RTU after stream byte " + std::to_string(c.bytes_fed);
    if (framer_.buffered_bytes() >= protocol::kModbusRtuMaxAduLength) {
      return {false, where + ": needs more after " + std::to_string(framer_.buffered_bytes()) +
                         " bytes held"};
    }
    if (c.bytes_fed !=
        framed_bytes_ + c.bytes_discarded + c.bytes_flushed + framer_.buffered_bytes()) {
      return {false, where + ": " + std::to_string(c.bytes_fed) + " bytes fed, " +
                         std::to_string(framed_bytes_) + " in frames, " +
                         std::to_string(c.bytes_discarded) + " dropped, " +
                         std::to_string(framer_.buffered_bytes()) + " held"};
    }
    if (c.crc_byte_steps > 2 * 254 * (c.bytes_fed + 1)) {
      return {false, where + ": " + std::to_string(c.crc_byte_steps) + " CRC steps"};
    }
    return {};
  }

 private:
  static std::optional<std::string> check_frame(const protocol::ModbusRtuFramer::Frame& frame,
                                                const std::string& where) {
    const std::span<const std::uint8_t> adu = frame.adu;
    if (adu.size() < protocol::kModbusRtuMinAduLength ||
        adu.size() > protocol::kModbusRtuMaxAduLength) {
      return where + ": complete frame of " + std::to_string(adu.size()) + " bytes";
    }
    const auto crc = protocol::modbus_rtu_crc_bytes(adu.first(adu.size() - 2));
    if (crc[0] != adu[adu.size() - 2] || crc[1] != adu[adu.size() - 1]) {
      return where + ": complete frame with a wrong CRC";
    }
    const std::uint8_t function = adu[1];
    const bool supported = function == protocol::kModbusFcReadHoldingRegisters ||
                           function == protocol::kModbusFcReadInputRegisters ||
                           function == protocol::kModbusFcWriteSingleRegister ||
                           function == protocol::kModbusFcWriteMultipleRegisters;
    if (frame.address != adu[0] || frame.function != function || frame.supported != supported) {
      return where + ": address, function or supported do not match the frame";
    }
    if (supported) {
      const std::size_t own =
          function == protocol::kModbusFcWriteMultipleRegisters ? 9 + std::size_t{adu[6]} : 8;
      if (adu.size() != own) {
        return where + ": function " + std::to_string(function) + " frame of " +
               std::to_string(adu.size()) + " bytes, not " + std::to_string(own);
      }
    }
    return std::nullopt;
  }

  protocol::ModbusRtuFramer framer_;
  std::uint64_t framed_bytes_ = 0;
};

// The client's bytes arriving in pieces of `piece` bytes, each framed by `framing` (TcpFraming
// or RtuFraming) as one read of the server's.
template <class Framing>
std::optional<std::string> run_stream(ServerState& state, std::span<const std::uint8_t> stream,
                                      std::size_t piece, Framing framing) {
  for (std::size_t pos = 0; pos < stream.size(); pos += piece) {
    StepEnd end = framing(state, stream.subspan(pos, std::min(piece, stream.size() - pos)));
    if (end.failure || end.closed) return end.failure;
  }
  return std::nullopt;
}

}  // namespace modbus_request_detail

inline std::optional<std::string> check_modbus_request(std::span<const std::uint8_t> input) {
  using namespace modbus_request_detail;
  if (input.size() < 2) return std::nullopt;
  constexpr std::array<std::size_t, 6> kPieces = {1, 2, 7, 16, 64, 1U << 20};
  const std::uint8_t flags = input[0];
  ServerState state;
  state.step = std::chrono::seconds(input[1]);
  state.holding.word_order = protocol::kModbusWordOrders[(flags >> 2) & 3U];
  if ((flags & 2U) != 0) state.unlock.write(protocol::kModbusUnlockKey, state.now);
  const std::size_t piece = kPieces[(flags >> 4) % kPieces.size()];
  const std::span<const std::uint8_t> stream = input.subspan(2);
  return (flags & 1U) != 0 ? run_stream(state, stream, piece, RtuFraming{})
                           : run_stream(state, stream, piece, TcpFraming{});
}

}  // namespace gyrogate::fuzz
