// The incremental Modbus RTU framer: requests found behind random line noise with every dropped
// byte counted, the CRC work per byte bounded (counted through Counters::crc_byte_steps), the
// same frames and drops as frame_modbus_rtu() applied after every byte (the reference), the
// same result however the bytes are split, flush() at a silence, and each drop reason.
#include "protocol/modbus_rtu_framer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "protocol/modbus_adu.hpp"

namespace gyrogate::protocol {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes with_crc(Bytes frame) {
  const std::array<std::uint8_t, 2> crc = modbus_rtu_crc_bytes(frame);
  frame.push_back(crc[0]);
  frame.push_back(crc[1]);
  return frame;
}

// The bound of the header: at most 2 * 254 CRC steps per byte fed (plus one front's 254).
std::uint64_t step_bound(std::uint64_t bytes_fed) { return 2 * 254 * (bytes_fed + 1); }

struct Outcome {
  std::vector<Bytes> frames;
  std::uint64_t discarded = 0;
  std::size_t buffered = 0;
  friend bool operator==(const Outcome&, const Outcome&) = default;
};

// Feeds `stream` in pieces of the given sizes (cycled; the rest in one piece when empty).
Outcome run_framer(ModbusRtuFramer& framer, const Bytes& stream,
                   const std::vector<std::size_t>& pieces = {}) {
  Outcome out;
  std::size_t at = 0;
  std::size_t piece = 0;
  std::size_t max_buffered = 0;
  while (at < stream.size()) {
    std::size_t n = pieces.empty() ? stream.size() - at : pieces[piece++ % pieces.size()];
    n = std::min(n, stream.size() - at);
    std::span<const std::uint8_t> input(stream.data() + at, n);
    while (const std::optional<ModbusRtuFramer::Frame> f = framer.next(input)) {
      out.frames.emplace_back(f->adu.begin(), f->adu.end());
      EXPECT_EQ(f->address, f->adu[0]);
      EXPECT_EQ(f->function, f->adu[1]);
      max_buffered = std::max(max_buffered, framer.buffered_bytes());
    }
    EXPECT_TRUE(input.empty());
    max_buffered = std::max(max_buffered, framer.buffered_bytes());
    at += n;
  }
  EXPECT_LE(max_buffered, kModbusRtuMaxAduLength);
  out.discarded = framer.counters().bytes_discarded;
  out.buffered = framer.buffered_bytes();
  return out;
}

Outcome run_framer(const Bytes& stream, const std::vector<std::size_t>& pieces = {}) {
  ModbusRtuFramer framer;
  return run_framer(framer, stream, pieces);
}

// frame_modbus_rtu() after every byte, as the server did before the framer.
Outcome run_reference(const Bytes& stream) {
  Outcome out;
  Bytes buffer;
  for (const std::uint8_t b : stream) {
    buffer.push_back(b);
    for (;;) {
      const ModbusRtuFrame f = frame_modbus_rtu(buffer);
      if (f.status == ModbusFrameStatus::kNeedMore) break;
      if (f.status == ModbusFrameStatus::kInvalid) {
        buffer.erase(buffer.begin());
        ++out.discarded;
        continue;
      }
      out.frames.emplace_back(buffer.begin(),
                              buffer.begin() + static_cast<std::ptrdiff_t>(f.length));
      buffer.erase(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(f.length));
    }
  }
  out.buffered = buffer.size();
  return out;
}

Bytes random_bytes(std::mt19937& rng, std::size_t n) {
  std::uniform_int_distribution<int> byte(0, 255);
  Bytes out(n);
  for (std::uint8_t& b : out) b = static_cast<std::uint8_t>(byte(rng));
  return out;
}

// A stream of noise, good requests of each supported function, bad CRCs and frames of other
// functions, in a seeded random order.
Bytes mixed_stream(std::uint32_t seed, std::size_t pieces) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> kind(0, 6);
  std::uniform_int_distribution<int> len(1, 40);
  Bytes out;
  for (std::size_t i = 0; i < pieces; ++i) {
    Bytes part;
    switch (kind(rng)) {
      case 0:
        part = random_bytes(rng, static_cast<std::size_t>(len(rng)));
        break;
      case 1:
        part = with_crc({0x07, 0x04, 0x00, 0x0A, 0x00, 0x02});
        break;
      case 2:
        part = with_crc({0x01, 0x06, 0x00, 0x04, 0x00, 0x19});
        break;
      case 3: {
        const std::uint8_t q = static_cast<std::uint8_t>(1 + len(rng) % 10);
        part = {0x07, 0x10, 0x00, 0x02, 0x00, q, static_cast<std::uint8_t>(2 * q)};
        const Bytes values = random_bytes(rng, 2U * q);
        part.insert(part.end(), values.begin(), values.end());
        part = with_crc(part);
        break;
      }
      case 4:
        part = with_crc({0x07, 0x03, 0x00, 0x00, 0x00, 0x01});
        part.back() ^= 0x5A;  // bad CRC
        break;
      case 5: {
        part = {0x07, 0x2B, 0x0E};
        const Bytes more = random_bytes(rng, static_cast<std::size_t>(len(rng) % 6));
        part.insert(part.end(), more.begin(), more.end());
        part = with_crc(part);
        break;
      }
      default:
        part = {0x07, 0x03, 0x00};  // a request cut short
        break;
    }
    out.insert(out.end(), part.begin(), part.end());
  }
  return out;
}

