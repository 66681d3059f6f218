// The data path byte for byte, without devices: frames in, CAN frames out.
#include "gateway/data_path.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <vector>

#include "model/gyro_compensator.hpp"
#include "model/model_file.hpp"
#include "protocol/frame_encoder.hpp"
#include "protocol/frame_presets.hpp"
#include "tests/gateway/test_model.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/support/stim300_datasheet_encoder.hpp"

namespace gyrogate::gateway {
namespace {

using config::CanTxMode;
using protocol::CanFrameBytes;
using protocol::GyroSample;

struct Collect final : DataPathOutput {
  std::vector<CanFrameBytes> frames;
  std::vector<CompensatedSample> samples;
  void send_frame(const CanFrameBytes& f) override { frames.push_back(f); }
  void on_sample(const CompensatedSample& s) override { samples.push_back(s); }
};

GyroSample sample(int i) {
  GyroSample s;
  s.rate_x_dps = -30.0 + 0.37 * i;
  s.rate_y_dps = 20.0 - 0.21 * i;
  s.rate_z_dps = 1.0;
  s.counter = static_cast<std::uint32_t>(i);
  s.status = 0;
  return s;
}

std::vector<std::uint8_t> frames_of(const protocol::FrameLayout& layout, int first, int n,
                                    std::vector<GyroSample>* sent = nullptr) {
  const protocol::FrameEncoder encoder(layout);
  std::vector<std::uint8_t> bytes;
  for (int i = first; i < first + n; ++i) {
    GyroSample s = sample(i);
    (void)encoder.append(s, bytes);
    if (sent) sent->push_back(s);
  }
  return bytes;
}

// The STIM300 datagram read as a two-axis gyro (its rate_z field left out): the tests of the
// two-axis path, which behaves as before z existed. The bytes are the STIM300's.
protocol::FrameLayout two_axis_layout() {
  protocol::FrameLayout layout = protocol::stim300_rate_layout();
  std::erase_if(layout.fields, [](const protocol::FrameField& f) {
    return f.role == protocol::FrameFieldRole::kRateZ;
  });
  return layout;
}

DataPathOptions options(CanTxMode mode, std::uint32_t n = 4) {
  DataPathOptions o;
  o.frame = two_axis_layout();
  o.can = protocol::default_can_layout();
  o.mode = mode;
  o.decimation = n;
  return o;
}

DataPath make_path(const DataPathOptions& o, const std::shared_ptr<model::AxisModelFile>& file) {
  auto p = DataPath::create(o);
  EXPECT_TRUE(p.ok());
  DataPath path = std::move(p).value();
  if (file) {
    AxisCompensators c;
    for (std::size_t a = 0; a < file->axes.size(); ++a) {
      c[a] =
          model::AxisCompensator(std::shared_ptr<const model::ElmModel>(file, &*file->axes[a].elm));
    }
    path.set_models(PathModels{c, {}}, true);
  }
  return path;
}

// What the rate frames must carry: the decoded raw rates through fresh compensators (z: the
// raw rate when the file has no z).
struct Expected {
  std::vector<double> x, y, z;
};
Expected expected_outputs(const std::shared_ptr<model::AxisModelFile>& file,
                          const std::vector<GyroSample>& decoded) {
  model::AxisCompensator cx(std::shared_ptr<const model::ElmModel>(file, &*file->axes[0].elm));
  model::AxisCompensator cy(std::shared_ptr<const model::ElmModel>(file, &*file->axes[1].elm));
  model::AxisCompensator cz;
  if (file->axes.size() > 2) {
    cz = model::AxisCompensator(std::shared_ptr<const model::ElmModel>(file, &*file->axes[2].elm));
  }
  Expected e;
  for (const GyroSample& s : decoded) {
    e.x.push_back(cx.correct(s.rate_x_dps));
    e.y.push_back(cy.correct(s.rate_y_dps));
    e.z.push_back(cz.correct(s.rate_z_dps));
  }
  return e;
}

class DataPathTest : public ::testing::Test {
 protected:
  std::shared_ptr<model::AxisModelFile> file_ =
      std::make_shared<model::AxisModelFile>(testing::test_model_file());
  protocol::CanLayout can_ = protocol::default_can_layout();
  static constexpr std::uint8_t kOn =
      protocol::kCanStatusModelLoaded | protocol::kCanStatusCompensationOn;
};

TEST_F(DataPathTest, EverySampleGivesOneExactFramePerSampleWithAContinuousCounter) {
  DataPath path = make_path(options(CanTxMode::kEverySample), file_);
  const auto bytes = frames_of(protocol::stim300_rate_layout(), 0, 300);
  Collect out;
  // Fed in awkward pieces: a frame split across calls must not matter.
  for (std::size_t i = 0; i < bytes.size(); i += 7) {
    path.on_bytes(std::span(bytes).subspan(i, std::min<std::size_t>(7, bytes.size() - i)), out);
  }
  ASSERT_EQ(out.frames.size(), 300U);
  ASSERT_EQ(out.samples.size(), 300U);
  std::vector<GyroSample> decoded;
  for (const auto& s : out.samples) decoded.push_back(s.raw);
  const Expected e = expected_outputs(file_, decoded);
  for (std::size_t i = 0; i < out.frames.size(); ++i) {
    const CanFrameBytes want =
        protocol::encode_rate_frame(can_, e.x[i], e.y[i], static_cast<std::uint8_t>(i), kOn);
    ASSERT_EQ(out.frames[i], want) << "frame " << i;
    // The model changes the rate by more than the frame's resolution: compensation is visible.
    EXPECT_GT(std::abs(e.x[i] - decoded[i].rate_x_dps), protocol::kCanRateFactorDpsPerLsb);
  }
  EXPECT_EQ(path.rate_frames_published(), 300U);
  EXPECT_EQ(path.decoder_counters().good_frames, 300U);
}

// CANopen NMT: while PDOs are disabled no rate frame goes out and the counter waits, so the
// frames after "start" continue it without a gap; the samples are still compensated.
TEST_F(DataPathTest, PdosDisabledPublishNothingAndTheCounterContinuesAfterwards) {
  DataPath path = make_path(options(CanTxMode::kEverySample), file_);
  Collect out;
  const auto first = frames_of(protocol::stim300_rate_layout(), 0, 10);
  path.on_bytes(first, out);
  path.set_pdo_enabled(false);
  const auto stopped = frames_of(protocol::stim300_rate_layout(), 10, 20);
  path.on_bytes(stopped, out);
  EXPECT_EQ(out.frames.size(), 10U);
  EXPECT_EQ(out.samples.size(), 30U);
  path.set_pdo_enabled(true);
  const auto again = frames_of(protocol::stim300_rate_layout(), 30, 5);
  path.on_bytes(again, out);
  ASSERT_EQ(out.frames.size(), 15U);
  for (std::size_t i = 0; i < out.frames.size(); ++i) {
    const auto r = protocol::decode_rate_frame(can_, out.frames[i]);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->counter, i) << "frame " << i;
  }
  EXPECT_EQ(path.rate_frames_published(), 15U);
}

// The inhibit time (TPDO sub 3): with an injected clock, a rate frame due sooner than the
// inhibit time after the previous one is not sent and does not advance the counter; the
// samples all count.
TEST_F(DataPathTest, InhibitTimeKeepsRateFramesApart) {
  DataPathOptions o = options(CanTxMode::kEverySample);
  o.inhibit_time_us = std::chrono::microseconds(1000);  // 10 x 100 us
  DataPath path = make_path(o, file_);
  Collect out;
  const auto t0 = std::chrono::steady_clock::time_point{} + std::chrono::seconds(100);
  // 20 samples 400 us apart (2.5 kHz): frames at 0, 1200 (the first >= 1000 after 0), 2400,
  // 3600, 4800, 6000, 7200 us.
  for (int i = 0; i < 20; ++i) {
    path.set_time(t0 + std::chrono::microseconds(400 * i));
    path.on_bytes(frames_of(protocol::stim300_rate_layout(), i, 1), out);
  }
  EXPECT_EQ(out.samples.size(), 20U);
  ASSERT_EQ(out.frames.size(), 7U);
  for (std::size_t k = 0; k < out.frames.size(); ++k) {
    const auto r = protocol::decode_rate_frame(can_, out.frames[k]);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->counter, k);
  }
  // Several samples of one read share its time: only the first of them goes out.
  path.set_time(t0 + std::chrono::seconds(1));
  path.on_bytes(frames_of(protocol::stim300_rate_layout(), 20, 5), out);
  EXPECT_EQ(out.frames.size(), 8U);
  // 0 turns it off: every sample again.
  DataPathOptions off = o;
  off.inhibit_time_us = std::chrono::microseconds(0);
  ASSERT_TRUE(path.reconfigure(off).ok());
  path.on_bytes(frames_of(protocol::stim300_rate_layout(), 25, 5), out);
  EXPECT_EQ(out.frames.size(), 13U);
}

