// The detector names the preset whose frames the configured decoder skips, from bytes written
// by the tests' own STIM300 encoder (tests/support/stim300_datasheet_encoder.hpp).
#include "protocol/frame_preset_detector.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "protocol/frame_decoder.hpp"
#include "protocol/frame_encoder.hpp"
#include "protocol/frame_presets.hpp"
#include "tests/support/stim300_datasheet_encoder.hpp"

namespace gyrogate::protocol {
namespace {

std::vector<std::uint8_t> stim_stream(std::uint8_t id, std::size_t frames, bool cr_lf = true) {
  const testing::Stim300DatasheetEncoder encoder(id, cr_lf);
  std::vector<std::uint8_t> bytes;
  for (std::size_t k = 0; k < frames; ++k) {
    testing::Stim300DatasheetSample s;
    s.rate_dps = {0.01 * static_cast<double>(k), -2.0, 3.5};
    s.gyro_temp_degC = {30.0, 30.5, 31.0};
    s.counter = static_cast<std::uint8_t>(k);
    s.latency_us = 400;
    encoder.append(s, bytes);
  }
  return bytes;
}

// The configured decoder skips what the detector is fed: the same bytes, in reads of 64.
std::string_view detect(const FrameLayout& configured, const std::vector<std::uint8_t>& bytes,
                        std::uint64_t* bytes_until = nullptr) {
  FrameDecoder decoder(configured);
  FramePresetDetector detector(configured);
  for (std::size_t at = 0; at < bytes.size(); at += 64) {
    const auto chunk = std::span(bytes).subspan(at, std::min<std::size_t>(64, bytes.size() - at));
    std::size_t samples = 0;
    decoder.feed(chunk, [&](const GyroSample&) { ++samples; });
    if (samples == 0) {
      detector.feed(chunk);
    } else {
      detector.reset();
    }
    if (!detector.recognised().empty()) {
      if (bytes_until != nullptr) *bytes_until = at + chunk.size();
      break;
    }
  }
  return detector.recognised();
}

TEST(FramePresetDetector, Stim300Datagram0x93ReadAs0x90IsNamed) {
  const auto bytes = stim_stream(0x93, 2000);  // 1 s at 2 kHz
  std::uint64_t until = 0;
  EXPECT_EQ(detect(stim300_rate_layout(), bytes, &until), "stim300_rate_acc_incl");
  // Within the first handful of frames (40 bytes each with CR LF), far inside one second.
  EXPECT_LE(until, 8U * 40U);
  EXPECT_EQ(frame_preset_title("stim300_rate_acc_incl"),
            "STIM300 datagram 0x93 (rates, accelerations, inclinations)");
}

TEST(FramePresetDetector, EveryStim300DatagramIsNamedUnderAnyOther) {
  const std::vector<std::pair<std::uint8_t, std::string_view>> family = {
      {0x90, "stim300_rate"},           {0x91, "stim300_rate_acc"},
      {0x92, "stim300_rate_incl"},      {0x93, "stim300_rate_acc_incl"},
      {0x94, "stim300_rate_temp"},      {0xA5, "stim300_rate_acc_temp"},
      {0xA6, "stim300_rate_incl_temp"}, {0xA7, "stim300_rate_acc_incl_temp"},
  };
  for (const auto& [id, sent] : family) {
    for (const auto& [unused, configured] : family) {
      if (configured == sent) continue;
      EXPECT_EQ(detect(*find_frame_preset(configured), stim_stream(id, 50)), sent)
          << "sent " << sent << ", configured " << configured;
    }
  }
}

TEST(FramePresetDetector, TheConfiguredPresetIsNoCandidate) {
  FramePresetDetector detector(stim300_rate_layout());
  detector.feed(stim_stream(0x90, 50));
  EXPECT_EQ(detector.recognised(), "");
  // A custom layout equal to a preset (another name) does not have it for a candidate either.
  FrameLayout custom = *find_frame_preset("stim300_rate_acc_incl");
  custom.name = "custom";
  FramePresetDetector same(custom);
  same.feed(stim_stream(0x93, 50));
  EXPECT_EQ(same.recognised(), "");
}

TEST(FramePresetDetector, NoiseAndTooFewFramesNameNothing) {
  std::vector<std::uint8_t> noise;
  std::uint32_t x = 12345;
  for (int i = 0; i < 200000; ++i) {
    x = x * 1103515245U + 12345U;
    noise.push_back(static_cast<std::uint8_t>(x >> 16));
  }
  FramePresetDetector detector(stim300_rate_layout());
  detector.feed(noise);
  EXPECT_EQ(detector.recognised(), "");
  EXPECT_EQ(detector.bytes_fed(), noise.size());
  detector.feed(stim_stream(0x93, FramePresetDetector::kFramesToRecognise - 1));
  EXPECT_EQ(detector.recognised(), "");
  detector.feed(stim_stream(0x93, 1));
  EXPECT_EQ(detector.recognised(), "stim300_rate_acc_incl");
  detector.reset();
  EXPECT_EQ(detector.recognised(), "");
  EXPECT_EQ(detector.bytes_fed(), 0U);
}

TEST(FramePresetDetector, Epson32BitBurstsReadAs16BitAreNamed) {
  const FrameEncoder encoder(epson_g370pdf1_burst32_layout());
  std::vector<std::uint8_t> bytes;
  for (std::uint32_t k = 0; k < 10; ++k) {
    GyroSample s;
    s.rate_x_dps = 1.5;
    s.temp_degC = 30.0;
    s.counter = k;
    (void)encoder.append(s, bytes);
  }
  EXPECT_EQ(detect(epson_g370pdf1_burst_layout(), bytes), "epson_g370pdf1_burst32");
}

}  // namespace
}  // namespace gyrogate::protocol