TEST(ModbusRtuFramer, OneRequest) {
  const Bytes request = with_crc({0x07, 0x04, 0x00, 0x0A, 0x00, 0x02});
  ModbusRtuFramer framer;
  std::span<const std::uint8_t> input(request);
  const std::optional<ModbusRtuFramer::Frame> f = framer.next(input);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(Bytes(f->adu.begin(), f->adu.end()), request);
  EXPECT_EQ(f->address, 0x07);
  EXPECT_EQ(f->function, 0x04);
  EXPECT_TRUE(f->supported);
  EXPECT_TRUE(input.empty());
  EXPECT_FALSE(framer.next(input).has_value());
  EXPECT_EQ(framer.counters().frames, 1U);
  EXPECT_EQ(framer.counters().bytes_fed, 8U);
  EXPECT_EQ(framer.counters().bytes_discarded, 0U);
  EXPECT_EQ(framer.counters().crc_byte_steps, 6U);  // the CRC of the 6 bytes before it, once
  EXPECT_EQ(framer.buffered_bytes(), 0U);
}

TEST(ModbusRtuFramer, RequestBehindRandomNoiseIsFoundAndEveryDroppedByteCounted) {
  const Bytes request = with_crc({0x07, 0x03, 0x00, 0x02, 0x00, 0x04});
  for (const std::size_t noise_bytes : {std::size_t{1}, std::size_t{255}, std::size_t{256},
                                        std::size_t{1000}, std::size_t{20000}}) {
    SCOPED_TRACE(noise_bytes);
    std::mt19937 rng(static_cast<std::uint32_t>(noise_bytes));
    Bytes stream = random_bytes(rng, noise_bytes);
    stream.insert(stream.end(), request.begin(), request.end());
    ModbusRtuFramer framer;
    const Outcome out = run_framer(framer, stream, {1, 7, 64, 3});
    ASSERT_FALSE(out.frames.empty());
    EXPECT_EQ(out.frames.back(), request);
    // Noise may hold frames of other functions whose CRC matches by chance (1 in 65536 per
    // candidate length): each is a CRC-correct frame, and with the drops they account for every
    // noise byte.
    std::uint64_t noise_in_frames = 0;
    for (std::size_t i = 0; i + 1 < out.frames.size(); ++i) {
      const Bytes& f = out.frames[i];
      EXPECT_EQ(with_crc(Bytes(f.begin(), f.end() - 2)), f);
      noise_in_frames += f.size();
    }
    EXPECT_EQ(out.discarded + noise_in_frames, noise_bytes);
    EXPECT_EQ(framer.counters().bytes_discarded, out.discarded);
    EXPECT_EQ(framer.counters().bytes_fed, stream.size());
    EXPECT_EQ(framer.counters().frames, out.frames.size());
    EXPECT_EQ(framer.buffered_bytes(), 0U);
    EXPECT_GT(out.discarded, noise_bytes / 2);
    // Bounded work: frame_modbus_rtu() called after every byte needs about 32 000 steps per
    // noise byte once 256 bytes are held; the framer at most 508.
    EXPECT_LE(framer.counters().crc_byte_steps, step_bound(stream.size()))
        << framer.counters().crc_byte_steps << " CRC steps for " << stream.size() << " bytes";
  }
}