TEST_F(DataPathTest, CompensationOffPublishesTheRawRates) {
  DataPathOptions o = options(CanTxMode::kEverySample);
  o.compensation = false;
  DataPath path = make_path(o, file_);
  Collect out;
  path.on_bytes(frames_of(o.frame, 0, 5), out);
  ASSERT_EQ(out.frames.size(), 5U);
  for (std::size_t i = 0; i < 5; ++i) {
    const auto v = protocol::decode_rate_frame(can_, out.frames[i]);
    ASSERT_TRUE(v);
    EXPECT_NEAR(v->rate_x_dps, out.samples[i].raw.rate_x_dps, 0.5 / 16384);
    EXPECT_EQ(v->status, protocol::kCanStatusModelLoaded);  // loaded, not applied
  }
}

TEST_F(DataPathTest, DecimatedPublishesEveryNthSample) {
  DataPath path = make_path(options(CanTxMode::kDecimated, 4), file_);
  Collect out;
  path.on_bytes(frames_of(protocol::stim300_rate_layout(), 0, 22), out);
  ASSERT_EQ(out.frames.size(), 5U);  // samples 4, 8, 12, 16, 20 (1-based)
  std::vector<GyroSample> decoded;
  for (const auto& s : out.samples) decoded.push_back(s.raw);
  const Expected e = expected_outputs(file_, decoded);
  for (std::size_t k = 0; k < 5; ++k) {
    const std::size_t i = 4 * (k + 1) - 1;
    EXPECT_EQ(out.frames[k],
              protocol::encode_rate_frame(can_, e.x[i], e.y[i], static_cast<std::uint8_t>(k), kOn));
  }
}

TEST_F(DataPathTest, AveragedPublishesTheMeanOfEachBlock) {
  DataPath path = make_path(options(CanTxMode::kAveraged, 4), file_);
  Collect out;
  path.on_bytes(frames_of(protocol::stim300_rate_layout(), 0, 9), out);
  ASSERT_EQ(out.frames.size(), 2U);
  std::vector<GyroSample> decoded;
  for (const auto& s : out.samples) decoded.push_back(s.raw);
  const Expected e = expected_outputs(file_, decoded);
  for (std::size_t k = 0; k < 2; ++k) {
    double mx = 0.0, my = 0.0;
    for (std::size_t i = 4 * k; i < 4 * k + 4; ++i) {
      mx += e.x[i];
      my += e.y[i];
    }
    EXPECT_EQ(out.frames[k],
              protocol::encode_rate_frame(can_, mx / 4, my / 4, static_cast<std::uint8_t>(k), kOn));
  }
  // The aux frame carries the mean raw rates of the last block.
  Collect aux;
  path.send_aux(aux);
  ASSERT_EQ(aux.frames.size(), 1U);
  const auto v = protocol::decode_aux_frame(can_, aux.frames[0]);
  ASSERT_TRUE(v);
  double raw_mean = 0.0;
  for (std::size_t i = 4; i < 8; ++i) raw_mean += decoded[i].rate_x_dps / 4;
  EXPECT_NEAR(v->raw_rate_x_dps, raw_mean, 0.5 / 16384);
}

