// Each preset decodes a frame written here byte by byte from the public description, with its
// checksum computed by an independent bit-by-bit reference (and cross-checked against a value
// computed outside this code base).
#include "protocol/frame_presets.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "protocol/frame_decoder.hpp"
#include "tests/support/stim300_datasheet_encoder.hpp"

namespace gyrogate::protocol {
namespace {

// CRC-32/MPEG-2, bit by bit: poly 0x04C11DB7, init 0xFFFFFFFF, MSB first, no final XOR.
std::uint32_t reference_crc32_mpeg2(const std::vector<std::uint8_t>& data) {
  std::uint32_t crc = 0xFFFFFFFFU;
  for (const std::uint8_t b : data) {
    crc ^= static_cast<std::uint32_t>(b) << 24;
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x80000000U) ? (crc << 1) ^ 0x04C11DB7U : crc << 1;
    }
  }
  return crc;
}

void append_be32(std::vector<std::uint8_t>& v, std::uint32_t x) {
  for (int shift = 24; shift >= 0; shift -= 8) v.push_back(static_cast<std::uint8_t>(x >> shift));
}

std::vector<GyroSample> decode_all(const FrameLayout& layout,
                                   const std::vector<std::uint8_t>& bytes,
                                   FrameDecoderCounters* counters = nullptr) {
  FrameDecoder decoder(layout);
  std::vector<GyroSample> samples;
  decoder.feed(bytes, [&](const GyroSample& s) { samples.push_back(s); });
  if (counters != nullptr) *counters = decoder.counters();
  return samples;
}

// STIM300 datagram 0x90 (rates only), 18 bytes.
std::vector<std::uint8_t> stim300_frame() {
  std::vector<std::uint8_t> f = {
      0x90,              // identifier: rate-only datagram
      0x00, 0x40, 0x00,  // X = +16384 LSB = +1 deg/s
      0xFF, 0xC0, 0x00,  // Y = -16384 LSB = -1 deg/s
      0x7F, 0xFF, 0xFF,  // Z = +8388607 LSB = +511.99993896484375 deg/s (positive full scale)
      0x00,              // gyro status: OK
      0x2A,              // counter 42
      0x01, 0xF4,        // latency 500 us
  };
  std::vector<std::uint8_t> crc_input = f;
  crc_input.push_back(0x00);  // two dummy bytes: 16 bytes, a multiple of 4
  crc_input.push_back(0x00);
  const std::uint32_t crc = reference_crc32_mpeg2(crc_input);
  EXPECT_EQ(crc, 0x71C71C9EU);  // computed independently (Python, bit by bit)
  append_be32(f, crc);
  EXPECT_EQ(f.size(), 18U);
  return f;
}

TEST(FramePresetsTest, Stim300RateDatagramDecodes) {
  FrameDecoderCounters c;
  const auto samples = decode_all(stim300_rate_layout(), stim300_frame(), &c);
  ASSERT_EQ(samples.size(), 1U);
  const GyroSample& s = samples[0];
  EXPECT_EQ(s.rate_x_dps, 1.0);
  EXPECT_EQ(s.rate_y_dps, -1.0);
  EXPECT_EQ(s.rate_z_dps, 8388607.0 / 16384.0);
  EXPECT_TRUE(s.has_rate_y);
  EXPECT_TRUE(s.has_rate_z);
  EXPECT_EQ(s.status, 0U);
  EXPECT_TRUE(s.has_status);
  EXPECT_EQ(s.counter, 42U);
  EXPECT_TRUE(s.has_counter);
  EXPECT_EQ(s.latency_us, 500U);
  EXPECT_TRUE(s.has_latency);
  EXPECT_FALSE(s.has_temp);
  EXPECT_EQ(c.good_frames, 1U);
  EXPECT_EQ(c.bytes_skipped, 0U);
}