TEST(ModbusRtuFramer, WorkPerByteIsBoundedOnAdversarialLines) {
  std::mt19937 rng(7);
  std::vector<Bytes> lines;
  lines.emplace_back(30000, 0x00);  // function 0x00: a CRC candidate at every length
  lines.emplace_back(30000, 0x03);  // a supported candidate at every byte
  lines.emplace_back(30000, 0x10);  // 0x10 with byte count 0x10: 25-byte candidates everywhere
  lines.emplace_back(30000, 0xFF);
  Bytes pattern;  // address, 0x10, ..., byte count 247: the longest candidates
  for (int i = 0; i < 3000; ++i) {
    const Bytes part = {0x01, 0x10, 0x00, 0x00, 0x00, 0x7B, 0xF7, 0x10, 0x10, 0x10};
    pattern.insert(pattern.end(), part.begin(), part.end());
  }
  lines.push_back(pattern);
  lines.push_back(random_bytes(rng, 30000));
  for (std::size_t i = 0; i < lines.size(); ++i) {
    SCOPED_TRACE(i);
    ModbusRtuFramer framer;
    const Outcome out = run_framer(framer, lines[i], {1, 100, 1024});
    EXPECT_EQ(framer.counters().bytes_fed, lines[i].size());
    EXPECT_LE(framer.counters().crc_byte_steps, step_bound(lines[i].size()))
        << framer.counters().crc_byte_steps << " CRC steps for " << lines[i].size() << " bytes";
    EXPECT_LE(framer.buffered_bytes(), kModbusRtuMaxAduLength);
    ::testing::Test::RecordProperty(
        "crc_steps_per_byte_" + std::to_string(i),
        std::to_string(framer.counters().crc_byte_steps / lines[i].size()));
    // The reference on a prefix (it is the slow one: about 32 000 CRC steps per byte).
    const Bytes prefix(lines[i].begin(), lines[i].begin() + 2000);
    EXPECT_EQ(run_framer(prefix, {1, 100}), run_reference(prefix));
  }
}

TEST(ModbusRtuFramer, SameFramesAndDropsAsTheReferenceAfterEveryByte) {
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE(seed);
    const Bytes stream = mixed_stream(seed, 200);
    const Outcome reference = run_reference(stream);
    ModbusRtuFramer framer;
    const Outcome framed = run_framer(framer, stream, {1});
    EXPECT_EQ(framed, reference);
    EXPECT_GT(reference.frames.size(), 50U);
    EXPECT_GT(reference.discarded, 0U);
    EXPECT_LE(framer.counters().crc_byte_steps, step_bound(stream.size()));
  }
}

TEST(ModbusRtuFramer, HowTheBytesAreSplitChangesNothing) {
  const Bytes stream = mixed_stream(99, 400);
  const Outcome whole = run_framer(stream);
  EXPECT_EQ(run_framer(stream, {1}), whole);
  EXPECT_EQ(run_framer(stream, {2, 3, 5, 7, 11, 13}), whole);
  EXPECT_EQ(run_framer(stream, {255, 256, 257}), whole);
  EXPECT_EQ(run_framer(stream, {1024}), whole);
}