TEST_F(DataPathTest, SyncAnswersEachSyncWithOneRateAndOneAuxFrameOfTheLatestSample) {
  DataPath path = make_path(options(CanTxMode::kSync), file_);
  Collect out;
  path.on_sync(out);
  EXPECT_TRUE(out.frames.empty());  // no sample yet: no answer
  path.on_bytes(frames_of(protocol::stim300_rate_layout(), 0, 10), out);
  EXPECT_TRUE(out.frames.empty());  // samples alone publish nothing
  path.send_aux(out);
  EXPECT_TRUE(out.frames.empty());  // aux follows the SYNC, not the period
  path.on_sync(out);
  path.on_sync(out);
  ASSERT_EQ(out.frames.size(), 4U);
  std::vector<GyroSample> decoded;
  for (const auto& s : out.samples) decoded.push_back(s.raw);
  const Expected e = expected_outputs(file_, decoded);
  EXPECT_EQ(out.frames[0], protocol::encode_rate_frame(can_, e.x[9], e.y[9], 0, kOn));
  EXPECT_EQ(out.frames[1].id, can_.aux.id);
  EXPECT_EQ(out.frames[2], protocol::encode_rate_frame(can_, e.x[9], e.y[9], 1, kOn));
  EXPECT_EQ(out.frames[3].id, can_.aux.id);
}

TEST_F(DataPathTest, DamagedFrameIsNotPublishedAndTheNextFrameSaysAfterGap) {
  DataPath path = make_path(options(CanTxMode::kEverySample), file_);
  auto bytes = frames_of(protocol::stim300_rate_layout(), 0, 10);
  bytes[3 * 18 + 5] ^= 0x40;  // inside frame 3's rate_y
  Collect out;
  path.on_bytes(bytes, out);
  ASSERT_EQ(out.frames.size(), 9U);
  for (std::size_t i = 0; i < out.frames.size(); ++i) {
    const auto v = protocol::decode_rate_frame(can_, out.frames[i]);
    ASSERT_TRUE(v);
    EXPECT_EQ(v->counter, i);  // the CAN counter stays continuous
    const bool after_gap = (v->status & protocol::kCanStatusAfterGap) != 0;
    EXPECT_EQ(after_gap, i == 3) << i;
    EXPECT_NE(out.samples[i].raw.counter, 3U);  // gyro frame 3 never came out
  }
  EXPECT_EQ(path.decoder_counters().bad_checksums, 1U);
  EXPECT_EQ(path.decoder_counters().lost_frames, 1U);
}

TEST_F(DataPathTest, GyroStatusProblemSetsTheStatusBit) {
  DataPath path = make_path(options(CanTxMode::kEverySample), file_);
  const protocol::FrameEncoder encoder(protocol::stim300_rate_layout());
  std::vector<std::uint8_t> bytes;
  GyroSample s = sample(0);
  s.status = 0x04;
  (void)encoder.append(s, bytes);
  s = sample(1);
  (void)encoder.append(s, bytes);
  Collect out;
  path.on_bytes(bytes, out);
  ASSERT_EQ(out.frames.size(), 2U);
  EXPECT_NE(
      protocol::decode_rate_frame(can_, out.frames[0])->status & protocol::kCanStatusGyroStatus, 0);
  EXPECT_EQ(
      protocol::decode_rate_frame(can_, out.frames[1])->status & protocol::kCanStatusGyroStatus, 0);
  EXPECT_FALSE(out.samples[0].gyro_status_ok);
}

TEST_F(DataPathTest, ResetStreamRestartsTheDelayLines) {
  DataPath path = make_path(options(CanTxMode::kEverySample), file_);
  Collect out;
  path.on_bytes(frames_of(protocol::stim300_rate_layout(), 0, 5), out);
  path.reset_stream();
  path.on_bytes(frames_of(protocol::stim300_rate_layout(), 20, 3), out);
  ASSERT_EQ(out.frames.size(), 8U);
  // After the restart the 2-tap x model sees its first sample twice, as at the very start.
  std::vector<GyroSample> after(out.samples.size() - 5);
  for (std::size_t i = 5; i < out.samples.size(); ++i) after[i - 5] = out.samples[i].raw;
  const Expected e = expected_outputs(file_, after);
  EXPECT_EQ(out.frames[5], protocol::encode_rate_frame(can_, e.x[0], e.y[0], 5,
                                                       kOn | protocol::kCanStatusAfterGap));
  EXPECT_EQ(path.decoder_counters().lost_frames, 15U);  // counters 5..19 never arrived
}

TEST_F(DataPathTest, BiasTrimIsSubtractedFromThePublishedRatesOnly) {
  DataPathOptions o = options(CanTxMode::kEverySample);
  o.bias_trim_x_dps = 0.25;
  o.bias_trim_y_dps = -0.5;
  DataPath path = make_path(o, file_);
  Collect out;
  path.on_bytes(frames_of(o.frame, 0, 3), out);
  std::vector<GyroSample> decoded;
  for (const auto& s : out.samples) decoded.push_back(s.raw);
  const Expected e = expected_outputs(file_, decoded);
  ASSERT_EQ(out.frames.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(out.frames[i], protocol::encode_rate_frame(can_, e.x[i] - 0.25, e.y[i] + 0.5,
                                                         static_cast<std::uint8_t>(i), kOn));
  }
  Collect aux;
  path.send_aux(aux);
  EXPECT_NEAR(protocol::decode_aux_frame(can_, aux.frames.at(0))->raw_rate_x_dps,
              decoded[2].rate_x_dps, 0.5 / 16384);  // raw: untrimmed
}