TEST(FramePresetsTest, Stim300CrcIsOverTheDatagramPlusTwoZeroBytes) {
  // The same frame with the CRC computed without the dummy bytes is refused.
  std::vector<std::uint8_t> f = stim300_frame();
  f.resize(14);
  const std::uint32_t unpadded = reference_crc32_mpeg2(f);
  EXPECT_EQ(unpadded, 0x3140A7AAU);
  append_be32(f, unpadded);
  FrameDecoderCounters c;
  EXPECT_TRUE(decode_all(stim300_rate_layout(), f, &c).empty());
  EXPECT_EQ(c.good_frames, 0U);
  EXPECT_EQ(c.false_syncs, 1U);  // no frame was expected yet: the candidate is a false sync
}

TEST(FramePresetsTest, Stim300NegativeFullScaleAndOptionalCrLf) {
  std::vector<std::uint8_t> f = {0x90, 0x80, 0x00, 0x00,  // X = -8388608 LSB = -512 deg/s
                                 0x00, 0x00, 0x01,        // Y = +1 LSB
                                 0x00, 0x00, 0x00,        // Z = 0
                                 0x01,                    // status: a bit set
                                 0xFF, 0x00, 0x00};       // counter 255, latency 0
  std::vector<std::uint8_t> crc_input = f;
  crc_input.insert(crc_input.end(), {0x00, 0x00});
  append_be32(f, reference_crc32_mpeg2(crc_input));
  // Twice, each followed by CR LF, as a STIM300 configured with line ends sends it.
  std::vector<std::uint8_t> stream = f;
  stream.insert(stream.end(), {0x0D, 0x0A});
  stream.insert(stream.end(), f.begin(), f.end());
  stream.insert(stream.end(), {0x0D, 0x0A});
  FrameDecoderCounters c;
  const auto samples = decode_all(stim300_rate_layout(), stream, &c);
  ASSERT_EQ(samples.size(), 2U);
  EXPECT_EQ(samples[0].rate_x_dps, -512.0);
  EXPECT_EQ(samples[0].rate_y_dps, 1.0 / 16384.0);
  EXPECT_EQ(samples[0].rate_z_dps, 0.0);
  EXPECT_EQ(samples[0].status, 1U);
  EXPECT_EQ(samples[0].counter, 255U);
  EXPECT_EQ(c.good_frames, 2U);
  EXPECT_EQ(c.bytes_skipped, 0U);  // CR LF is an accepted suffix, not garbage
  EXPECT_EQ(c.lost_frames, 255U);  // 255 -> 255 again: a repeated counter reads as a full wrap
}

// KVH DSP-1760 normal-mode message, 36 bytes.
TEST(FramePresetsTest, KvhDsp1760MessageDecodes) {
  std::vector<std::uint8_t> f = {
      0xFE, 0x81, 0xFF, 0x55,  // header
      0x3F, 0xC0, 0x00, 0x00,  // X = 1.5f deg/s
      0xC0, 0x10, 0x00, 0x00,  // Y = -2.25f deg/s
      0x42, 0xC8, 0x00, 0x00,  // Z = 100.0f deg/s
      0x00, 0x00, 0x00, 0x00,  // 16-27 reserved
      0x00, 0x00, 0x00, 0x00,  //
      0x00, 0x00, 0x00, 0x00,  //
      0x07,                    // 28 status: X, Y, Z valid
      0x7F,                    // 29 sequence 127
      0xFF, 0xF6,              // 30-31 temperature -10 degC
  };
  ASSERT_EQ(f.size(), 32U);
  const std::uint32_t crc = reference_crc32_mpeg2(f);
  EXPECT_EQ(crc, 0xCCEE5AD1U);  // computed independently (Python, bit by bit)
  append_be32(f, crc);
  FrameDecoderCounters c;
  const auto samples = decode_all(kvh_dsp1760_layout(), f, &c);
  ASSERT_EQ(samples.size(), 1U);
  const GyroSample& s = samples[0];
  EXPECT_EQ(s.rate_x_dps, 1.5);
  EXPECT_EQ(s.rate_y_dps, -2.25);
  EXPECT_EQ(s.rate_z_dps, 100.0);
  EXPECT_EQ(s.status, 0x07U);
  EXPECT_EQ(s.counter, 127U);
  EXPECT_EQ(s.temp_degC, -10.0);
  EXPECT_TRUE(s.has_temp);
  EXPECT_FALSE(s.has_latency);
  EXPECT_EQ(c.good_frames, 1U);
}

