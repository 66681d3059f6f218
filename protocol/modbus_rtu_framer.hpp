// An incremental Modbus RTU framer: fed the bytes of a serial line as they arrive, it hands back
// the complete frames (CRC checked) and drops noise one byte at a time, with bounded work per
// byte and a bounded buffer.
//
// Rules: those of frame_modbus_rtu() (protocol/modbus_adu.hpp), applied after every byte, so the
// frames and the dropped bytes do not depend on how the line's bytes are split into reads:
// - 0x03, 0x04, 0x06: 8 bytes; 0x10: 9 + byte count (byte 6), at most 256. A bad CRC or an
//   impossible length drops the first byte.
// - Any other function: the shortest length in [4, 256] whose last two bytes are the CRC of the
//   bytes before them (answered with exception 0x01 by the server); 256 bytes without a match
//   drop the first byte.
// - A front that still needs bytes while a complete, CRC-correct frame of a supported function
//   already follows it is noise: its first byte is dropped.
// Why not frame_modbus_rtu() itself: called again for each byte on a noisy line it recomputes a
// CRC from scratch for every candidate length, about 32 000 CRC steps per noise byte. Here the
// CRC of the frame candidate at the front is kept running (one step per byte), it is recomputed
// only when the front moves (at most 254 steps, once per dropped or consumed byte), and each
// later frame candidate of a supported function is checked once, when its last byte arrives (at
// most 254 steps). So crc_byte_steps <= 2 * 254 * (bytes_fed + 1): at most 508 CRC steps per
// byte fed, whatever the line carries.
//
// Memory: a fixed buffer of kModbusRtuFramerCapacity bytes (the longest frame plus the bytes of
// one more); no allocation after construction.
//
// Not thread-safe: one framer per line, used by one thread. A Frame's bytes point into the
// framer and stay valid until the next call of next(), flush() or clear().
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace gyrogate::protocol {

// Bytes the framer holds at most (kModbusRtuMaxAduLength rounded up to a power of two, twice).
inline constexpr std::size_t kModbusRtuFramerCapacity = 512;

// Why the first byte of the buffer was dropped.
enum class ModbusRtuDiscard : std::uint8_t {
  kNone,          // nothing dropped yet
  kBadCrc,        // a supported function's frame whose CRC does not match
  kTooLong,       // function 0x10 with a byte count that makes more than 256 bytes
  kNoCrcMatch,    // another function: 256 bytes without a CRC match
  kFrameFollows,  // the front needs more bytes, but a complete frame follows it
};

[[nodiscard]] std::string_view to_string(ModbusRtuDiscard discard);

class ModbusRtuFramer {
 public:
  struct Frame {
    std::span<const std::uint8_t> adu;  // address, PDU, CRC; valid until the next call
    std::uint8_t address = 0;           // 0 = broadcast
    std::uint8_t function = 0;
    bool supported = false;  // one of 0x03, 0x04, 0x06, 0x10
  };

  struct Counters {
    std::uint64_t bytes_fed = 0;        // every byte given to next()
    std::uint64_t frames = 0;           // frames handed back
    std::uint64_t bytes_discarded = 0;  // bytes dropped while resynchronising
    std::uint64_t bytes_flushed = 0;    // bytes dropped by flush() (end of a frame by silence)
    std::uint64_t crc_byte_steps = 0;   // bytes run through the CRC-16, for the work bound above
  };

  ModbusRtuFramer();

  // Takes bytes from the front of `input` (advancing it) until a frame is complete, and returns
  // it; std::nullopt when `input` is used up without one (the bytes are kept for the next call).
  // Call again with the rest of `input` (possibly empty: a frame may be waiting behind the one
  // returned) until it returns std::nullopt.
  [[nodiscard]] std::optional<Frame> next(std::span<const std::uint8_t>& input);

  // Drops every byte held (counted in bytes_flushed) and returns how many: the line was silent
  // long enough to end a frame, so what is held is not the start of the next one.
  std::size_t flush();

  // Drops every byte held without counting them (the device was closed).
  void clear();

  [[nodiscard]] const Counters& counters() const { return counters_; }
  // Why the last dropped byte was dropped.
  [[nodiscard]] ModbusRtuDiscard last_discard() const { return last_discard_; }
  // Bytes held: the start of a frame not yet complete.
  [[nodiscard]] std::size_t buffered_bytes() const { return end_ - begin_; }

 private:
  static constexpr std::size_t kRing = kModbusRtuFramerCapacity;  // metadata ring, by position
  static constexpr std::uint64_t kNoPosition = ~std::uint64_t{0};

  enum class Verdict : std::uint8_t { kNeedMore, kComplete, kInvalid };

  [[nodiscard]] std::uint64_t front_position() const { return base_ + begin_; }
  [[nodiscard]] std::uint8_t at(std::uint64_t position) const {
    return bytes_[static_cast<std::size_t>(position - base_)];
  }
  void append(std::uint8_t byte);
  void register_candidate(std::uint64_t start, std::uint64_t last);
  void check_candidates_ending_at(std::uint64_t last);
  // The front frame's fate with the bytes held; *length set when kComplete.
  Verdict judge_front(std::size_t* length);
  void extend_front_crc(std::size_t covered);
  // Moves the front on by `n` bytes (dropped or consumed).
  void advance_front(std::size_t n);

  std::array<std::uint8_t, kModbusRtuFramerCapacity> bytes_{};
  std::size_t begin_ = 0;  // bytes_[begin_, end_) are held; bytes_[0] is stream position base_
  std::size_t end_ = 0;
  std::uint64_t base_ = 0;
  std::size_t pending_consume_ = 0;  // bytes of the frame last handed back, still held

  // The front candidate: CRC of its first front_crc_covered_ bytes; next length to try (other
  // functions).
  std::uint16_t front_crc_ = 0xFFFF;
  std::size_t front_crc_covered_ = 0;
  std::size_t next_candidate_length_ = 0;

  // Later candidates (supported functions after the front), by stream position modulo kRing:
  // candidates whose last byte is at a position, linked through next_candidate_; whether a
  // complete, CRC-correct frame starts at a position.
  std::array<std::uint64_t, kRing> first_ending_at_{};
  std::array<std::uint64_t, kRing> next_candidate_{};
  std::array<std::uint16_t, kRing> candidate_length_{};
  std::array<bool, kRing> complete_at_{};
  std::size_t later_complete_ = 0;  // positions after the front with complete_at_ set

  ModbusRtuDiscard last_discard_ = ModbusRtuDiscard::kNone;
  Counters counters_;
};

}  // namespace gyrogate::protocol