TEST_F(DataPathTest, ReconfigureChangesTheOutputBetweenTwoSamplesAndKeepsTheState) {
  DataPath path = make_path(options(CanTxMode::kEverySample), file_);
  Collect out;
  path.on_bytes(frames_of(protocol::stim300_rate_layout(), 0, 5), out);
  DataPathOptions o = options(CanTxMode::kDecimated, 2);
  o.can = protocol::make_can_layout({protocol::canopen_ids(5)});
  ASSERT_TRUE(path.reconfigure(o).ok());
  path.on_bytes(frames_of(protocol::stim300_rate_layout(), 5, 4), out);
  ASSERT_EQ(out.frames.size(), 7U);  // 5 every-sample frames, then samples 7 and 9 (1-based)
  EXPECT_EQ(out.frames[4].id, 0x181U);
  EXPECT_EQ(out.frames[5].id, 0x185U);
  EXPECT_EQ(protocol::decode_rate_frame(o.can, out.frames[5])->counter, 5);  // runs on
  EXPECT_EQ(path.decoder_counters().good_frames, 9U);
  // A different frame layout cannot be switched to at run time.
  DataPathOptions other = o;
  other.frame = protocol::kvh_dsp1760_layout();
  EXPECT_FALSE(path.reconfigure(other).ok());
  path.reset_counters();
  EXPECT_EQ(path.decoder_counters().good_frames, 0U);
}

// ---- three axes ----------------------------------------------------------------------------

// A gyro sample whose z moves too.
GyroSample sample_xyz(int i) {
  GyroSample s = sample(i);
  s.rate_z_dps = 12.0 - 0.29 * i;
  return s;
}

std::vector<std::uint8_t> frames_xyz(int first, int n) {
  const protocol::FrameEncoder encoder(protocol::stim300_rate_layout());
  std::vector<std::uint8_t> bytes;
  for (int i = first; i < first + n; ++i) (void)encoder.append(sample_xyz(i), bytes);
  return bytes;
}

DataPathOptions options_xyz(CanTxMode mode, std::uint32_t n = 4) {
  DataPathOptions o = options(mode, n);
  o.frame = protocol::stim300_rate_layout();
  return o;
}

std::vector<GyroSample> decoded_of(const Collect& out) {
  std::vector<GyroSample> decoded;
  for (const auto& s : out.samples) decoded.push_back(s.raw);
  return decoded;
}

class DataPathXyzTest : public DataPathTest {
 protected:
  std::shared_ptr<model::AxisModelFile> xyz_ =
      std::make_shared<model::AxisModelFile>(testing::test_model_file_xyz());
};

TEST_F(DataPathXyzTest, EachRateFrameIsFollowedByItsZFrameWithTheSameCounter) {
  DataPath path = make_path(options_xyz(CanTxMode::kEverySample), xyz_);
  EXPECT_EQ(path.rate_axes(), 3U);
  EXPECT_TRUE(path.has_z());
  EXPECT_EQ(path.compensated_axes(), 7U);
  const auto bytes = frames_xyz(0, 300);
  Collect out;
  for (std::size_t i = 0; i < bytes.size(); i += 5) {
    path.on_bytes(std::span(bytes).subspan(i, std::min<std::size_t>(5, bytes.size() - i)), out);
  }
  ASSERT_EQ(out.samples.size(), 300U);
  ASSERT_EQ(out.frames.size(), 600U);
  const std::vector<GyroSample> decoded = decoded_of(out);
  const Expected e = expected_outputs(xyz_, decoded);
  for (std::size_t i = 0; i < 300; ++i) {
    const auto counter = static_cast<std::uint8_t>(i);
    ASSERT_EQ(out.frames[2 * i], protocol::encode_rate_frame(can_, e.x[i], e.y[i], counter, kOn));
    ASSERT_EQ(out.frames[2 * i + 1],
              protocol::encode_rate_z_frame(can_, e.z[i], decoded[i].rate_z_dps, counter, kOn))
        << i;
    EXPECT_NEAR(out.samples[i].corrected_z_dps, e.z[i], 1e-12);
    // The z model changes the rate by more than the frame's resolution.
    EXPECT_GT(std::abs(e.z[i] - decoded[i].rate_z_dps), protocol::kCanRateFactorDpsPerLsb);
  }
  EXPECT_EQ(path.rate_frames_published(), 300U);  // a z frame is part of its sample's frame set
}

TEST_F(DataPathXyzTest, ATwoAxisModelLeavesZRawAndSaysSoInTheZFrame) {
  DataPath path = make_path(options_xyz(CanTxMode::kEverySample), file_);  // x and y only
  EXPECT_EQ(path.compensated_axes(), 3U);
  Collect out;
  path.on_bytes(frames_xyz(0, 10), out);
  ASSERT_EQ(out.frames.size(), 20U);
  const std::vector<GyroSample> decoded = decoded_of(out);
  const Expected e = expected_outputs(file_, decoded);
  for (std::size_t i = 0; i < 10; ++i) {
    const auto counter = static_cast<std::uint8_t>(i);
    EXPECT_EQ(out.frames[2 * i], protocol::encode_rate_frame(can_, e.x[i], e.y[i], counter, kOn));
    const auto z = protocol::decode_rate_z_frame(can_, out.frames[2 * i + 1]);
    ASSERT_TRUE(z);
    EXPECT_EQ(z->status, protocol::kCanStatusModelLoaded);  // compensation bit clear for z
    EXPECT_EQ(z->rate_z_dps, z->raw_rate_z_dps);
    EXPECT_NEAR(z->rate_z_dps, decoded[i].rate_z_dps, 0.5 / 16384);
  }
  EXPECT_FALSE(path.state().z_compensated);
}