TEST(FramePresetsTest, KvhSequenceWrapsAt128) {
  // Sequence 127 then 0: no frame lost (wrap at 128); 0 then 2: one lost (1).
  auto frame = [](std::uint8_t seq) {
    std::vector<std::uint8_t> f = {0xFE, 0x81, 0xFF, 0x55, 0x3F, 0x80, 0x00, 0x00};  // X = 1
    f.resize(28, 0x00);
    f.insert(f.end(), {0x07, seq, 0x00, 0x19});  // temperature 25 degC
    append_be32(f, reference_crc32_mpeg2(f));
    return f;
  };
  std::vector<std::uint8_t> stream;
  for (const std::uint8_t seq : {127, 0, 2}) {
    const auto f = frame(seq);
    stream.insert(stream.end(), f.begin(), f.end());
  }
  FrameDecoderCounters c;
  const auto samples = decode_all(kvh_dsp1760_layout(), stream, &c);
  ASSERT_EQ(samples.size(), 3U);
  EXPECT_EQ(samples[2].counter, 2U);
  EXPECT_EQ(samples[1].temp_degC, 25.0);
  EXPECT_EQ(c.lost_frames, 1U);
}

// Epson M-G370PDF1 UART burst, 16-bit outputs, 22 bytes.
TEST(FramePresetsTest, EpsonG370BurstDecodes) {
  std::vector<std::uint8_t> f = {
      0x80,        // header
      0x7E, 0x00,  // ND flags: new data for temperature, gyro and accel
      0x0A, 0x4A,  // temperature raw 2634 = 25 degC
      0x00, 0x42,  // gyro X +66 LSB
      0xFF, 0xBE,  // gyro Y -66 LSB
      0x01, 0x00,  // gyro Z +256 LSB
      0x09, 0xC4,  // accel X +2500 LSB (1000 mG)
      0x00, 0x00,  // accel Y
      0xF6, 0x3C,  // accel Z -2500 LSB
      0x12, 0x34,  // COUNT 0x1234
  };
  // Checksum: 16-bit sum of the big-endian words after the header.
  std::uint32_t sum = 0;
  for (std::size_t i = 1; i + 1 < f.size(); i += 2) sum += (f[i] << 8) | f[i + 1];
  sum &= 0xFFFF;
  EXPECT_EQ(sum, 0x9B7EU);  // computed independently (Python)
  f.push_back(static_cast<std::uint8_t>(sum >> 8));
  f.push_back(static_cast<std::uint8_t>(sum));
  f.push_back(0x0D);  // delimiter
  ASSERT_EQ(f.size(), 22U);

  FrameDecoderCounters c;
  const auto samples = decode_all(epson_g370pdf1_burst_layout(), f, &c);
  ASSERT_EQ(samples.size(), 1U);
  const GyroSample& s = samples[0];
  EXPECT_DOUBLE_EQ(s.rate_x_dps, 66 * 0.0151515);
  EXPECT_DOUBLE_EQ(s.rate_y_dps, -66 * 0.0151515);
  EXPECT_DOUBLE_EQ(s.rate_z_dps, 256 * 0.0151515);
  EXPECT_NEAR(s.temp_degC, 25.0, 1e-12);
  EXPECT_EQ(s.status, 0x7E00U);
  EXPECT_EQ(s.counter, 0x1234U);
  EXPECT_FALSE(s.has_latency);
  EXPECT_EQ(c.good_frames, 1U);
  // Accelerations in g: +-2500 LSB of 0.4 mg.
  ASSERT_TRUE(s.has_acc);
  EXPECT_NEAR(s.acc_x_g, 1.0, 1e-12);
  EXPECT_EQ(s.acc_y_g, 0.0);
  EXPECT_NEAR(s.acc_z_g, -1.0, 1e-12);

  // The datasheet formula at another temperature: raw 0 -> (0 - 2634) * -0.0037918 + 25.
  std::vector<std::uint8_t> g = f;
  g[3] = 0x00;
  g[4] = 0x00;
  const std::uint32_t g_sum = (sum + 0x10000U - 0x0A4AU) & 0xFFFFU;
  g[19] = static_cast<std::uint8_t>(g_sum >> 8);
  g[20] = static_cast<std::uint8_t>(g_sum);
  const auto g_samples = decode_all(epson_g370pdf1_burst_layout(), g);
  ASSERT_EQ(g_samples.size(), 1U);
  EXPECT_NEAR(g_samples[0].temp_degC, (0 - 2634) * -0.0037918 + 25, 1e-12);
}

