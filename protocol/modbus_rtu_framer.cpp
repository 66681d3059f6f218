#include "protocol/modbus_rtu_framer.hpp"

#include <algorithm>
#include <cstring>

#include "protocol/crc16_modbus.hpp"
#include "protocol/modbus_adu.hpp"

namespace gyrogate::protocol {
namespace {

constexpr std::uint16_t kCrcInit = kCrc16ModbusInit;

std::uint16_t crc_step(std::uint16_t crc, std::uint8_t byte) {
  return crc16_modbus_step(crc, byte);
}

// The CRC as the wire carries it: low byte, then high byte.
bool crc_is(std::uint16_t crc, std::uint8_t low, std::uint8_t high) {
  return low == (crc & 0xFFU) && high == (crc >> 8);
}

bool has_fixed_length_8(std::uint8_t function) {
  return function == kModbusFcReadHoldingRegisters || function == kModbusFcReadInputRegisters ||
         function == kModbusFcWriteSingleRegister;
}

constexpr std::size_t kFixedLength = 8;
constexpr std::size_t kWriteMultipleHeader = 7;  // address, function, start, quantity, count

}  // namespace

std::string_view to_string(ModbusRtuDiscard discard) {
  switch (discard) {
    case ModbusRtuDiscard::kNone:
      return "nothing dropped";
    case ModbusRtuDiscard::kBadCrc:
      return "bad CRC";
    case ModbusRtuDiscard::kTooLong:
      return "function 0x10 byte count makes a frame longer than 256 bytes";
    case ModbusRtuDiscard::kNoCrcMatch:
      return "no CRC-16/MODBUS match within 256 bytes";
    case ModbusRtuDiscard::kFrameFollows:
      return "a complete frame follows: the bytes before it are not a frame";
  }
  return "?";
}

ModbusRtuFramer::ModbusRtuFramer() {
  first_ending_at_.fill(kNoPosition);
  next_candidate_length_ = kModbusRtuMinAduLength;
}

void ModbusRtuFramer::append(std::uint8_t byte) {
  if (end_ == bytes_.size()) {  // at most kModbusRtuMaxAduLength bytes are held: room at 0
    std::memmove(bytes_.data(), bytes_.data() + begin_, end_ - begin_);
    base_ += begin_;
    end_ -= begin_;
    begin_ = 0;
  }
  bytes_[end_++] = byte;
  ++counters_.bytes_fed;
  const std::uint64_t last = base_ + end_ - 1;
  const std::uint64_t front = front_position();
  // A frame of a supported function after the front: its length is known from its function code
  // (byte 1), or for 0x10 from its byte count (byte 6).
  if (last >= 1 && last - 1 > front && has_fixed_length_8(byte)) {
    register_candidate(last - 1, last - 1 + kFixedLength - 1);
  }
  if (last >= 6 && last - 6 > front && at(last - 5) == kModbusFcWriteMultipleRegisters) {
    const std::size_t length = 9 + std::size_t{byte};
    if (length <= kModbusRtuMaxAduLength) register_candidate(last - 6, last - 6 + length - 1);
  }
  check_candidates_ending_at(last);
}

void ModbusRtuFramer::register_candidate(std::uint64_t start, std::uint64_t last) {
  const std::size_t slot = static_cast<std::size_t>(last % kRing);
  const std::size_t at_start = static_cast<std::size_t>(start % kRing);
  next_candidate_[at_start] = first_ending_at_[slot];
  candidate_length_[at_start] = static_cast<std::uint16_t>(last - start + 1);
  first_ending_at_[slot] = start;
}

void ModbusRtuFramer::check_candidates_ending_at(std::uint64_t last) {
  const std::size_t slot = static_cast<std::size_t>(last % kRing);
  std::uint64_t start = first_ending_at_[slot];
  first_ending_at_[slot] = kNoPosition;
  while (start != kNoPosition) {
    const std::size_t at_start = static_cast<std::size_t>(start % kRing);
    const std::uint64_t following = next_candidate_[at_start];
    // Candidates dropped since, or become the front, are not later frames any more.
    if (start > front_position()) {
      const std::size_t length = candidate_length_[at_start];
      std::uint16_t crc = kCrcInit;
      for (std::size_t i = 0; i + 2 < length; ++i) crc = crc_step(crc, at(start + i));
      counters_.crc_byte_steps += length - 2;
      if (crc_is(crc, at(start + length - 2), at(start + length - 1))) {
        complete_at_[at_start] = true;
        ++later_complete_;
      }
    }
    start = following;
  }
}

void ModbusRtuFramer::extend_front_crc(std::size_t covered) {
  while (front_crc_covered_ < covered) {
    front_crc_ = crc_step(front_crc_, bytes_[begin_ + front_crc_covered_]);
    ++front_crc_covered_;
    ++counters_.crc_byte_steps;
  }
}

ModbusRtuFramer::Verdict ModbusRtuFramer::judge_front(std::size_t* length) {
  const std::size_t held = end_ - begin_;
  const std::uint8_t* front = bytes_.data() + begin_;
  const auto need_more_or_noise = [this]() {
    if (later_complete_ == 0) return Verdict::kNeedMore;
    last_discard_ = ModbusRtuDiscard::kFrameFollows;
    return Verdict::kInvalid;
  };
  if (held < 2) return need_more_or_noise();
  const std::uint8_t function = front[1];
  std::size_t expected = kFixedLength;
  if (function == kModbusFcWriteMultipleRegisters) {
    if (held < kWriteMultipleHeader) return need_more_or_noise();
    expected = 9 + std::size_t{front[6]};
    if (expected > kModbusRtuMaxAduLength) {
      last_discard_ = ModbusRtuDiscard::kTooLong;
      return Verdict::kInvalid;
    }
  } else if (!has_fixed_length_8(function)) {
    // Another function: the shortest length whose last two bytes are the CRC before them.
    const std::size_t limit = std::min(held, kModbusRtuMaxAduLength);
    for (; next_candidate_length_ <= limit; ++next_candidate_length_) {
      const std::size_t n = next_candidate_length_;
      extend_front_crc(n - 2);
      if (crc_is(front_crc_, front[n - 2], front[n - 1])) {
        *length = n;
        return Verdict::kComplete;
      }
    }
    if (held >= kModbusRtuMaxAduLength) {
      last_discard_ = ModbusRtuDiscard::kNoCrcMatch;
      return Verdict::kInvalid;
    }
    return need_more_or_noise();
  }
  extend_front_crc(std::min(held, expected - 2));
  if (held < expected) return need_more_or_noise();
  if (!crc_is(front_crc_, front[expected - 2], front[expected - 1])) {
    last_discard_ = ModbusRtuDiscard::kBadCrc;
    return Verdict::kInvalid;
  }
  *length = expected;
  return Verdict::kComplete;
}

void ModbusRtuFramer::advance_front(std::size_t n) {
  const std::uint64_t from = front_position();
  for (std::uint64_t p = from; p < from + n; ++p) {
    bool& complete = complete_at_[static_cast<std::size_t>(p % kRing)];
    if (complete) {
      complete = false;
      --later_complete_;
    }
  }
  begin_ += n;
  if (begin_ < end_) {  // the new front is not a later frame any more
    bool& complete = complete_at_[static_cast<std::size_t>(front_position() % kRing)];
    if (complete) {
      complete = false;
      --later_complete_;
    }
  }
  front_crc_ = kCrcInit;
  front_crc_covered_ = 0;
  next_candidate_length_ = kModbusRtuMinAduLength;
}

std::optional<ModbusRtuFramer::Frame> ModbusRtuFramer::next(std::span<const std::uint8_t>& input) {
  if (pending_consume_ != 0) {
    advance_front(pending_consume_);
    pending_consume_ = 0;
  }
  for (;;) {
    for (;;) {
      std::size_t length = 0;
      const Verdict verdict = judge_front(&length);
      if (verdict == Verdict::kNeedMore) break;
      if (verdict == Verdict::kInvalid) {
        ++counters_.bytes_discarded;
        advance_front(1);
        continue;
      }
      Frame frame;
      frame.adu = std::span<const std::uint8_t>(bytes_.data() + begin_, length);
      frame.address = frame.adu[0];
      frame.function = frame.adu[1];
      frame.supported = is_supported_modbus_function(frame.function);
      pending_consume_ = length;
      ++counters_.frames;
      return frame;
    }
    if (input.empty()) return std::nullopt;
    append(input.front());
    input = input.subspan(1);
  }
}

std::size_t ModbusRtuFramer::flush() {
  if (pending_consume_ != 0) {
    advance_front(pending_consume_);
    pending_consume_ = 0;
  }
  const std::size_t n = end_ - begin_;
  advance_front(n);
  counters_.bytes_flushed += n;
  return n;
}

void ModbusRtuFramer::clear() {
  const std::size_t n = flush();
  counters_.bytes_flushed -= n;
}

}  // namespace gyrogate::protocol