TEST_F(DataPathXyzTest, ZInEveryModeAndWithItsBiasTrim) {
  // Decimated: the z frame of every N-th sample.
  {
    DataPath path = make_path(options_xyz(CanTxMode::kDecimated, 4), xyz_);
    Collect out;
    path.on_bytes(frames_xyz(0, 9), out);
    ASSERT_EQ(out.frames.size(), 4U);
    const Expected e = expected_outputs(xyz_, decoded_of(out));
    EXPECT_EQ(out.frames[1],
              protocol::encode_rate_z_frame(can_, e.z[3], out.samples[3].raw.rate_z_dps, 0, kOn));
    EXPECT_EQ(out.frames[3],
              protocol::encode_rate_z_frame(can_, e.z[7], out.samples[7].raw.rate_z_dps, 1, kOn));
  }
  // Averaged: the means of corrected and raw z over each block.
  {
    DataPath path = make_path(options_xyz(CanTxMode::kAveraged, 4), xyz_);
    Collect out;
    path.on_bytes(frames_xyz(0, 8), out);
    ASSERT_EQ(out.frames.size(), 4U);
    const std::vector<GyroSample> decoded = decoded_of(out);
    const Expected e = expected_outputs(xyz_, decoded);
    for (std::size_t k = 0; k < 2; ++k) {
      double mz = 0.0, raw = 0.0;
      for (std::size_t i = 4 * k; i < 4 * k + 4; ++i) {
        mz += e.z[i];
        raw += decoded[i].rate_z_dps;
      }
      EXPECT_EQ(
          out.frames[2 * k + 1],
          protocol::encode_rate_z_frame(can_, mz / 4, raw / 4, static_cast<std::uint8_t>(k), kOn));
    }
  }
  // Sync: rate frame, z frame, aux frame per SYNC.
  {
    DataPath path = make_path(options_xyz(CanTxMode::kSync), xyz_);
    Collect out;
    path.on_bytes(frames_xyz(0, 6), out);
    path.on_sync(out);
    ASSERT_EQ(out.frames.size(), 3U);
    const Expected e = expected_outputs(xyz_, decoded_of(out));
    EXPECT_EQ(out.frames[0], protocol::encode_rate_frame(can_, e.x[5], e.y[5], 0, kOn));
    EXPECT_EQ(out.frames[1],
              protocol::encode_rate_z_frame(can_, e.z[5], out.samples[5].raw.rate_z_dps, 0, kOn));
    EXPECT_EQ(out.frames[2].id, can_.aux.id);
  }
  // Bias trim on z: the published rate only.
  {
    DataPathOptions o = options_xyz(CanTxMode::kEverySample);
    o.bias_trim_z_dps = 0.125;
    DataPath path = make_path(o, xyz_);
    Collect out;
    path.on_bytes(frames_xyz(0, 3), out);
    const std::vector<GyroSample> decoded = decoded_of(out);
    const Expected e = expected_outputs(xyz_, decoded);
    ASSERT_EQ(out.frames.size(), 6U);
    EXPECT_EQ(out.frames[5],
              protocol::encode_rate_z_frame(can_, e.z[2] - 0.125, decoded[2].rate_z_dps, 2, kOn));
  }
}

TEST_F(DataPathXyzTest, LayoutsWithOneOrTwoRateFieldsSendNoZFrame) {
  DataPath two = make_path(options(CanTxMode::kEverySample), xyz_);
  EXPECT_EQ(two.rate_axes(), 2U);
  EXPECT_FALSE(two.has_z());
  EXPECT_EQ(two.compensated_axes(), 3U);  // the file's z model has no axis to work on
  Collect out;
  two.on_bytes(frames_xyz(0, 4), out);
  ASSERT_EQ(out.frames.size(), 4U);
  for (const CanFrameBytes& f : out.frames) EXPECT_EQ(f.id, can_.rate.id);

  protocol::FrameLayout x_only = two_axis_layout();
  std::erase_if(x_only.fields, [](const protocol::FrameField& f) {
    return f.role == protocol::FrameFieldRole::kRateY;
  });
  DataPathOptions o = options(CanTxMode::kEverySample);
  o.frame = x_only;
  DataPath one = make_path(o, xyz_);
  EXPECT_EQ(one.rate_axes(), 1U);
  EXPECT_EQ(one.compensated_axes(), 1U);
  Collect one_out;
  one.on_bytes(frames_xyz(0, 2), one_out);
  ASSERT_EQ(one_out.frames.size(), 2U);
  const auto v = protocol::decode_rate_frame(can_, one_out.frames[1]);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->rate_y_dps, 0.0);  // no y in the frame: published as 0
}

#if defined(GYROGATE_COUNTS_ALLOCATIONS)
// Feeds `bytes` to `path` after a warm-up of its first 10 frames, 31 bytes at a time (a SYNC
// after each in sync mode), then asks for an aux frame; the heap allocations made meanwhile.
long allocations_feeding(DataPath& path, const std::vector<std::uint8_t>& bytes,
                         DataPathOutput& out) {
  path.on_bytes(std::span(bytes).subspan(0, 180), out);  // warm up
  const long before = testing::allocation_count();
  for (std::size_t i = 180; i < bytes.size(); i += 31) {
    path.on_bytes(std::span(bytes).subspan(i, std::min<std::size_t>(31, bytes.size() - i)), out);
    if (path.options().mode == CanTxMode::kSync) path.on_sync(out);
  }
  path.send_aux(out);
  return testing::allocation_count() - before;
}