TEST(FramePresetsTest, EpsonBurstWithoutDelimiterIsRefused) {
  std::vector<std::uint8_t> f = {0x80, 0x7E, 0x00, 0x0A, 0x4A, 0x00, 0x42, 0xFF, 0xBE, 0x01, 0x00,
                                 0x09, 0xC4, 0x00, 0x00, 0xF6, 0x3C, 0x12, 0x34, 0x9B, 0x7E, 0x0A};
  FrameDecoderCounters c;
  EXPECT_TRUE(decode_all(epson_g370pdf1_burst_layout(), f, &c).empty());
  f.back() = 0x0D;
  EXPECT_EQ(decode_all(epson_g370pdf1_burst_layout(), f, &c).size(), 1U);
}

TEST(FramePresetsTest, PresetFactsAsPublished) {
  const FrameLayout stim = stim300_rate_layout();
  EXPECT_EQ(stim.length, 18U);
  EXPECT_EQ(stim.sync, (std::vector<std::uint8_t>{0x90}));
  EXPECT_EQ(stim.checksum.kind, ChecksumKind::kCrc32Mpeg2);
  EXPECT_EQ(stim.checksum.end, 14U);
  EXPECT_EQ(stim.checksum.pad_to_multiple, 4U);
  EXPECT_EQ(stim.field_for(FrameFieldRole::kCounter)->counter_modulus, 256U);
  EXPECT_EQ(stim.field_for(FrameFieldRole::kRateX)->scale, 1.0 / 16384.0);

  const FrameLayout kvh = kvh_dsp1760_layout();
  EXPECT_EQ(kvh.length, 36U);
  EXPECT_EQ(kvh.sync, (std::vector<std::uint8_t>{0xFE, 0x81, 0xFF, 0x55}));
  EXPECT_EQ(kvh.checksum.position, 32U);
  EXPECT_EQ(kvh.field_for(FrameFieldRole::kCounter)->offset, 29U);
  EXPECT_EQ(kvh.field_for(FrameFieldRole::kCounter)->counter_modulus, 128U);

  const FrameLayout epson = epson_g370pdf1_burst_layout();
  EXPECT_EQ(epson.length, 22U);
  EXPECT_EQ(epson.sync, (std::vector<std::uint8_t>{0x80}));
  EXPECT_EQ(epson.trailer, (std::vector<std::uint8_t>{0x0D}));
  EXPECT_EQ(epson.checksum.kind, ChecksumKind::kSum16BeWords);
  EXPECT_EQ(epson.field_for(FrameFieldRole::kRateX)->scale, 0.0151515);
}

TEST(FramePresetsTest, EveryPresetIsFoundByNameAndValid) {
  ASSERT_EQ(frame_preset_names().size(), 11U);
  for (const std::string_view name : frame_preset_names()) {
    std::string error;
    const auto layout = find_frame_preset(name, &error);
    ASSERT_TRUE(layout.has_value()) << name;
    EXPECT_EQ(layout->name, name);
    const auto invalid = layout->validate();
    EXPECT_FALSE(invalid.has_value()) << name << ": " << *invalid;
    EXPECT_TRUE(error.empty());
  }
}

