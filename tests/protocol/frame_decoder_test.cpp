#include "protocol/frame_decoder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "protocol/frame_encoder.hpp"
#include "protocol/frame_presets.hpp"

namespace gyrogate::protocol {
namespace {

using Bytes = std::vector<std::uint8_t>;

std::vector<FrameLayout> all_presets() {
  std::vector<FrameLayout> out;
  for (const std::string_view name : frame_preset_names()) out.push_back(*find_frame_preset(name));
  return out;
}

std::uint64_t modulus_of(const FrameLayout& layout) {
  return layout.field_for(FrameFieldRole::kCounter)->counter_modulus;
}

// A plausible sample: rates within +-400 deg/s, temperature 20..40 degC.
GyroSample random_sample(std::mt19937& rng, std::uint32_t counter) {
  std::uniform_real_distribution<double> rate(-400.0, 400.0);
  std::uniform_real_distribution<double> temp(20.0, 40.0);
  GyroSample s;
  s.rate_x_dps = rate(rng);
  s.rate_y_dps = rate(rng);
  s.rate_z_dps = rate(rng);
  s.temp_degC = temp(rng);
  s.counter = counter;
  s.status = static_cast<std::uint16_t>(rng() & 0xFF);
  s.latency_us = static_cast<std::uint32_t>(rng() % 1000);
  return s;
}

// `n` frames with consecutive counters from `first`, and the samples they were made from.
Bytes encode_frames(const FrameLayout& layout, std::size_t n, std::uint32_t first,
                    std::vector<GyroSample>* sent = nullptr, std::uint32_t seed = 1,
                    bool suffix = false) {
  const FrameEncoder encoder(layout, suffix);
  std::mt19937 rng(seed);
  Bytes stream;
  for (std::size_t i = 0; i < n; ++i) {
    const GyroSample s = random_sample(rng, first + static_cast<std::uint32_t>(i));
    EXPECT_FALSE(encoder.append(s, stream).saturated());
    if (sent != nullptr) sent->push_back(s);
  }
  return stream;
}

struct Decoded {
  std::vector<GyroSample> samples;
  FrameDecoderCounters counters;
  std::size_t buffered = 0;
};

Decoded decode(const FrameLayout& layout, const Bytes& bytes) {
  FrameDecoder decoder(layout);
  Decoded d;
  decoder.feed(bytes, [&](const GyroSample& s) { d.samples.push_back(s); });
  d.counters = decoder.counters();
  d.buffered = decoder.buffered_bytes();
  return d;
}

// Feeds `bytes` in pieces cut at `cuts` (increasing offsets).
Decoded decode_in_pieces(const FrameLayout& layout, const Bytes& bytes,
                         const std::vector<std::size_t>& cuts) {
  FrameDecoder decoder(layout);
  Decoded d;
  std::size_t from = 0;
  auto feed_to = [&](std::size_t to) {
    decoder.feed(std::span<const std::uint8_t>(bytes.data() + from, to - from),
                 [&](const GyroSample& s) { d.samples.push_back(s); });
    from = to;
  };
  for (const std::size_t cut : cuts) feed_to(cut);
  feed_to(bytes.size());
  d.counters = decoder.counters();
  d.buffered = decoder.buffered_bytes();
  return d;
}

bool same_sample(const GyroSample& a, const GyroSample& b) {
  return a.rate_x_dps == b.rate_x_dps && a.rate_y_dps == b.rate_y_dps &&
         a.rate_z_dps == b.rate_z_dps && a.temp_degC == b.temp_degC && a.counter == b.counter &&
         a.status == b.status && a.latency_us == b.latency_us && a.has_rate_y == b.has_rate_y &&
         a.has_rate_z == b.has_rate_z && a.has_temp == b.has_temp &&
         a.has_counter == b.has_counter && a.has_status == b.has_status &&
         a.has_latency == b.has_latency;
}

void expect_same(const Decoded& got, const Decoded& want, const std::string& what) {
  ASSERT_EQ(got.samples.size(), want.samples.size()) << what;
  for (std::size_t i = 0; i < got.samples.size(); ++i) {
    EXPECT_TRUE(same_sample(got.samples[i], want.samples[i])) << what << " sample " << i;
  }
  EXPECT_EQ(got.counters, want.counters) << what;
  EXPECT_EQ(got.buffered, want.buffered) << what;
}

// Each value within half an LSB of what was sent (float32: within float rounding).
void expect_close(const FrameLayout& layout, const GyroSample& got, const GyroSample& sent) {
  auto tolerance = [&](FrameFieldRole role, double value) {
    const FrameField* f = layout.field_for(role);
    if (f->type == FrameFieldType::kFloat32) return std::abs(value) * 1e-7;
    return std::abs(f->scale) * 0.5 + 1e-12;
  };
  EXPECT_NEAR(got.rate_x_dps, sent.rate_x_dps, tolerance(FrameFieldRole::kRateX, sent.rate_x_dps));
  EXPECT_NEAR(got.rate_y_dps, sent.rate_y_dps, tolerance(FrameFieldRole::kRateY, sent.rate_y_dps));
  EXPECT_NEAR(got.rate_z_dps, sent.rate_z_dps, tolerance(FrameFieldRole::kRateZ, sent.rate_z_dps));
  if (layout.field_for(FrameFieldRole::kTemperature) != nullptr) {
    ASSERT_TRUE(got.has_temp);
    EXPECT_NEAR(got.temp_degC, sent.temp_degC,
                tolerance(FrameFieldRole::kTemperature, sent.temp_degC));
  }
  EXPECT_EQ(got.counter, sent.counter % modulus_of(layout));
  const FrameField* status = layout.field_for(FrameFieldRole::kStatus);
  EXPECT_EQ(got.status, status->type == FrameFieldType::kUint8 ? sent.status & 0xFF : sent.status);
  if (layout.field_for(FrameFieldRole::kLatency) != nullptr) {
    EXPECT_EQ(got.latency_us, sent.latency_us);
  }
}

TEST(FrameDecoderTest, InvalidLayoutThrowsWithTheValidationMessage) {
  FrameLayout layout = stim300_rate_layout();
  layout.length = 12;
  try {
    FrameDecoder decoder(layout);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("frame layout 'stim300_rate': checksum:"));
  }
}

TEST(FrameDecoderTest, EncoderDecoderRoundTripForEveryPreset) {
  for (const FrameLayout& layout : all_presets()) {
    std::vector<GyroSample> sent;
    // Start near the counter's wrap so the round trip crosses it.
    const auto first = static_cast<std::uint32_t>(modulus_of(layout) - 100);
    const Bytes stream = encode_frames(layout, 300, first, &sent);
    const Decoded d = decode(layout, stream);
    ASSERT_EQ(d.samples.size(), 300U) << layout.name;
    for (std::size_t i = 0; i < sent.size(); ++i) {
      SCOPED_TRACE(layout.name + " frame " + std::to_string(i));
      expect_close(layout, d.samples[i], sent[i]);
    }
    EXPECT_EQ(d.counters.good_frames, 300U);
    EXPECT_EQ(d.counters.bytes_fed, stream.size());
    EXPECT_EQ(d.counters.bytes_skipped, 0U);
    EXPECT_EQ(d.counters.lost_frames, 0U);
    EXPECT_EQ(d.counters.damaged_frames(), 0U);
    EXPECT_EQ(d.counters.false_syncs, 0U);
    EXPECT_EQ(d.buffered, 0U);
  }
}

TEST(FrameDecoderTest, Stim300WithAndWithoutCrLfSuffixMixed) {
  const FrameLayout layout = stim300_rate_layout();
  std::vector<GyroSample> sent;
  Bytes stream = encode_frames(layout, 3, 10, &sent, 5, /*suffix=*/true);
  const Bytes plain = encode_frames(layout, 3, 13, &sent, 6, /*suffix=*/false);
  stream.insert(stream.end(), plain.begin(), plain.end());
  const Decoded d = decode(layout, stream);
  ASSERT_EQ(d.samples.size(), 6U);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(d.samples[i].counter, 10 + i);
  EXPECT_EQ(d.counters.bytes_skipped, 0U);
  EXPECT_EQ(d.counters.lost_frames, 0U);
  EXPECT_EQ(d.counters.bytes_fed, 3U * 20U + 3U * 18U);
}

TEST(FrameDecoderTest, DamagedSuffixIsSkippedWithoutLosingFrames) {
  const FrameLayout layout = stim300_rate_layout();
  Bytes stream = encode_frames(layout, 4, 0, nullptr, 3, /*suffix=*/true);
  stream[18 + 1] = 0x0B;       // frame 0's LF damaged
  stream[2 * 20 + 18] = 0x0E;  // frame 1's CR damaged
  const Decoded d = decode(layout, stream);
  ASSERT_EQ(d.samples.size(), 4U);
  EXPECT_EQ(d.counters.lost_frames, 0U);
  EXPECT_EQ(d.counters.bytes_skipped, 4U);  // CR + bad LF, bad CR + LF
  EXPECT_EQ(d.counters.damaged_frames(), 0U);
}

// A reopened device: the half frame before the interruption is skipped, the frames missed while
// unplugged count as lost, and the counters still add up.
TEST(FrameDecoderTest, RestartStreamDropsThePartialFrameAndCountsTheGap) {
  for (const FrameLayout& layout : all_presets()) {
    const Bytes before = encode_frames(layout, 10, 0, nullptr, 21);
    const Bytes after = encode_frames(layout, 10, 15, nullptr, 22);  // counters 15..24
    FrameDecoder decoder(layout);
    std::size_t samples = 0;
    const auto count = [&](const GyroSample&) { ++samples; };
    const std::size_t half = layout.length / 2;
    decoder.feed(std::span<const std::uint8_t>(before.data(), before.size() - half), count);
    EXPECT_EQ(decoder.buffered_bytes(), layout.length - half) << layout.name;
    decoder.restart_stream();
    EXPECT_EQ(decoder.buffered_bytes(), 0U) << layout.name;
    decoder.feed(after, count);
    const FrameDecoderCounters& c = decoder.counters();
    EXPECT_EQ(samples, 19U) << layout.name;
    EXPECT_EQ(c.good_frames, 19U) << layout.name;
    EXPECT_EQ(c.lost_frames, 6U) << layout.name;  // frame 9 (cut) and 10..14
    EXPECT_EQ(c.bytes_skipped, layout.length - half) << layout.name;
    EXPECT_EQ(c.damaged_frames(), 0U) << layout.name;
    EXPECT_EQ(c.bytes_fed, c.good_frames * layout.length + c.bytes_skipped) << layout.name;
  }
}

TEST(FrameDecoderTest, ResyncAfterGarbageWithoutSyncBytes) {
  for (const FrameLayout& layout : all_presets()) {
    std::mt19937 rng(99);
    auto garbage = [&](std::size_t n) {
      Bytes g;
      while (g.size() < n) {
        const auto b = static_cast<std::uint8_t>(rng());
        if (b != layout.sync[0]) g.push_back(b);
      }
      return g;
    };
    std::vector<GyroSample> sent;
    Bytes stream = garbage(200);
    const Bytes a = encode_frames(layout, 50, 0, &sent, 11);
    const Bytes g = garbage(37);
    const Bytes b = encode_frames(layout, 50, 50, &sent, 12);
    stream.insert(stream.end(), a.begin(), a.end());
    stream.insert(stream.end(), g.begin(), g.end());
    stream.insert(stream.end(), b.begin(), b.end());
    const Decoded d = decode(layout, stream);
    ASSERT_EQ(d.samples.size(), 100U) << layout.name;
    for (std::size_t i = 0; i < 100; ++i) {
      SCOPED_TRACE(layout.name + " frame " + std::to_string(i));
      expect_close(layout, d.samples[i], sent[i]);
    }
    EXPECT_EQ(d.counters.bytes_skipped, 237U) << layout.name;
    EXPECT_EQ(d.counters.lost_frames, 0U) << layout.name;
    EXPECT_EQ(d.counters.damaged_frames(), 0U) << layout.name;
    EXPECT_EQ(d.counters.false_syncs, 0U) << layout.name;
  }
}

TEST(FrameDecoderTest, ResyncAfterRandomGarbageHoldingSyncBytes) {
  for (const FrameLayout& layout : all_presets()) {
    std::mt19937 rng(1234);
    Bytes stream;
    for (int i = 0; i < 500; ++i) stream.push_back(static_cast<std::uint8_t>(rng()));
    // Some sync sequences and partial frames inside the garbage.
    stream.insert(stream.end(), layout.sync.begin(), layout.sync.end());
    stream.insert(stream.end(), layout.sync.begin(), layout.sync.end());
    const Bytes frames = encode_frames(layout, 20, 7, nullptr, 13);
    stream.insert(stream.end(), frames.begin(), frames.begin() + 9);
    const std::size_t garbage_size = stream.size();
    stream.insert(stream.end(), frames.begin(), frames.end());
    const Decoded d = decode(layout, stream);
    ASSERT_EQ(d.samples.size(), 20U) << layout.name;
    EXPECT_EQ(d.samples.front().counter, 7U);
    EXPECT_EQ(d.counters.bytes_skipped, garbage_size) << layout.name;
    EXPECT_GT(d.counters.false_syncs, 0U) << layout.name;  // the planted syncs were tried
    EXPECT_EQ(d.counters.lost_frames, 0U);
  }
}

TEST(FrameDecoderTest, FrameStartingInsideATruncatedOneIsFound) {
  for (const FrameLayout& layout : all_presets()) {
    const Bytes frames = encode_frames(layout, 2, 0, nullptr, 21);
    const std::size_t cut = layout.length / 2;
    Bytes stream(frames.begin(), frames.begin() + cut);  // first frame cut short
    stream.insert(stream.end(), frames.begin() + layout.length, frames.end());
    const Decoded d = decode(layout, stream);
    ASSERT_EQ(d.samples.size(), 1U) << layout.name;
    EXPECT_EQ(d.samples[0].counter, 1U);
    EXPECT_EQ(d.counters.bytes_skipped, cut);
    // The truncated candidate at least (sync-like data bytes inside it may add more).
    EXPECT_GE(d.counters.false_syncs, 1U) << layout.name;
  }
}

TEST(FrameDecoderTest, EverySplitPointGivesTheSameResult) {
  for (const FrameLayout& layout : all_presets()) {
    // Garbage, frames, a corrupted frame, garbage, frames, and a partial frame at the end.
    Bytes stream = {0x00, 0x13, layout.sync[0], 0x42, 0x77};
    const Bytes a = encode_frames(layout, 3, 0, nullptr, 31);
    stream.insert(stream.end(), a.begin(), a.end());
    Bytes bad = encode_frames(layout, 1, 3, nullptr, 32);
    bad[layout.length - 3] ^= 0x5A;
    stream.insert(stream.end(), bad.begin(), bad.end());
    const Bytes b = encode_frames(layout, 2, 4, nullptr, 33);
    stream.insert(stream.end(), b.begin(), b.end());
    // (A sync byte, but one past where the next frame is expected: a false sync, not damage.)
    stream.insert(stream.end(), {0x01, layout.sync[0]});
    const Bytes c = encode_frames(layout, 2, 6, nullptr, 34);
    stream.insert(stream.end(), c.begin(), c.end());
    stream.insert(stream.end(), c.begin(), c.begin() + 5);

    const Decoded whole = decode(layout, stream);
    ASSERT_EQ(whole.samples.size(), 7U) << layout.name;
    EXPECT_EQ(whole.counters.lost_frames, 1U);
    EXPECT_EQ(whole.counters.damaged_frames(), 1U);
    EXPECT_EQ(whole.buffered, 5U);
    for (std::size_t cut = 0; cut <= stream.size(); ++cut) {
      expect_same(decode_in_pieces(layout, stream, {cut}), whole,
                  layout.name + " cut at " + std::to_string(cut));
    }
    std::vector<std::size_t> every_byte;
    for (std::size_t i = 1; i < stream.size(); ++i) every_byte.push_back(i);
    expect_same(decode_in_pieces(layout, stream, every_byte), whole, layout.name + " bytewise");
    std::mt19937 rng(5);
    for (int trial = 0; trial < 50; ++trial) {
      std::set<std::size_t> cuts;
      for (int k = 0; k < 6; ++k) cuts.insert(rng() % stream.size());
      expect_same(decode_in_pieces(layout, stream, {cuts.begin(), cuts.end()}), whole,
                  layout.name + " random cuts " + std::to_string(trial));
    }
  }
}

TEST(FrameDecoderTest, OutputBufferApiStopsWhenFullAndResumes) {
  const FrameLayout layout = kvh_dsp1760_layout();
  const Bytes stream = encode_frames(layout, 5, 0, nullptr, 41);
  FrameDecoder decoder(layout);
  std::array<GyroSample, 2> out;
  std::span<const std::uint8_t> rest(stream);

  const auto r0 = decoder.feed(rest, std::span<GyroSample>(out.data(), 0));
  EXPECT_EQ(r0.bytes_consumed, 0U);  // no room: nothing consumed
  EXPECT_EQ(r0.samples, 0U);

  std::vector<std::uint32_t> counters;
  while (!rest.empty()) {
    const auto r = decoder.feed(rest, out);
    ASSERT_GT(r.bytes_consumed, 0U);
    ASSERT_LE(r.samples, 2U);
    for (std::size_t i = 0; i < r.samples; ++i) counters.push_back(out[i].counter);
    rest = rest.subspan(r.bytes_consumed);
  }
  EXPECT_EQ(counters, (std::vector<std::uint32_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(decoder.counters().bytes_fed, stream.size());
}

TEST(FrameDecoderTest, EachSingleCorruptedByteLosesExactlyTheFrameItTouched) {
  for (const FrameLayout& layout : all_presets()) {
    std::vector<GyroSample> sent;
    const Bytes clean = encode_frames(layout, 5, 0, &sent, 51);
    const Decoded reference = decode(layout, clean);
    ASSERT_EQ(reference.samples.size(), 5U);
    for (std::size_t offset = 0; offset < layout.length; ++offset) {
      for (const std::uint8_t flip : {0x01, 0x80, 0xFF}) {
        Bytes stream = clean;
        stream[2 * layout.length + offset] ^= flip;  // inside frame 2
        const Decoded d = decode(layout, stream);
        const std::string what =
            layout.name + " byte " + std::to_string(offset) + " ^ " + std::to_string(flip);
        ASSERT_EQ(d.samples.size(), 4U) << what;
        for (std::size_t i = 0, k = 0; i < 5; ++i) {
          if (i == 2) continue;
          EXPECT_TRUE(same_sample(d.samples[k++], reference.samples[i])) << what;
        }
        EXPECT_EQ(d.counters.lost_frames, 1U) << what;
        EXPECT_EQ(d.counters.bytes_skipped, layout.length) << what;
        const bool in_sync = offset < layout.sync.size();
        EXPECT_EQ(d.counters.damaged_frames(), in_sync ? 0U : 1U) << what;
        const bool in_trailer = offset >= layout.length - layout.trailer.size();
        EXPECT_EQ(d.counters.bad_trailers, in_trailer ? 1U : 0U) << what;
      }
    }
  }
}

// The acceptance case: 1 byte in 1000 corrupted at random. Only the frames touched are
// lost, nothing corrupted is published, and the counters match what was injected.
TEST(FrameDecoderTest, RandomCorruptionOneByteInAThousand) {
  for (const FrameLayout& layout : all_presets()) {
    constexpr std::size_t kFrames = 20000;
    const Bytes clean = encode_frames(layout, kFrames, 0, nullptr, 61);
    const Decoded reference = decode(layout, clean);
    ASSERT_EQ(reference.samples.size(), kFrames);

    std::mt19937 rng(62);
    std::uniform_int_distribution<int> per_mille(0, 999);
    std::uniform_int_distribution<int> flip(1, 255);
    Bytes stream = clean;
    std::set<std::size_t> touched;          // frames with at least one corrupted byte
    std::set<std::size_t> touched_in_sync;  // ... of which one in the sync bytes
    // ... of which the first byte became the optional suffix's first (CR): the decoder then
    // takes it for the suffix and expects the frame 2 bytes on, where a sync byte in the data
    // makes a candidate at the expected position: counted damaged (at most one each).
    std::set<std::size_t> sync_became_suffix;
    // Keep the first and last frame clean: lost frames are seen between two good frames.
    for (std::size_t i = layout.length; i < stream.size() - layout.length; ++i) {
      if (per_mille(rng) != 0) continue;
      stream[i] ^= static_cast<std::uint8_t>(flip(rng));
      const std::size_t frame = i / layout.length;
      const std::size_t offset = i % layout.length;
      touched.insert(frame);
      if (offset < layout.sync.size()) touched_in_sync.insert(frame);
    }
    for (const std::size_t frame : touched_in_sync) {
      if (!layout.optional_suffix.empty() &&
          stream[frame * layout.length] == layout.optional_suffix[0]) {
        sync_became_suffix.insert(frame);
      }
    }
    ASSERT_GT(touched.size(), 100U) << layout.name;  // the test does exercise corruption

    const Decoded d = decode(layout, stream);
    EXPECT_EQ(d.counters.good_frames, kFrames - touched.size()) << layout.name;
    EXPECT_EQ(d.counters.lost_frames, touched.size()) << layout.name;
    EXPECT_GE(d.counters.damaged_frames(), touched.size() - touched_in_sync.size()) << layout.name;
    EXPECT_LE(d.counters.damaged_frames(),
              touched.size() - touched_in_sync.size() + sync_became_suffix.size())
        << layout.name;
    // Every published sample is an untouched frame's, bit for bit, in order.
    ASSERT_EQ(d.samples.size(), kFrames - touched.size()) << layout.name;
    std::size_t k = 0;
    for (std::size_t i = 0; i < kFrames; ++i) {
      if (touched.count(i) != 0) continue;
      ASSERT_TRUE(same_sample(d.samples[k], reference.samples[i])) << layout.name << " frame " << i;
      ++k;
    }
  }
}

TEST(FrameDecoderTest, PureNoiseYieldsNoFrameForThePresets) {
  std::mt19937 rng(71);
  Bytes noise(1 << 20);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  for (const FrameLayout& layout : all_presets()) {
    const Decoded d = decode(layout, noise);
    EXPECT_EQ(d.counters.good_frames, 0U) << layout.name;
    EXPECT_EQ(d.counters.bytes_skipped + d.buffered, noise.size()) << layout.name;
    // One-byte syncs turn up every 256 bytes and are tried; a 4-byte header (KVH) all but never.
    if (layout.sync.size() == 1) {
      EXPECT_GT(d.counters.false_syncs, 1000U) << layout.name;
    }
  }
}

// With a weak checksum noise does contain valid frames; the decoder must publish exactly the
// ones an independent greedy scan finds (sync and sum8 verified by hand), nothing else.
TEST(FrameDecoderTest, NoiseYieldsOnlyFramesWhoseChecksumTrulyMatches) {
  FrameLayout layout;
  layout.name = "weak";
  layout.sync = {0xA5};
  layout.length = 6;
  FrameField x;
  x.name = "rate_x";
  x.role = FrameFieldRole::kRateX;
  x.offset = 1;
  x.type = FrameFieldType::kUint16;
  x.order = FrameByteOrder::kBig;
  layout.fields = {x};
  layout.checksum = {ChecksumKind::kSum8, 0, 5, 5, FrameByteOrder::kBig, 1};

  std::mt19937 rng(72);
  Bytes noise(1 << 21);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());

  std::vector<double> expected;
  for (std::size_t p = 0; p + 6 <= noise.size();) {
    std::uint8_t sum = 0;
    for (std::size_t i = p; i < p + 5; ++i) sum = static_cast<std::uint8_t>(sum + noise[i]);
    if (noise[p] == 0xA5 && sum == noise[p + 5]) {
      expected.push_back(noise[p + 1] * 256.0 + noise[p + 2]);
      p += 6;
    } else {
      ++p;
    }
  }
  ASSERT_GT(expected.size(), 10U);  // the scan does find some

  const Decoded d = decode(layout, noise);
  ASSERT_EQ(d.samples.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(d.samples[i].rate_x_dps, expected[i]);
}

TEST(FrameDecoderTest, CounterGapsCountLostFramesAcrossTheWrap) {
  const FrameLayout layout = stim300_rate_layout();
  const FrameEncoder encoder(layout);
  Bytes stream;
  GyroSample s;
  // 250 251 252 | 254 255 | 1 2 3: lost 253 and 0 (modulo 256).
  for (const std::uint32_t c : {250, 251, 252, 254, 255, 256 + 1, 2, 3}) {
    s.counter = c;
    (void)encoder.append(s, stream);
  }
  const Decoded d = decode(layout, stream);
  ASSERT_EQ(d.samples.size(), 8U);
  EXPECT_EQ(d.samples[5].counter, 1U);
  EXPECT_EQ(d.counters.lost_frames, 2U);
  EXPECT_EQ(d.counters.damaged_frames(), 0U);
}

TEST(FrameDecoderTest, CounterStepAndModulusFromTheLayout) {
  // A counter that advances by 4 per frame, modulo 64.
  FrameLayout layout = kvh_dsp1760_layout();
  FrameField& counter = layout.fields[4];
  ASSERT_EQ(counter.role, FrameFieldRole::kCounter);
  counter.counter_modulus = 64;
  counter.counter_step = 4;
  ASSERT_FALSE(layout.validate().has_value());
  const FrameEncoder encoder(layout);
  Bytes stream;
  GyroSample s;
  // 56 60 0 4 | 16: 8 and 12 lost; | 16 again: a full wrap, 64 / 4 - 1 = 15 lost.
  for (const std::uint32_t c : {56, 60, 64, 68, 80, 80}) {
    s.counter = c;
    (void)encoder.append(s, stream);
  }
  const Decoded d = decode(layout, stream);
  ASSERT_EQ(d.samples.size(), 6U);
  EXPECT_EQ(d.samples[2].counter, 0U);
  EXPECT_EQ(d.counters.lost_frames, 2U + 15U);
}

TEST(FrameDecoderTest, NonFiniteFloatWithAValidCrcIsNotPublished) {
  const FrameLayout layout = kvh_dsp1760_layout();
  const FrameEncoder encoder(layout);
  Bytes stream;
  GyroSample s;
  s.rate_x_dps = 1.0;
  for (std::uint32_t c = 0; c < 3; ++c) {
    s.counter = c;
    (void)encoder.append(s, stream);
  }
  // Frame 1's Y rate becomes a quiet NaN, frame 2's Z +infinity; CRCs fixed up.
  auto poke = [&](std::size_t frame, std::size_t offset, std::uint32_t bits) {
    std::uint8_t* f = stream.data() + frame * 36;
    write_frame_unsigned(f + offset, 4, FrameByteOrder::kBig, bits);
    const std::uint32_t crc =
        compute_checksum(ChecksumKind::kCrc32Mpeg2, std::span<const std::uint8_t>(f, 32));
    write_frame_unsigned(f + 32, 4, FrameByteOrder::kBig, crc);
  };
  poke(1, 8, 0x7FC00000U);
  poke(2, 12, 0x7F800000U);
  const Decoded d = decode(layout, stream);
  ASSERT_EQ(d.samples.size(), 1U);
  EXPECT_EQ(d.samples[0].counter, 0U);
  EXPECT_EQ(d.counters.bad_values, 2U);
  EXPECT_EQ(d.counters.bad_checksums, 0U);
}

TEST(FrameDecoderTest, BytesAreAccountedFor) {
  const FrameLayout layout = epson_g370pdf1_burst_layout();
  Bytes stream = {0x01, 0x02, 0x80, 0x03};
  const Bytes frames = encode_frames(layout, 10, 0, nullptr, 81);
  stream.insert(stream.end(), frames.begin(), frames.end());
  stream.insert(stream.end(), frames.begin(), frames.begin() + 7);
  const Decoded d = decode(layout, stream);
  EXPECT_EQ(d.counters.bytes_fed, stream.size());
  EXPECT_EQ(d.counters.good_frames, 10U);
  EXPECT_EQ(d.buffered, 7U);
  EXPECT_EQ(d.counters.bytes_fed,
            d.counters.good_frames * layout.length + d.counters.bytes_skipped + d.buffered);
  EXPECT_EQ(d.counters.bytes_skipped, 4U);
}

TEST(FrameDecoderTest, PartialCandidateIsHeldOnlyWhileItCanStillBeAFrame) {
  FrameDecoder decoder(kvh_dsp1760_layout());
  auto ignore = [](const GyroSample&) {};
  const Bytes start = {0x00, 0xFE, 0x81};  // could be the start of FE 81 FF 55
  decoder.feed(start, ignore);
  EXPECT_EQ(decoder.buffered_bytes(), 2U);
  const Bytes next = {0xFF, 0x00};  // FE 81 FF 00: contradicts the header, dropped at once
  decoder.feed(next, ignore);
  EXPECT_EQ(decoder.buffered_bytes(), 0U);
  EXPECT_EQ(decoder.counters().bytes_skipped, 5U);
  EXPECT_EQ(decoder.counters().false_syncs, 0U);  // never had the whole sync
}

TEST(FrameDecoderTest, ResetForgetsStreamStateAndCounters) {
  const FrameLayout layout = stim300_rate_layout();
  const Bytes frames = encode_frames(layout, 3, 0, nullptr, 91);
  FrameDecoder decoder(layout);
  std::vector<GyroSample> got;
  auto sink = [&](const GyroSample& s) { got.push_back(s); };
  decoder.feed(std::span<const std::uint8_t>(frames.data(), 25), sink);  // 1 frame + 7 bytes
  EXPECT_EQ(decoder.buffered_bytes(), 7U);
  decoder.reset();
  EXPECT_EQ(decoder.buffered_bytes(), 0U);
  EXPECT_EQ(decoder.counters(), FrameDecoderCounters{});
  // Frame 2 alone after the reset: no gap is counted against frame 0 seen before.
  decoder.feed(std::span<const std::uint8_t>(frames.data() + 36, 18), sink);
  ASSERT_EQ(got.size(), 2U);
  EXPECT_EQ(got[1].counter, 2U);
  EXPECT_EQ(decoder.counters().good_frames, 1U);
  EXPECT_EQ(decoder.counters().lost_frames, 0U);
  EXPECT_EQ(decoder.counters().bytes_skipped, 0U);
}

TEST(FrameDecoderTest, DecodersAreIndependentInstances) {
  const FrameLayout layout = stim300_rate_layout();
  const Bytes frames = encode_frames(layout, 2, 0, nullptr, 92);
  FrameDecoder a(layout);
  FrameDecoder b(layout);
  int count_a = 0;
  a.feed(std::span<const std::uint8_t>(frames.data(), 10), [&](const GyroSample&) { ++count_a; });
  int count_b = 0;
  b.feed(frames, [&](const GyroSample&) { ++count_b; });
  EXPECT_EQ(count_a, 0);
  EXPECT_EQ(count_b, 2);
  EXPECT_EQ(a.buffered_bytes(), 10U);
  EXPECT_EQ(b.buffered_bytes(), 0U);
}

}  // namespace
}  // namespace gyrogate::protocol
