// Signal packing: a CanSignal's raw and physical value in and out of a payload, through the
// CanSignalHandle the layout resolves (protocol/can_layout.hpp), a byte at a time.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "protocol/can_layout.hpp"
#include "protocol/can_signal_bits.hpp"

namespace gyrogate::protocol {
namespace {

using can_bits::bits_range;
using can_bits::for_each_byte;
using can_bits::RawRange;

// v as an int64, saturating; 0 for a NaN. For the raw range of signals with extreme factors
// or ranges (outside validate(), or nearly so), where a plain cast would be undefined.
std::int64_t saturating_int64(double v) {
  if (std::isnan(v)) return 0;
  if (v >= 0x1p63) return std::numeric_limits<std::int64_t>::max();
  if (v < -0x1p63) return std::numeric_limits<std::int64_t>::min();
  return static_cast<std::int64_t>(v);
}

}  // namespace

static_assert(sizeof(CanSignalHandle) == 64, "a signal handle is one cache line");

CanSignalHandle::CanSignalHandle(const CanSignal& s, std::size_t payload_bytes)
    : present_(true),
      length_(s.length),
      is_signed_(s.is_signed),
      factor_(s.factor),
      offset_(s.offset) {
  std::array<std::uint8_t, kMaxPieces> shifts{};
  for_each_byte(s, payload_bytes, [&](std::size_t byte, unsigned low, unsigned n, unsigned shift) {
    if (shift >= 64 || piece_count_ == kMaxPieces) return;  // only past a length of 64
    shifts[piece_count_] = static_cast<std::uint8_t>(shift);
    pieces_[piece_count_++] = Piece{static_cast<std::uint8_t>(byte), static_cast<std::uint8_t>(low),
                                    static_cast<std::uint8_t>(n)};
  });
  // Motorola order visits the bytes from the most significant: keep them from the least.
  if (piece_count_ > 1 && shifts[0] > shifts[1]) {
    std::reverse(pieces_.begin(), pieces_.begin() + piece_count_);
    std::reverse(shifts.begin(), shifts.begin() + piece_count_);
  }
  first_shift_ = shifts[0];
  // What the bits can hold, intersected with [min, max] in raw units.
  const RawRange bits = bits_range(s);
  raw_lo_ = bits.lo;
  raw_hi_ = bits.hi;
  const double lo = std::round((s.min - s.offset) / s.factor);
  const double hi = std::round((s.max - s.offset) / s.factor);
  if (lo > static_cast<double>(raw_lo_)) raw_lo_ = saturating_int64(lo);
  if (hi < static_cast<double>(raw_hi_)) raw_hi_ = saturating_int64(hi);
}

// Writes the low length bits of `raw`; the payload's other bits keep their values.
void CanSignalHandle::put(std::uint64_t raw, std::span<std::uint8_t> data) const {
  std::uint8_t* const bytes = data.data();
  unsigned shift = first_shift_;
  for (std::size_t i = 0; i < piece_count_; ++i) {
    const Piece& p = pieces_[i];
    const unsigned mask = p.mask();
    const unsigned bits = static_cast<unsigned>(raw >> shift) << p.low;
    bytes[p.byte] = static_cast<std::uint8_t>((bytes[p.byte] & ~mask) | (bits & mask));
    shift += p.bits;
  }
}

bool CanSignalHandle::write_raw(std::int64_t raw, std::span<std::uint8_t> data) const {
  if (!present_) return false;
  const std::int64_t clamped = std::clamp(raw, raw_lo_, raw_hi_);
  put(static_cast<std::uint64_t>(clamped), data);
  return clamped != raw;
}

bool CanSignalHandle::write(double physical, std::span<std::uint8_t> data) const {
  if (!present_) return false;
  const auto raw_lo_value = static_cast<double>(raw_lo_);
  const auto raw_hi_value = static_cast<double>(raw_hi_);
  if (std::isnan(physical)) {  // the raw value nearest to physical 0
    const double zero = std::round(-offset_ / factor_);
    put(static_cast<std::uint64_t>(saturating_int64(std::clamp(zero, raw_lo_value, raw_hi_value))),
        data);
    return true;
  }
  const double rounded = std::round((physical - offset_) / factor_);  // +-inf stays inf
  std::int64_t raw = 0;
  bool clamped = false;
  if (rounded < raw_lo_value) {
    raw = raw_lo_;
    clamped = true;
  } else if (rounded > raw_hi_value) {
    raw = raw_hi_;
    clamped = true;
  } else {
    raw = static_cast<std::int64_t>(rounded);
  }
  put(static_cast<std::uint64_t>(raw), data);
  return clamped;
}

std::int64_t CanSignalHandle::read_raw(std::span<const std::uint8_t> data) const {
  const std::uint8_t* const bytes = data.data();
  std::uint64_t raw = 0;
  unsigned shift = first_shift_;
  for (std::size_t i = 0; i < piece_count_; ++i) {
    const Piece& p = pieces_[i];
    raw |= std::uint64_t{(bytes[p.byte] & p.mask()) >> p.low} << shift;
    shift += p.bits;
  }
  if (is_signed_ && length_ < 64 && ((raw >> (length_ - 1)) & 1U)) {
    raw |= ~std::uint64_t{0} << length_;  // sign-extend
  }
  return static_cast<std::int64_t>(raw);
}

double CanSignalHandle::read(std::span<const std::uint8_t> data) const {
  return static_cast<double>(read_raw(data)) * factor_ + offset_;
}

std::int64_t read_signal_raw(const CanSignal& s, std::span<const std::uint8_t> data) {
  return CanSignalHandle(s, data.size()).read_raw(data);
}

double read_signal(const CanSignal& s, std::span<const std::uint8_t> data) {
  return CanSignalHandle(s, data.size()).read(data);
}

bool write_signal_raw(const CanSignal& s, std::int64_t raw, std::span<std::uint8_t> data) {
  return CanSignalHandle(s, data.size()).write_raw(raw, data);
}

bool write_signal(const CanSignal& s, double physical, std::span<std::uint8_t> data) {
  return CanSignalHandle(s, data.size()).write(physical, data);
}

}  // namespace gyrogate::protocol