TEST(FramePresetsTest, UnknownPresetErrorListsTheKnownNames) {
  std::string error;
  EXPECT_FALSE(find_frame_preset("stim318", &error).has_value());
  EXPECT_EQ(error,
            "unknown frame preset 'stim318'; known presets: stim300_rate, stim300_rate_acc, "
            "stim300_rate_incl, stim300_rate_acc_incl, stim300_rate_temp, stim300_rate_acc_temp, "
            "stim300_rate_incl_temp, stim300_rate_acc_incl_temp, kvh_dsp1760, "
            "epson_g370pdf1_burst, epson_g370pdf1_burst32");
  EXPECT_FALSE(find_frame_preset("").has_value());  // error pointer optional
}

// Each preset's "all OK" status rule, on the values its device sends.

TEST(FramePresetStatusRule, TellsOkFromProblemPerDevice) {
  const auto rule = [](const FrameLayout& layout) {
    const FrameField* f = layout.field_for(FrameFieldRole::kStatus);
    EXPECT_NE(f, nullptr) << layout.name;
    return f ? *f : FrameField{};
  };
  const FrameField stim = rule(stim300_rate_layout());
  EXPECT_TRUE(stim.status_ok(0x00));
  EXPECT_FALSE(stim.status_ok(0x01));
  EXPECT_FALSE(stim.status_ok(0x80));
  const FrameField kvh = rule(kvh_dsp1760_layout());
  EXPECT_TRUE(kvh.status_ok(0x07));   // X, Y, Z valid
  EXPECT_TRUE(kvh.status_ok(0x03));   // X, Y valid (Z not checked: two-axis units fit too)
  EXPECT_FALSE(kvh.status_ok(0x05));  // Y invalid
  EXPECT_FALSE(kvh.status_ok(0x00));
  const FrameField epson = rule(epson_g370pdf1_burst_layout());
  EXPECT_TRUE(epson.status_ok(0x7E00));   // new-data flags, no error
  EXPECT_FALSE(epson.status_ok(0x7E01));  // EA: error all
}

TEST(FramePresetStatusRule, ValueOutsideMaskIsRefused) {
  FrameLayout l = stim300_rate_layout();
  for (FrameField& f : l.fields) {
    if (f.role == FrameFieldRole::kStatus) {
      f.status_ok_mask = 0x0F;
      f.status_ok_value = 0x10;
    }
  }
  const auto error = l.validate();
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->find("status_ok_value 16 has bits outside status_ok_mask 15"), std::string::npos)
      << *error;
}

// ---- The STIM300 family -------------------------------------------------------------------

struct Stim300Case {
  const char* preset;
  std::uint8_t id;
  std::size_t length;
  std::size_t status_fields;
  std::size_t counter_at;
  std::size_t crc_at;
  std::size_t dummy_bytes;
};

// The datasheet's figures, written out here (not derived from protocol/stim300_datagram.hpp).
constexpr std::array<Stim300Case, 8> kStim300Cases = {{
    {"stim300_rate", 0x90, 18, 1, 11, 14, 2},
    {"stim300_rate_acc", 0x91, 28, 2, 21, 24, 0},
    {"stim300_rate_incl", 0x92, 28, 2, 21, 24, 0},
    {"stim300_rate_acc_incl", 0x93, 38, 3, 31, 34, 2},
    {"stim300_rate_temp", 0x94, 25, 2, 18, 21, 3},
    {"stim300_rate_acc_temp", 0xA5, 42, 4, 35, 38, 2},
    {"stim300_rate_incl_temp", 0xA6, 42, 4, 35, 38, 2},
    {"stim300_rate_acc_incl_temp", 0xA7, 59, 6, 52, 55, 1},
}};

