// The bit numbering of a CAN signal (DBC's: Intel @1 and Motorola @0 start bits), in one place
// for the layout's validation (protocol/can_layout.cpp: which bits a signal covers) and the
// signal packing (protocol/can_signal_packing.cpp: the same bits a byte at a time). Internal to
// protocol/.
//
// Pure templates and functions; any thread.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "protocol/can_layout.hpp"

namespace gyrogate::protocol::can_bits {

// Calls fn(bit position in the payload, significance in the raw value) for each bit of `s`.
// Returns false (stopping early) when a position would leave [0, limit_bits). Used by the
// validation; CanSignalHandle visits the same bits a byte at a time (for_each_byte).
template <typename Fn>
bool for_each_bit(const CanSignal& s, std::size_t limit_bits, Fn&& fn) {
  std::size_t pos = s.start_bit;
  for (unsigned i = 0; i < s.length; ++i) {
    if (pos >= limit_bits) return false;
    if (s.little_endian) {
      fn(pos, i);
      ++pos;
    } else {
      fn(pos, s.length - 1U - i);
      // Motorola: after the least significant bit of a byte comes the next byte's bit 7.
      pos = (pos % 8 == 0) ? pos + 15 : pos - 1;
    }
  }
  return true;
}

// The raw values the signal's bits can hold.
struct RawRange {
  std::int64_t lo;
  std::int64_t hi;
};

inline RawRange bits_range(const CanSignal& s) {
  // Only reachable outside validate()'s 1..32: where the bits hold more than an int64 raw (an
  // unsigned 63- or 64-bit signal, a signed 64-bit one), the int64 raw's range.
  if (s.is_signed ? s.length >= 64 : s.length >= 63) {
    return {s.is_signed ? std::numeric_limits<std::int64_t>::min() : 0,
            std::numeric_limits<std::int64_t>::max()};
  }
  if (s.is_signed) {
    const std::int64_t half = std::int64_t{1} << (s.length - 1);
    return {-half, half - 1};
  }
  return {0, (std::int64_t{1} << s.length) - 1};
}

// Calls fn(byte index, lowest bit of the signal in that byte, bit count 1..8, significance in
// the raw value of that lowest bit) for each byte `s` covers, in increasing byte order, stopping
// at the end of a payload of `size_bytes` (a signal that runs off it, which validate() refuses,
// gets its bits inside it). The bits are for_each_bit's, a byte at a time: Intel (@1) fills
// each byte upwards from start_bit % 8 (then from bit 0), least significant bits first; Motorola
// (@0) has its most significant bit at start_bit and fills each byte downwards to bit 0, then
// the next byte from bit 7 (DBC's numbering).
template <typename Fn>
void for_each_byte(const CanSignal& s, std::size_t size_bytes, Fn&& fn) {
  std::size_t byte = s.start_bit / 8U;
  const unsigned length = s.length;
  if (s.little_endian) {
    unsigned low = s.start_bit % 8U;
    for (unsigned done = 0; done < length && byte < size_bytes; ++byte) {
      const unsigned n = std::min(8U - low, length - done);
      fn(byte, low, n, done);
      done += n;
      low = 0;
    }
  } else {
    unsigned top = s.start_bit % 8U;  // the highest bit of this byte that belongs to the signal
    for (unsigned remaining = length; remaining > 0 && byte < size_bytes; ++byte) {
      const unsigned n = std::min(top + 1U, remaining);
      remaining -= n;
      fn(byte, top + 1U - n, n, remaining);
      top = 7;
    }
  }
}

}  // namespace gyrogate::protocol::can_bits