// Bytes in, three axes compensated, rate and z frames out, in every mode: no heap allocation.
TEST_F(DataPathXyzTest, ThreeAxesAllocateNothingPerFrame) {
  struct Count final : DataPathOutput {
    std::uint64_t frames = 0, samples = 0;
    void send_frame(const CanFrameBytes&) override { ++frames; }
    void on_sample(const CompensatedSample&) override { ++samples; }
  };
  const auto bytes = frames_xyz(0, 2000);
  for (const CanTxMode mode :
       {CanTxMode::kEverySample, CanTxMode::kDecimated, CanTxMode::kAveraged, CanTxMode::kSync}) {
    DataPath path = make_path(options_xyz(mode, 4), xyz_);
    Count out;
    EXPECT_EQ(allocations_feeding(path, bytes, out), 0) << static_cast<int>(mode);
    const long before = testing::allocation_count();
    void* volatile counted = std::malloc(16);  // the counter works
    EXPECT_EQ(testing::allocation_count() - before, 1);
    std::free(counted);
    EXPECT_EQ(out.samples, 2000U);
    EXPECT_GT(out.frames, 0U);
  }
}
#endif

// ---- one model over all axes (schema 2) ---------------------------------------------------

class DataPathGyroModelTest : public DataPathTest {
 protected:
  // The file as the gateway reads it: written, then parsed (schema 2).
  std::shared_ptr<const model::GyroModelFile> gyro_file_ = [] {
    auto parsed = model::parse_gyro_model_file(model::to_json(testing::test_gyro_model_file()));
    EXPECT_TRUE(parsed.ok()) << (parsed.ok() ? "" : parsed.error().message());
    return std::make_shared<const model::GyroModelFile>(std::move(parsed).value());
  }();
  std::shared_ptr<const model::GyroModel> model_ =
      std::shared_ptr<const model::GyroModel>(gyro_file_, &gyro_file_->model);

  DataPath make_gyro_path(const DataPathOptions& o) {
    auto p = DataPath::create(o);
    EXPECT_TRUE(p.ok());
    DataPath path = std::move(p).value();
    path.set_models(PathModels{{}, model::GyroCompensator(model_)}, true);
    return path;
  }
};

// n samples with counters 0..n-1 and the rates of sample_xyz(i % 100) (inside the envelope's
// +-40 deg/s), with sample `outside` (if any) moved to x = 90 deg/s, beyond the envelope (and
// its margin of 4 deg/s).
std::vector<std::uint8_t> frames_with_outlier(int n, int outside) {
  const protocol::FrameEncoder encoder(protocol::stim300_rate_layout());
  std::vector<std::uint8_t> bytes;
  for (int i = 0; i < n; ++i) {
    GyroSample s = sample_xyz(i % 100);
    s.counter = static_cast<std::uint32_t>(i);
    if (i == outside) s.rate_x_dps = 90.0;
    (void)encoder.append(s, bytes);
  }
  return bytes;
}

// A STIM300 datagram with temperatures (0xA7): the schema-2 model gets the mean of the three
// gyro temperatures, not its reference temperature; a fault in the inclinometer's status byte
// sets the gyro status as the gyro's own would.
TEST_F(DataPathGyroModelTest, Stim300TemperaturesFeedTheModelAndEveryStatusByteCounts) {
  model::GyroModelFile f = testing::test_gyro_model_file();
  f.model.linear.bias_degree = 1;
  f.model.linear.bias_dps[0][1] = 0.01;  // deg/s per degC away from T_ref
  ASSERT_TRUE(f.model.validate().ok());
  auto model = std::make_shared<const model::GyroModel>(f.model);
  DataPathOptions o = options_xyz(CanTxMode::kEverySample);
  o.frame = *protocol::find_frame_preset("stim300_rate_acc_incl_temp");
  auto p = DataPath::create(o);
  ASSERT_TRUE(p.ok());
  DataPath path = std::move(p).value();
  path.set_models(PathModels{{}, model::GyroCompensator(model)}, true);

  const testing::Stim300DatasheetEncoder encoder(0xA7);
  std::vector<std::uint8_t> bytes;
  for (std::uint8_t k = 0; k < 20; ++k) {
    testing::Stim300DatasheetSample s;
    s.rate_dps = {1.0 + 0.125 * k, -2.0, 0.5};
    s.gyro_temp_degC = {44.0, 45.0, 46.0};     // mean 45, T_ref + 20
    s.incl_temp_degC = {-40.0, -40.0, -40.0};  // not the model's temperature
    s.counter = k;
    if (k == 10) s.status[2] = 0x01;  // inclinometer fault
    encoder.append(s, bytes);
  }
  Collect out;
  path.on_bytes(bytes, out);
  ASSERT_EQ(out.samples.size(), 20U);
  model::GyroCompensator reference(model);
  model::GyroCompensator at_reference_temp(model);
  for (std::size_t i = 0; i < 20; ++i) {
    const GyroSample& raw = out.samples[i].raw;
    ASSERT_TRUE(raw.has_temp);
    EXPECT_EQ(raw.temp_degC, 45.0);
    const std::array<double, 3> r = {raw.rate_x_dps, raw.rate_y_dps, raw.rate_z_dps};
    const model::GyroOutput o45 = reference.correct(r, 45.0);
    const model::GyroOutput o25 = at_reference_temp.correct(r, f.model.linear.reference_temp_degC);
    EXPECT_EQ(out.samples[i].corrected_x_dps, o45.rate_dps[0]) << i;
    EXPECT_NE(out.samples[i].corrected_x_dps, o25.rate_dps[0]) << i;
    EXPECT_EQ(out.samples[i].gyro_status_ok, i != 10) << i;
  }
}