testing::Stim300DatasheetSample stim_sample(std::uint8_t counter) {
  testing::Stim300DatasheetSample s;
  s.rate_dps = {1.0, -1.0, 100.25};
  s.acc_g = {0.5, -0.25, 1.0};
  s.incl_g = {-0.125, 0.0625, 0.99};
  s.gyro_temp_degC = {35.5, 36.0, 36.75};
  s.acc_temp_degC = {20.0, 21.0, 22.0};
  s.incl_temp_degC = {-5.0, -6.0, -7.0};
  s.counter = counter;
  s.latency_us = 506;
  return s;
}

TEST(Stim300Family, EveryDatagramHasTheDatasheetLayout) {
  for (const Stim300Case& c : kStim300Cases) {
    const auto layout = find_frame_preset(c.preset);
    ASSERT_TRUE(layout.has_value()) << c.preset;
    EXPECT_EQ(layout->sync, (std::vector<std::uint8_t>{c.id})) << c.preset;
    EXPECT_EQ(layout->length, c.length) << c.preset;
    EXPECT_EQ(layout->fields_for(FrameFieldRole::kStatus).size(), c.status_fields) << c.preset;
    EXPECT_EQ(layout->field_for(FrameFieldRole::kCounter)->offset, c.counter_at) << c.preset;
    EXPECT_EQ(layout->field_for(FrameFieldRole::kLatency)->offset, c.counter_at + 1) << c.preset;
    EXPECT_EQ(layout->checksum.position, c.crc_at) << c.preset;
    EXPECT_EQ(layout->checksum.end, c.crc_at) << c.preset;
    EXPECT_EQ((c.crc_at + c.dummy_bytes) % 4, 0U) << c.preset;
    EXPECT_EQ(layout->optional_suffix, (std::vector<std::uint8_t>{0x0D, 0x0A})) << c.preset;
  }
  EXPECT_TRUE(stim300_layout(stim300::DatagramId::kRate) == stim300_rate_layout());
}

// Each datagram written by the tests' own encoder decodes to the values put in, with and without
// CR LF; the temperature is the mean of the three gyro temperatures.
TEST(Stim300Family, DatasheetDatagramsDecode) {
  for (const Stim300Case& c : kStim300Cases) {
    for (const bool cr_lf : {false, true}) {
      const testing::Stim300DatasheetEncoder encoder(c.id, cr_lf);
      std::vector<std::uint8_t> bytes;
      for (std::uint8_t k = 0; k < 5; ++k) encoder.append(stim_sample(k), bytes);
      ASSERT_EQ(bytes.size(), 5 * (c.length + (cr_lf ? 2 : 0))) << c.preset;
      FrameDecoderCounters counters;
      const auto samples = decode_all(*find_frame_preset(c.preset), bytes, &counters);
      ASSERT_EQ(samples.size(), 5U) << c.preset;
      EXPECT_EQ(counters.bytes_skipped, 0U) << c.preset;
      const GyroSample& s = samples[3];
      EXPECT_EQ(s.rate_x_dps, 1.0);
      EXPECT_EQ(s.rate_y_dps, -1.0);
      EXPECT_EQ(s.rate_z_dps, 100.25);
      EXPECT_EQ(s.counter, 3U);
      EXPECT_EQ(s.latency_us, 506U);
      EXPECT_TRUE(s.status_ok);
      const bool temp = c.id == 0x94 || c.id >= 0xA5;
      EXPECT_EQ(s.has_temp, temp) << c.preset;
      if (temp) {
        EXPECT_DOUBLE_EQ(s.temp_degC, (35.5 + 36.0 + 36.75) / 3.0) << c.preset;
      }
      // The accelerometer block feeds the sample's accelerations (in g) where the datagram has
      // it (0x91, 0x93, 0xA5, 0xA7).
      const bool acc = c.id == 0x91 || c.id == 0x93 || c.id == 0xA5 || c.id == 0xA7;
      EXPECT_EQ(s.has_acc, acc) << c.preset;
      if (acc) {
        EXPECT_EQ(s.acc_x_g, 0.5) << c.preset;
        EXPECT_EQ(s.acc_y_g, -0.25) << c.preset;
        EXPECT_EQ(s.acc_z_g, 1.0) << c.preset;
      }
    }
  }
}