TEST(ModbusRtuFramer, TwoRequestsInOneRead) {
  const Bytes a = with_crc({0x07, 0x04, 0x00, 0x0A, 0x00, 0x02});
  const Bytes b = with_crc({0x07, 0x06, 0x00, 0x04, 0x00, 0x19});
  Bytes both = a;
  both.insert(both.end(), b.begin(), b.end());
  ModbusRtuFramer framer;
  std::span<const std::uint8_t> input(both);
  const std::optional<ModbusRtuFramer::Frame> first = framer.next(input);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(Bytes(first->adu.begin(), first->adu.end()), a);
  const std::optional<ModbusRtuFramer::Frame> second = framer.next(input);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(Bytes(second->adu.begin(), second->adu.end()), b);
  EXPECT_FALSE(framer.next(input).has_value());
  EXPECT_EQ(framer.counters().frames, 2U);
}

TEST(ModbusRtuFramer, FlushDropsWhatIsHeldAndCountsIt) {
  ModbusRtuFramer framer;
  const Bytes cut = {0x07, 0x03, 0x00, 0x01};  // half a request: waits for more
  std::span<const std::uint8_t> input(cut);
  EXPECT_FALSE(framer.next(input).has_value());
  EXPECT_EQ(framer.buffered_bytes(), 4U);
  EXPECT_EQ(framer.flush(), 4U);
  EXPECT_EQ(framer.counters().bytes_flushed, 4U);
  EXPECT_EQ(framer.counters().bytes_discarded, 0U);
  EXPECT_EQ(framer.buffered_bytes(), 0U);
  // Without the flush, the next request would complete the cut one with a bad CRC.
  const Bytes request = with_crc({0x07, 0x03, 0x00, 0x02, 0x00, 0x04});
  input = std::span<const std::uint8_t>(request);
  const std::optional<ModbusRtuFramer::Frame> f = framer.next(input);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(Bytes(f->adu.begin(), f->adu.end()), request);
  EXPECT_EQ(framer.counters().bytes_discarded, 0U);
  // clear() drops without counting.
  input = std::span<const std::uint8_t>(cut);
  EXPECT_FALSE(framer.next(input).has_value());
  framer.clear();
  EXPECT_EQ(framer.buffered_bytes(), 0U);
  EXPECT_EQ(framer.counters().bytes_flushed, 4U);
}

TEST(ModbusRtuFramer, EachDropSaysWhy) {
  const auto last_discard_after = [](const Bytes& stream) {
    ModbusRtuFramer framer;
    std::span<const std::uint8_t> input(stream);
    while (framer.next(input)) {
    }
    return framer.last_discard();
  };
  EXPECT_EQ(last_discard_after({}), ModbusRtuDiscard::kNone);
  Bytes bad = with_crc({0x07, 0x04, 0x00, 0x0A, 0x00, 0x02});
  bad.back() ^= 1;
  EXPECT_EQ(last_discard_after({bad.begin(), bad.begin() + 8}), ModbusRtuDiscard::kBadCrc);
  EXPECT_EQ(last_discard_after({0x07, 0x10, 0x00, 0x00, 0x00, 0x7C, 0xF8}),
            ModbusRtuDiscard::kTooLong);
  EXPECT_EQ(last_discard_after(Bytes(256, 0xFF)), ModbusRtuDiscard::kNoCrcMatch);
  Bytes follows = {0x07, 0x03, 0x00};
  const Bytes good = with_crc({0x07, 0x04, 0x00, 0x0A, 0x00, 0x02});
  follows.insert(follows.end(), good.begin(), good.end());
  EXPECT_EQ(last_discard_after(follows), ModbusRtuDiscard::kFrameFollows);
  EXPECT_EQ(to_string(ModbusRtuDiscard::kBadCrc), "bad CRC");
}

TEST(ModbusRtuFramer, OtherFunctionsEndAtTheirFirstCrcMatch) {
  const Bytes unknown = with_crc({0x07, 0x2B, 0x0E, 0x01, 0x00});
  ModbusRtuFramer framer;
  std::span<const std::uint8_t> input(unknown);
  const std::optional<ModbusRtuFramer::Frame> f = framer.next(input);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(Bytes(f->adu.begin(), f->adu.end()), unknown);
  EXPECT_FALSE(f->supported);
  EXPECT_EQ(f->function, 0x2B);
}

}  // namespace
}  // namespace gyrogate::protocol