TEST_F(DataPathGyroModelTest, EveryAxisIsTheGyroCompensatorsOutputBitForBit) {
  DataPath path = make_gyro_path(options_xyz(CanTxMode::kEverySample));
  EXPECT_EQ(path.compensated_axes(), 7U);
  const auto bytes = frames_with_outlier(200, -1);
  Collect out;
  for (std::size_t i = 0; i < bytes.size(); i += 7) {
    path.on_bytes(std::span(bytes).subspan(i, std::min<std::size_t>(7, bytes.size() - i)), out);
  }
  ASSERT_EQ(out.samples.size(), 200U);
  ASSERT_EQ(out.frames.size(), 400U);
  model::GyroCompensator reference(model_);
  for (std::size_t i = 0; i < 200; ++i) {
    const GyroSample& raw = out.samples[i].raw;
    const std::array<double, 3> r = {raw.rate_x_dps, raw.rate_y_dps, raw.rate_z_dps};
    const model::GyroOutput o = reference.correct(r, raw.temp_degC);
    ASSERT_TRUE(o.in_envelope);
    EXPECT_EQ(out.samples[i].corrected_x_dps, o.rate_dps[0]) << i;
    EXPECT_EQ(out.samples[i].corrected_y_dps, o.rate_dps[1]) << i;
    EXPECT_EQ(out.samples[i].corrected_z_dps, o.rate_dps[2]) << i;
    EXPECT_FALSE(out.samples[i].out_of_envelope);
    const auto counter = static_cast<std::uint8_t>(i);
    ASSERT_EQ(out.frames[2 * i],
              protocol::encode_rate_frame(can_, o.rate_dps[0], o.rate_dps[1], counter, kOn));
    ASSERT_EQ(out.frames[2 * i + 1],
              protocol::encode_rate_z_frame(can_, o.rate_dps[2], raw.rate_z_dps, counter, kOn));
  }
  // The model does more than the identity: the residual and the coupling move x.
  const GyroSample& last = out.samples.back().raw;
  EXPECT_GT(std::abs(out.samples.back().corrected_x_dps - last.rate_x_dps), 0.01);
  EXPECT_EQ(path.state().out_of_envelope_samples, 0U);
}

TEST_F(DataPathGyroModelTest, ASampleOutsideTheEnvelopeIsTheLinearStageFlaggedAndCounted) {
  DataPath path = make_gyro_path(options_xyz(CanTxMode::kEverySample));
  Collect out;
  path.on_bytes(frames_with_outlier(20, 10), out);
  ASSERT_EQ(out.samples.size(), 20U);
  ASSERT_EQ(out.frames.size(), 40U);
  for (std::size_t i = 0; i < 20; ++i) {
    const bool outside = i == 10;
    EXPECT_EQ(out.samples[i].out_of_envelope, outside) << i;
    const auto rate = protocol::decode_rate_frame(can_, out.frames[2 * i]);
    const auto z = protocol::decode_rate_z_frame(can_, out.frames[2 * i + 1]);
    ASSERT_TRUE(rate && z);
    EXPECT_EQ((rate->status & protocol::kCanStatusOutOfEnvelope) != 0, outside) << i;
    EXPECT_EQ((z->status & protocol::kCanStatusOutOfEnvelope) != 0, outside) << i;
    EXPECT_EQ(rate->status & ~protocol::kCanStatusOutOfEnvelope, kOn) << i;
  }
  // The fallback: the linear stage alone, never the network.
  const CompensatedSample& s = out.samples[10];
  const std::array<double, 3> r = {s.raw.rate_x_dps, s.raw.rate_y_dps, s.raw.rate_z_dps};
  const std::array<double, 3> linear = model_->linear.evaluate(r, s.raw.temp_degC);
  EXPECT_EQ(s.raw.rate_x_dps, 90.0);
  EXPECT_EQ(s.corrected_x_dps, linear[0]);
  EXPECT_EQ(s.corrected_y_dps, linear[1]);
  EXPECT_EQ(s.corrected_z_dps, linear[2]);
  EXPECT_EQ(path.state().out_of_envelope_samples, 1U);
  EXPECT_EQ(path.out_of_envelope_samples(), 1U);
  EXPECT_FALSE(path.state().latest.out_of_envelope);  // the latest sample is back inside
  EXPECT_EQ(path.status_bits() & protocol::kCanStatusOutOfEnvelope, 0U);
  path.reset_counters();
  EXPECT_EQ(path.state().out_of_envelope_samples, 0U);
}