// A fault in any block's status byte (not only the gyro's) makes the frame's status fail, and
// `status` is that byte.
TEST(Stim300Family, EveryStatusByteCounts) {
  const testing::Stim300DatasheetEncoder encoder(0xA7);
  for (std::size_t block = 0; block < 6; ++block) {
    auto sample = stim_sample(1);
    sample.status[block] = 0x20;
    std::vector<std::uint8_t> bytes;
    encoder.append(sample, bytes);
    const auto samples = decode_all(*find_frame_preset("stim300_rate_acc_incl_temp"), bytes);
    ASSERT_EQ(samples.size(), 1U);
    EXPECT_FALSE(samples[0].status_ok) << block;
    EXPECT_EQ(samples[0].status, 0x20) << block;
  }
}

// A user layout may feed the model one temperature only: role temperature on that field alone.
TEST(Stim300Family, OneTemperatureAloneMayFeedTheModel) {
  FrameLayout l = *find_frame_preset("stim300_rate_acc_incl_temp");
  for (FrameField& f : l.fields) {
    if (f.name == "gyro_temp_x" || f.name == "gyro_temp_z") f.role = FrameFieldRole::kOther;
  }
  ASSERT_FALSE(l.validate().has_value());
  std::vector<std::uint8_t> bytes;
  testing::Stim300DatasheetEncoder(0xA7).append(stim_sample(0), bytes);
  const auto samples = decode_all(l, bytes);
  ASSERT_EQ(samples.size(), 1U);
  EXPECT_EQ(samples[0].temp_degC, 36.0);  // gyro_temp_y, exactly
}

// Epson 32-bit burst: the 16-bit scales divided by 65536.
TEST(FramePresetsTest, EpsonBurst32Decodes) {
  std::vector<std::uint8_t> f = {0x80, 0x7E, 0x00};  // header, ND flags 0x7E00 (EA clear)
  const auto be32 = [&f](std::int32_t v) { append_be32(f, static_cast<std::uint32_t>(v)); };
  be32(2634 * 65536);  // temperature raw: 25 degC
  be32(66 * 65536);    // gyro X: 66 LSB of the 16-bit scale = 1.0 deg/s (66 * 0.0151515)
  be32(-65536);        // gyro Y: -0.0151515 deg/s
  be32(32768);         // gyro Z: half a 16-bit LSB
  be32(0);
  be32(0);
  be32(0);
  f.push_back(0x12);  // COUNT 0x1234
  f.push_back(0x34);
  std::uint32_t sum = 0;
  for (std::size_t i = 1; i + 1 < f.size(); i += 2) sum += (f[i] << 8) | f[i + 1];
  f.push_back(static_cast<std::uint8_t>(sum >> 8));
  f.push_back(static_cast<std::uint8_t>(sum));
  f.push_back(0x0D);
  ASSERT_EQ(f.size(), 36U);
  const auto samples = decode_all(epson_g370pdf1_burst32_layout(), f);
  ASSERT_EQ(samples.size(), 1U);
  EXPECT_NEAR(samples[0].rate_x_dps, 66 * 0.0151515, 1e-12);
  EXPECT_NEAR(samples[0].rate_y_dps, -0.0151515, 1e-12);
  EXPECT_NEAR(samples[0].rate_z_dps, 0.0151515 / 2, 1e-12);
  EXPECT_NEAR(samples[0].temp_degC, 25.0, 1e-9);
  EXPECT_EQ(samples[0].counter, 0x1234U);
  EXPECT_TRUE(samples[0].status_ok);
}

}  // namespace
}  // namespace gyrogate::protocol
