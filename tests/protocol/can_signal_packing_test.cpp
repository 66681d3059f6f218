// The production signal packing (read_signal_raw / write_signal_raw / write_signal and the frame
// encoders, which pack by bytes with shifts and masks) against a bit-by-bit reference kept here,
// written straight from the DBC definition of start bits:
// - Intel (@1): value bit i sits at payload bit start_bit + i (payload bit b = byte b / 8, bit
//   b % 8, bit 0 the least significant bit of the byte).
// - Motorola (@0): the value's most significant bit sits at start_bit; each following (less
//   significant) value bit sits one bit lower in the same byte, and after bit 0 of a byte comes
//   bit 7 of the next byte.
// Seeded random signals cover start bits anywhere in 8- and 64-byte payloads, lengths 1..64
// (the packing helpers handle 64 bits although CanLayout::validate() accepts only 1..32), both
// byte orders, signed and unsigned, raw values including the extremes and out-of-range ones,
// and payload bits around the signal that a write must leave as they were.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "protocol/can_layout.hpp"

namespace gyrogate::protocol {
namespace {

// ---- the reference --------------------------------------------------------------------------

// The payload bit positions of the signal's bits, most significant value bit first. Positions
// may lie beyond the payload (the caller decides what that means).
std::vector<std::size_t> reference_positions_msb_first(const CanSignal& s) {
  std::vector<std::size_t> msb_first(s.length);
  if (s.little_endian) {
    for (unsigned i = 0; i < s.length; ++i) msb_first[s.length - 1U - i] = s.start_bit + i;
    return msb_first;
  }
  std::size_t byte = s.start_bit / 8;
  unsigned bit = s.start_bit % 8;
  for (unsigned i = 0; i < s.length; ++i) {
    msb_first[i] = byte * 8 + bit;
    if (bit == 0) {
      bit = 7;
      ++byte;
    } else {
      --bit;
    }
  }
  return msb_first;
}

bool reference_fits(const CanSignal& s, std::size_t payload_bytes) {
  const std::vector<std::size_t> p = reference_positions_msb_first(s);
  return std::all_of(p.begin(), p.end(), [&](std::size_t pos) { return pos < payload_bytes * 8; });
}

// Writes the low s.length bits of `raw`, one bit at a time. Precondition: the signal fits.
void reference_pack(const CanSignal& s, std::uint64_t raw, std::span<std::uint8_t> data) {
  const std::vector<std::size_t> p = reference_positions_msb_first(s);
  for (unsigned i = 0; i < s.length; ++i) {
    const unsigned significance = s.length - 1U - i;
    const std::size_t pos = p[i];
    const auto mask = static_cast<std::uint8_t>(1U << (pos % 8));
    if ((raw >> significance) & 1U) {
      data[pos / 8] = static_cast<std::uint8_t>(data[pos / 8] | mask);
    } else {
      data[pos / 8] = static_cast<std::uint8_t>(data[pos / 8] & ~mask);
    }
  }
}

// The raw value, sign-extended when is_signed. Precondition: the signal fits.
std::int64_t reference_unpack(const CanSignal& s, std::span<const std::uint8_t> data) {
  const std::vector<std::size_t> p = reference_positions_msb_first(s);
  std::uint64_t raw = 0;
  for (unsigned i = 0; i < s.length; ++i) {
    const std::size_t pos = p[i];
    raw = (raw << 1) | ((data[pos / 8] >> (pos % 8)) & 1U);
  }
  if (s.is_signed && s.length < 64 && ((raw >> (s.length - 1)) & 1U)) {
    raw |= ~std::uint64_t{0} << s.length;
  }
  return static_cast<std::int64_t>(raw);
}

// What the bits can hold, as an int64 range (an unsigned 64-bit signal: [0, INT64_MAX], all an
// int64 raw value can ask for).
struct Range {
  std::int64_t lo;
  std::int64_t hi;
};

Range reference_range(const CanSignal& s) {
  if (s.length == 64) {
    return {s.is_signed ? std::numeric_limits<std::int64_t>::min() : 0,
            std::numeric_limits<std::int64_t>::max()};
  }
  if (s.is_signed) {
    const std::int64_t half = std::int64_t{1} << (s.length - 1);
    return {-half, half - 1};
  }
  return {0, static_cast<std::int64_t>((std::uint64_t{1} << s.length) - 1)};
}

// ---- random cases ---------------------------------------------------------------------------

constexpr std::uint64_t kSeed = 20240611;
constexpr int kSignals = 20000;

// A signal with min/max wide enough not to narrow the raw range (so only the bits clamp).
CanSignal random_signal(std::mt19937_64& rng, std::size_t payload_bytes, bool must_fit) {
  CanSignal s;
  s.name = "sig";
  s.factor = 1.0;
  s.offset = 0.0;
  s.min = -1e300;
  s.max = 1e300;
  std::uniform_int_distribution<int> length(1, 64);
  std::uniform_int_distribution<std::size_t> start(0, payload_bytes * 8 - 1);
  std::bernoulli_distribution coin(0.5);
  do {
    s.length = static_cast<std::uint8_t>(length(rng));
    s.start_bit = static_cast<std::uint16_t>(start(rng));
    s.little_endian = coin(rng);
    s.is_signed = coin(rng);
  } while (must_fit && !reference_fits(s, payload_bytes));
  return s;
}

std::string describe(const CanSignal& s, std::size_t payload_bytes) {
  return std::to_string(s.start_bit) + "|" + std::to_string(s.length) + "@" +
         (s.little_endian ? "1" : "0") + (s.is_signed ? "-" : "+") + " in " +
         std::to_string(payload_bytes) + " bytes";
}

// Raw values to write: random ones inside the range, its ends and their neighbours, 0, -1, and
// values beyond the range (which the writer clamps).
std::vector<std::int64_t> raw_values(std::mt19937_64& rng, const Range& r) {
  std::uniform_int_distribution<std::int64_t> inside(r.lo, r.hi);
  std::vector<std::int64_t> v = {r.lo,
                                 r.hi,
                                 0,
                                 -1,
                                 std::numeric_limits<std::int64_t>::min(),
                                 std::numeric_limits<std::int64_t>::max(),
                                 inside(rng),
                                 inside(rng),
                                 inside(rng)};
  if (r.lo < r.hi) {
    v.push_back(r.lo + 1);
    v.push_back(r.hi - 1);
  }
  if (r.lo > std::numeric_limits<std::int64_t>::min()) v.push_back(r.lo - 1);
  if (r.hi < std::numeric_limits<std::int64_t>::max()) v.push_back(r.hi + 1);
  return v;
}

std::vector<std::uint8_t> random_bytes(std::mt19937_64& rng, std::size_t n) {
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::uint8_t> b(n);
  for (auto& x : b) x = static_cast<std::uint8_t>(byte(rng));
  return b;
}

TEST(CanSignalPackingTest, WriteRawMatchesBitByBitReferenceAndKeepsOtherBits) {
  std::mt19937_64 rng(kSeed);
  for (const std::size_t payload_bytes : {std::size_t{8}, std::size_t{64}}) {
    for (int n = 0; n < kSignals; ++n) {
      const CanSignal s = random_signal(rng, payload_bytes, true);
      const Range r = reference_range(s);
      for (const std::int64_t raw : raw_values(rng, r)) {
        // One spare byte on each side of the payload: the writer must not touch them.
        std::vector<std::uint8_t> buffer = random_bytes(rng, payload_bytes + 2);
        std::vector<std::uint8_t> expected = buffer;
        const std::int64_t clamped = std::clamp(raw, r.lo, r.hi);
        reference_pack(s, static_cast<std::uint64_t>(clamped),
                       std::span<std::uint8_t>(expected).subspan(1, payload_bytes));

        const bool did_clamp =
            write_signal_raw(s, raw, std::span<std::uint8_t>(buffer).subspan(1, payload_bytes));

        ASSERT_EQ(buffer, expected) << describe(s, payload_bytes) << " raw " << raw;
        ASSERT_EQ(did_clamp, clamped != raw) << describe(s, payload_bytes) << " raw " << raw;
        ASSERT_EQ(
            read_signal_raw(s, std::span<const std::uint8_t>(buffer).subspan(1, payload_bytes)),
            clamped)
            << describe(s, payload_bytes) << " raw " << raw;
      }
    }
  }
}

TEST(CanSignalPackingTest, ReadRawMatchesBitByBitReference) {
  std::mt19937_64 rng(kSeed + 1);
  for (const std::size_t payload_bytes : {std::size_t{8}, std::size_t{64}}) {
    for (int n = 0; n < kSignals; ++n) {
      const CanSignal s = random_signal(rng, payload_bytes, true);
      for (int k = 0; k < 4; ++k) {
        std::vector<std::uint8_t> data = random_bytes(rng, payload_bytes);
        if (k == 1) std::fill(data.begin(), data.end(), 0x00);
        if (k == 2) std::fill(data.begin(), data.end(), 0xFF);
        ASSERT_EQ(read_signal_raw(s, data), reference_unpack(s, data))
            << describe(s, payload_bytes) << " pattern " << k;
      }
    }
  }
}

// write_signal goes through the same packing after rounding and clamping a physical value.
TEST(CanSignalPackingTest, WritePhysicalMatchesReference) {
  std::mt19937_64 rng(kSeed + 2);
  std::uniform_real_distribution<double> physical(-1000.0, 1000.0);
  for (int n = 0; n < kSignals; ++n) {
    CanSignal s = random_signal(rng, 8, true);
    if (s.length > 32) continue;  // keep the raw values exact in a double
    s.factor = 0.125;
    s.offset = 3.0;
    const Range r = reference_range(s);
    const double value = physical(rng);
    std::vector<std::uint8_t> data = random_bytes(rng, 8);
    std::vector<std::uint8_t> expected = data;
    const double rounded = std::round((value - s.offset) / s.factor);
    const auto raw = static_cast<std::int64_t>(
        std::clamp(rounded, static_cast<double>(r.lo), static_cast<double>(r.hi)));
    reference_pack(s, static_cast<std::uint64_t>(raw), expected);
    EXPECT_EQ(write_signal(s, value, data), static_cast<double>(raw) != rounded)
        << describe(s, 8) << " value " << value;
    ASSERT_EQ(data, expected) << describe(s, 8) << " value " << value;
  }
}

// A signal that runs off the end of the span (outside the contract: validate() refuses such a
// layout) writes nothing beyond the span; inside it, it writes and reads what the bit-by-bit
// walk does when it skips the positions beyond the end (reading them as 0).
TEST(CanSignalPackingTest, SignalRunningOffTheSpanStaysInsideIt) {
  std::mt19937_64 rng(kSeed + 3);
  int off_the_end = 0;
  for (int n = 0; n < kSignals; ++n) {
    const CanSignal s = random_signal(rng, 8, false);
    if (reference_fits(s, 8)) continue;
    ++off_the_end;
    const Range r = reference_range(s);
    std::uniform_int_distribution<std::int64_t> inside(r.lo, r.hi);
    const std::int64_t raw = inside(rng);
    // 8 bytes of payload in a 72-byte buffer (no signal of an 8-byte payload reaches further):
    // the reference writes all of it, then the bytes beyond the payload are put back.
    std::vector<std::uint8_t> buffer = random_bytes(rng, 72);
    std::vector<std::uint8_t> expected = buffer;
    ASSERT_TRUE(reference_fits(s, 72));
    reference_pack(s, static_cast<std::uint64_t>(raw), expected);
    std::copy(buffer.begin() + 8, buffer.end(), expected.begin() + 8);
    (void)write_signal_raw(s, raw, std::span<std::uint8_t>(buffer).first(8));
    ASSERT_EQ(buffer, expected) << describe(s, 8);

    // Reading: the reference on the payload followed by zeros.
    std::vector<std::uint8_t> wide = random_bytes(rng, 72);
    std::fill(wide.begin() + 8, wide.end(), 0x00);
    ASSERT_EQ(read_signal_raw(s, std::span<const std::uint8_t>(wide).first(8)),
              reference_unpack(s, wide))
        << describe(s, 8);
  }
  EXPECT_GT(off_the_end, 1000);
}

// ---- whole frames ---------------------------------------------------------------------------

// The rate frame of `layout` built by the reference from the values the encoder is documented
// to send (round half away from zero, clamp to the int24 range, saturated bit).
std::array<std::uint8_t, 64> reference_rate_frame(const CanLayout& layout, double x_dps,
                                                  double y_dps, std::uint8_t counter,
                                                  std::uint8_t status) {
  std::array<std::uint8_t, 64> data{};
  bool saturated = false;
  const auto rate_raw = [&](double dps) {
    const double lsb = std::round(dps / kCanRateFactorDpsPerLsb);
    const double clamped = std::clamp(lsb, -8388608.0, 8388607.0);
    if (clamped != lsb) saturated = true;
    return static_cast<std::int64_t>(clamped);
  };
  const CanFrameLayout& f = layout.rate;
  const std::span<std::uint8_t> payload(data.data(), f.dlc);
  reference_pack(*f.signal(kCanSignalRateX), static_cast<std::uint64_t>(rate_raw(x_dps)), payload);
  reference_pack(*f.signal(kCanSignalRateY), static_cast<std::uint64_t>(rate_raw(y_dps)), payload);
  if (saturated) status = static_cast<std::uint8_t>(status | kCanStatusSaturated);
  reference_pack(*f.signal(kCanSignalCounter), counter, payload);
  reference_pack(*f.signal(kCanSignalStatus), status, payload);
  return data;
}

// The default layout with every signal big-endian at the same bytes (the DBC start bit of a
// Motorola signal is its most significant bit: byte * 8 + 7 of its first byte), and a CAN FD
// variant whose signals sit at odd places of a 64-byte payload.
CanLayout motorola_layout() {
  CanLayout l = default_can_layout();
  for (CanFrameLayout* f : {&l.rate, &l.aux, &l.heartbeat, &l.error}) {
    for (CanSignal& s : f->signals) {
      s.start_bit = static_cast<std::uint16_t>((s.start_bit / 8) * 8 + 7);
      s.little_endian = false;
    }
  }
  l.resolve();
  return l;
}

CanLayout fd_layout(bool little_endian) {
  CanLayout l = default_can_layout();
  l.rate.dlc = 64;
  const std::array<std::uint16_t, 4> starts = little_endian
                                                  ? std::array<std::uint16_t, 4>{3, 197, 300, 503}
                                                  : std::array<std::uint16_t, 4>{5, 194, 302, 500};
  for (std::size_t i = 0; i < l.rate.signals.size(); ++i) {
    l.rate.signals[i].start_bit = starts[i];
    l.rate.signals[i].little_endian = little_endian;
  }
  l.resolve();
  return l;
}

TEST(CanSignalPackingTest, RateFramesMatchReferenceForSeveralLayouts) {
  std::mt19937_64 rng(kSeed + 4);
  std::uniform_real_distribution<double> rate(-530.0, 530.0);
  std::uniform_int_distribution<int> byte(0, 255);
  const std::vector<CanLayout> layouts = {default_can_layout(), motorola_layout(), fd_layout(true),
                                          fd_layout(false)};
  for (std::size_t li = 0; li < layouts.size(); ++li) {
    const CanLayout& layout = layouts[li];
    ASSERT_EQ(layout.validate(), std::nullopt) << "layout " << li;
    for (int n = 0; n < 5000; ++n) {
      double x = rate(rng);
      double y = rate(rng);
      if (n == 0) x = y = 0.0;
      if (n == 1) x = -512.0, y = 8388607.0 / 16384.0;  // the ends of the range
      const auto counter = static_cast<std::uint8_t>(byte(rng));
      const auto status = static_cast<std::uint8_t>(byte(rng) & 0x77);
      const CanFrameBytes frame = encode_rate_frame(layout, x, y, counter, status);
      ASSERT_EQ(frame.data, reference_rate_frame(layout, x, y, counter, status))
          << "layout " << li << " x " << x << " y " << y;
      const std::optional<CanRateValues> back = decode_rate_frame(layout, frame);
      ASSERT_TRUE(back.has_value());
      EXPECT_EQ(back->counter, counter);
      EXPECT_EQ(back->rate_x_dps,
                std::clamp(std::round(x * 16384.0), -8388608.0, 8388607.0) / 16384.0);
    }
  }
}

}  // namespace
}  // namespace gyrogate::protocol