// The STIM300 rate datagram has no temperature (the sample's 0 degC): a model with a bias
// temperature term and a temperature envelope is given its reference temperature instead, so
// its bias is the one at T_ref and the samples stay inside the envelope.
TEST_F(DataPathGyroModelTest, AFrameWithoutTemperatureIsCompensatedAtTheReferenceTemperature) {
  model::GyroModelFile f = testing::test_gyro_model_file();
  f.model.linear.bias_degree = 1;
  for (auto& b : f.model.linear.bias_dps) b[1] = 0.01;  // deg/s per degC
  f.model.linear.reference_temp_degC = 25.0;
  f.model.envelope.has_temperature = true;
  f.model.envelope.temp_range_degC = model::SeenRange{15.0, 35.0};
  ASSERT_TRUE(f.model.validate().ok());
  auto shared = std::make_shared<const model::GyroModel>(f.model);
  auto p = DataPath::create(options_xyz(CanTxMode::kEverySample));
  ASSERT_TRUE(p.ok());
  DataPath path = std::move(p).value();
  path.set_models(PathModels{{}, model::GyroCompensator(shared)}, true);
  Collect out;
  path.on_bytes(frames_with_outlier(50, -1), out);
  ASSERT_EQ(out.samples.size(), 50U);
  model::GyroCompensator at_ref(shared), at_zero(shared);
  for (std::size_t i = 0; i < 50; ++i) {
    const GyroSample& raw = out.samples[i].raw;
    ASSERT_FALSE(raw.has_temp);
    const std::array<double, 3> r = {raw.rate_x_dps, raw.rate_y_dps, raw.rate_z_dps};
    const model::GyroOutput o = at_ref.correct(r, 25.0);
    const model::GyroOutput zero = at_zero.correct(r, 0.0);
    ASSERT_TRUE(o.in_envelope);
    EXPECT_FALSE(zero.in_envelope);  // what 0 degC would have done
    EXPECT_EQ(out.samples[i].corrected_x_dps, o.rate_dps[0]) << i;
    EXPECT_EQ(out.samples[i].corrected_z_dps, o.rate_dps[2]) << i;
    EXPECT_FALSE(out.samples[i].out_of_envelope) << i;
  }
  EXPECT_EQ(path.state().out_of_envelope_samples, 0U);
}

TEST_F(DataPathGyroModelTest, AnAveragedFrameCarriesTheBitWhenASampleOfItsBlockWasOutside) {
  DataPath path = make_gyro_path(options_xyz(CanTxMode::kAveraged, 4));
  Collect out;
  path.on_bytes(frames_with_outlier(12, 5), out);  // blocks 0-3, 4-7 (5 outside), 8-11
  ASSERT_EQ(out.frames.size(), 6U);
  for (std::size_t b = 0; b < 3; ++b) {
    const auto rate = protocol::decode_rate_frame(can_, out.frames[2 * b]);
    const auto z = protocol::decode_rate_z_frame(can_, out.frames[2 * b + 1]);
    ASSERT_TRUE(rate && z);
    EXPECT_EQ((rate->status & protocol::kCanStatusOutOfEnvelope) != 0, b == 1) << b;
    EXPECT_EQ((z->status & protocol::kCanStatusOutOfEnvelope) != 0, b == 1) << b;
  }
  EXPECT_EQ(path.state().out_of_envelope_samples, 1U);
}

TEST_F(DataPathGyroModelTest, ATwoAxisGyroModelLeavesZRaw) {
  model::GyroModelFile two;
  two.axis_names = {"x", "y"};
  two.model.linear = model::LinearStage::identity(2);
  two.model.linear.bias_dps[0][0] = 0.5;
  two.model.envelope.axes = 2;
  two.model.envelope.rate_range_dps = {model::SeenRange{-40, 40}, model::SeenRange{-40, 40}, {}};
  ASSERT_TRUE(two.model.validate().ok());
  auto p = DataPath::create(options_xyz(CanTxMode::kEverySample));
  ASSERT_TRUE(p.ok());
  DataPath path = std::move(p).value();
  path.set_models(
      PathModels{{}, model::GyroCompensator(std::make_shared<const model::GyroModel>(two.model))},
      true);
  EXPECT_EQ(path.compensated_axes(), 3U);
  Collect out;
  path.on_bytes(frames_with_outlier(3, -1), out);
  ASSERT_EQ(out.samples.size(), 3U);
  for (const CompensatedSample& s : out.samples) {
    EXPECT_EQ(s.corrected_x_dps, s.raw.rate_x_dps - 0.5);
    EXPECT_EQ(s.corrected_y_dps, s.raw.rate_y_dps);
    EXPECT_EQ(s.corrected_z_dps, s.raw.rate_z_dps);
  }
  const auto z = protocol::decode_rate_z_frame(can_, out.frames[1]);
  ASSERT_TRUE(z);
  EXPECT_EQ(z->status & protocol::kCanStatusCompensationOn, 0U);
}

#if defined(GYROGATE_COUNTS_ALLOCATIONS)
// Bytes in, one gyro model over three axes, samples inside and outside its envelope, rate and z
// frames out, in every mode: no heap allocation.
TEST_F(DataPathGyroModelTest, AGyroModelAllocatesNothingPerFrame) {
  struct Count final : DataPathOutput {
    std::uint64_t frames = 0, samples = 0, outside = 0;
    void send_frame(const CanFrameBytes&) override { ++frames; }
    void on_sample(const CompensatedSample& s) override {
      ++samples;
      if (s.out_of_envelope) ++outside;
    }
  };
  const auto bytes = frames_with_outlier(2000, 1000);
  for (const CanTxMode mode :
       {CanTxMode::kEverySample, CanTxMode::kDecimated, CanTxMode::kAveraged, CanTxMode::kSync}) {
    DataPath path = make_gyro_path(options_xyz(mode, 4));
    Count out;
    EXPECT_EQ(allocations_feeding(path, bytes, out), 0) << static_cast<int>(mode);
    EXPECT_EQ(out.samples, 2000U);
    EXPECT_EQ(out.outside, 1U);
    EXPECT_GT(out.frames, 0U);
  }
}
#endif

TEST(DataPathCreate, RefusesAnInvalidLayoutAndZeroDecimation) {
  DataPathOptions o;
  o.can = protocol::default_can_layout();
  auto bad_frame = DataPath::create(o);  // empty frame layout
  ASSERT_FALSE(bad_frame.ok());
  EXPECT_EQ(bad_frame.error().where, "frame layout");
  o.frame = protocol::stim300_rate_layout();
  o.decimation = 0;
  auto bad_n = DataPath::create(o);
  ASSERT_FALSE(bad_n.ok());
  EXPECT_EQ(bad_n.error().where, "can.decimation");
}

}  // namespace
}  // namespace gyrogate::gateway
