// Streaming a simulated gyro: the frames of a recording (recording_frames), the pacing schedule
// (frame_pacing), the loop driven by a fake clock and output (stream_loop), and the real device
// (frame_stream) on real pseudo-terminals, read back and decoded by protocol::FrameDecoder.
#include "calib/stream/frame_stream.hpp"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <stdlib.h>  // NOLINT(modernize-deprecated-headers): posix_openpt, grantpt, ptsname_r
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "calib/sim/gyro_presets.hpp"
#include "calib/sim/simulator.hpp"
#include "calib/stream/frame_pacing.hpp"
#include "calib/stream/recording_frames.hpp"
#include "calib/stream/stream_loop.hpp"
#include "protocol/frame_decoder.hpp"
#include "protocol/frame_encoder.hpp"
#include "protocol/frame_presets.hpp"

namespace gyrogate::calib {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace std::chrono_literals;
using Nanoseconds = std::chrono::nanoseconds;

// Only a guard against a hang if something is broken; never a measure of speed.
constexpr int kHangGuardMs = 30000;

protocol::FrameLayout preset(const std::string& name) {
  auto layout = protocol::find_frame_preset(name);
  EXPECT_TRUE(layout.has_value()) << name;
  return layout.value_or(protocol::stim300_rate_layout());
}

// A simulated STIM300-like gyro (three axes) at -20 deg/s: noisy, so every frame carries other
// values; `preset` "paper" gives a two-axis one.
protocol::Recording simulated(std::size_t samples, std::uint64_t seed = 7,
                              const char* preset = "stim300") {
  auto rec = simulate(TurntableProfile::same(RateProfile::constant(-20.0)),
                      gyro_preset(preset).value(), 2000.0, samples, seed);
  EXPECT_TRUE(rec.ok()) << rec.error().message();
  return std::move(rec).value();
}

RecordingFrames frames_of(const protocol::Recording& rec, const protocol::FrameLayout& layout) {
  auto f = RecordingFrames::make(rec, layout);
  EXPECT_TRUE(f.ok()) << f.error().message();
  return std::move(f).value();
}

// What the decoder gives back for `value` sent in `field`: the encoder rounds to the nearest raw
// integer (or float), the decoder computes raw * scale + offset.
double round_trip(const protocol::FrameField& field, double value) {
  if (field.type == protocol::FrameFieldType::kFloat32) {
    return static_cast<double>(static_cast<float>(value));
  }
  const double raw = std::nearbyint((value - field.physical_offset) / field.scale);
  return raw * field.scale + field.physical_offset;
}

std::uint64_t counter_modulus(const protocol::FrameLayout& layout) {
  const protocol::FrameField* c = layout.field_for(protocol::FrameFieldRole::kCounter);
  return c->counter_modulus != 0 ? c->counter_modulus
                                 : std::uint64_t{1} << (8 * protocol::field_size_bytes(c->type));
}

// Decodes `bytes` and checks frame after frame against the recording: rates (z too when the
// recording has it, else 0) equal to what the encoder can carry, counters continuous from frame
// `first`, nothing lost or damaged.
void expect_frames(const protocol::FrameLayout& layout, const protocol::Recording& rec,
                   const std::vector<std::uint8_t>& bytes, std::uint64_t expected_frames,
                   std::uint64_t first = 0) {
  protocol::FrameDecoder decoder(layout);
  std::uint64_t k = first;
  const protocol::FrameField* fx = layout.field_for(protocol::FrameFieldRole::kRateX);
  const protocol::FrameField* fy = layout.field_for(protocol::FrameFieldRole::kRateY);
  const protocol::FrameField* fz = layout.field_for(protocol::FrameFieldRole::kRateZ);
  const std::uint64_t modulus = counter_modulus(layout);
  bool all_equal = true;
  decoder.feed(std::span<const std::uint8_t>(bytes), [&](const protocol::GyroSample& s) {
    const std::size_t i = static_cast<std::size_t>(k % rec.size());
    if (all_equal) {
      const double z = fz == nullptr ? 0.0 : round_trip(*fz, rec.has_z ? rec.raw_z_dps[i] : 0.0);
      EXPECT_EQ(s.rate_x_dps, round_trip(*fx, rec.raw_x_dps[i])) << "frame " << k;
      EXPECT_EQ(s.rate_y_dps, round_trip(*fy, rec.raw_y_dps[i])) << "frame " << k;
      EXPECT_EQ(s.has_rate_z, fz != nullptr) << "frame " << k;
      EXPECT_EQ(s.rate_z_dps, z) << "frame " << k;
      EXPECT_EQ(s.counter, k % modulus) << "frame " << k;
      all_equal = s.rate_x_dps == round_trip(*fx, rec.raw_x_dps[i]) &&
                  s.rate_y_dps == round_trip(*fy, rec.raw_y_dps[i]) && s.rate_z_dps == z &&
                  s.counter == k % modulus;
    }
    ++k;
  });
  const protocol::FrameDecoderCounters& c = decoder.counters();
  EXPECT_EQ(c.good_frames, expected_frames);
  EXPECT_EQ(c.lost_frames, 0u);
  EXPECT_EQ(c.damaged_frames(), 0u);
  EXPECT_EQ(c.false_syncs, 0u);
  EXPECT_EQ(c.bytes_skipped, 0u);
  EXPECT_EQ(decoder.buffered_bytes(), 0u);
}

// Reads `fd` (non-blocking) until the writer hangs up; fails (and stops) on the hang guard.
std::vector<std::uint8_t> read_until_hangup(int fd) {
  std::vector<std::uint8_t> all;
  std::array<std::uint8_t, 4096> buffer{};
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, kHangGuardMs);
    if (r == 0) {
      ADD_FAILURE() << "no hangup after " << all.size() << " bytes";
      return all;
    }
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n > 0) {
      all.insert(all.end(), buffer.begin(), buffer.begin() + n);
      continue;
    }
    if (n < 0 && errno == EAGAIN) continue;
    if ((p.revents & POLLHUP) != 0) return all;  // read 0 or EIO after the hangup
    if (n < 0 && errno != EINTR) {
      ADD_FAILURE() << "read: " << std::strerror(errno);
      return all;
    }
  }
}

std::string temp_path(const std::string& tag) {
  return (fs::temp_directory_path() /
          ("gyrogate-frame-stream-" + tag + "-" + std::to_string(::getpid())))
      .string();
}

std::string link_target(const std::string& path) {
  std::error_code ec;
  const fs::path target = fs::read_symlink(path, ec);
  return ec ? std::string() : target.string();
}

// ---- recording_frames ------------------------------------------------------------------------

TEST(RecordingFrames, FrameKCarriesSampleKModNAndCounterK) {
  const protocol::Recording rec = simulated(5);
  const RecordingFrames f = frames_of(rec, protocol::stim300_rate_layout());
  EXPECT_EQ(f.samples(), 5u);
  EXPECT_EQ(f.frame_size(), 18u);
  for (const std::uint64_t k : {0u, 3u, 7u, 300u, 1001u}) {
    const protocol::GyroSample s = f.sample(k);
    EXPECT_EQ(s.rate_x_dps, rec.raw_x_dps[k % 5]) << k;
    EXPECT_EQ(s.rate_y_dps, rec.raw_y_dps[k % 5]) << k;
    EXPECT_EQ(s.temp_degC, rec.temp_degC[k % 5]) << k;
    EXPECT_EQ(s.rate_z_dps, rec.raw_z_dps[k % 5]) << k;
    EXPECT_TRUE(s.has_rate_z);
    EXPECT_EQ(s.counter, k % 256) << k;
    EXPECT_EQ(s.status, 0u);
  }
  const RecordingFrames kvh = frames_of(rec, protocol::kvh_dsp1760_layout());
  EXPECT_EQ(kvh.sample(130).counter, 2u);  // modulo 128
  const RecordingFrames epson = frames_of(rec, protocol::epson_g370pdf1_burst_layout());
  EXPECT_EQ(epson.sample(70000).counter, 70000u - 65536u);
}

// Every preset's frame layout has a rate_z field: a three-axis recording's z reaches the bytes
// and decodes back; a two-axis recording sends 0 there. Every frame is "all OK" in each of the
// layout's status fields (the STIM300 datagrams have up to six), and a layout with several
// temperature fields gives back the recording's temperature (their mean).
TEST(RecordingFrames, ZOfAThreeAxisRecordingDecodesFromEveryPresetsBytes) {
  const protocol::Recording xyz = simulated(50);
  ASSERT_TRUE(xyz.has_z);
  const protocol::Recording xy = simulated(50, 7, "paper");
  ASSERT_FALSE(xy.has_z);
  for (const std::string_view preset_name : protocol::frame_preset_names()) {
    const std::string name(preset_name);
    const protocol::FrameLayout layout = preset(name);
    ASSERT_NE(layout.field_for(protocol::FrameFieldRole::kRateZ), nullptr) << name;
    for (const protocol::Recording* rec : {&xyz, &xy}) {
      const RecordingFrames f = frames_of(*rec, layout);
      std::vector<std::uint8_t> bytes;
      EXPECT_EQ(f.append(0, 100, bytes), 0u) << name;  // twice over the recording
      SCOPED_TRACE(std::string(name) + (rec->has_z ? " xyz" : " xy"));
      expect_frames(layout, *rec, bytes, 100);
    }
    // The z values decoded are the gyro's z, not a copy of x or y: about -20 deg/s, mostly
    // different (the quantised rates of two axes coincide now and then).
    protocol::FrameDecoder decoder(layout);
    std::vector<std::uint8_t> bytes;
    (void)frames_of(xyz, layout).append(0, 50, bytes);
    std::size_t different = 0;
    std::size_t ok = 0;
    double sum_z = 0.0;
    std::size_t k = 0;
    decoder.feed(std::span<const std::uint8_t>(bytes), [&](const protocol::GyroSample& s) {
      sum_z += s.rate_z_dps;
      ok += s.status_ok ? 1 : 0;
      if (s.has_temp && layout.fields_for(protocol::FrameFieldRole::kTemperature).size() > 1) {
        EXPECT_NEAR(s.temp_degC, xyz.temp_degC[k], 1.0 / 256) << name << " " << k;
      }
      ++k;
      if (s.rate_z_dps != s.rate_x_dps && s.rate_z_dps != s.rate_y_dps) ++different;
    });
    EXPECT_GE(different, 30u) << name;
    EXPECT_EQ(ok, 50u) << name;
    EXPECT_NEAR(sum_z / 50.0, -20.0, 0.1) << name;
  }
}

// A layout without rate_z (a declared two-axis layout) leaves z out.
TEST(RecordingFrames, ALayoutWithoutRateZLeavesZOut) {
  protocol::FrameLayout layout = protocol::kvh_dsp1760_layout();
  layout.name = "kvh_without_z";
  for (protocol::FrameField& field : layout.fields) {
    if (field.role == protocol::FrameFieldRole::kRateZ)
      field.role = protocol::FrameFieldRole::kOther;
  }
  const protocol::Recording rec = simulated(4);
  const RecordingFrames f = frames_of(rec, layout);
  EXPECT_FALSE(f.sample(1).has_rate_z);
  EXPECT_EQ(f.sample(1).rate_z_dps, 0.0);
  std::vector<std::uint8_t> bytes;
  (void)f.append(0, 8, bytes);
  expect_frames(layout, rec, bytes, 8);
}

TEST(RecordingFrames, StatusIsEachPresetsAllOk) {
  EXPECT_EQ(ok_status_for_layout(protocol::stim300_rate_layout()), 0u);
  EXPECT_EQ(ok_status_for_layout(protocol::kvh_dsp1760_layout()), 0x3u);         // axes X, Y valid
  EXPECT_EQ(ok_status_for_layout(protocol::epson_g370pdf1_burst_layout()), 0u);  // EA clear
  for (const auto& layout : {protocol::stim300_rate_layout(), protocol::kvh_dsp1760_layout(),
                             protocol::epson_g370pdf1_burst_layout()}) {
    EXPECT_TRUE(layout.field_for(protocol::FrameFieldRole::kStatus)
                    ->status_ok(ok_status_for_layout(layout)))
        << layout.name;
  }
  const protocol::Recording rec = simulated(3);
  EXPECT_EQ(frames_of(rec, protocol::kvh_dsp1760_layout()).sample(0).status, 0x3u);
  EXPECT_EQ(frames_of(rec, protocol::epson_g370pdf1_burst_layout()).sample(1).status, 0u);
}

TEST(RecordingFrames, CounterAdvancesByTheFieldsStep) {
  protocol::FrameLayout layout = protocol::stim300_rate_layout();
  layout.name = "stepped";
  for (protocol::FrameField& field : layout.fields) {
    if (field.role == protocol::FrameFieldRole::kCounter) field.counter_step = 4;
  }
  const RecordingFrames f = frames_of(simulated(3), layout);
  EXPECT_EQ(f.sample(1).counter, 4u);
  EXPECT_EQ(f.sample(70).counter, 280u % 256u);
  EXPECT_EQ(f.sample(64).counter, 0u);
}

TEST(RecordingFrames, AppendWritesWhatTheEncoderMakes) {
  const protocol::Recording rec = simulated(4);
  const protocol::FrameLayout layout = protocol::kvh_dsp1760_layout();
  const RecordingFrames f = frames_of(rec, layout);
  std::vector<std::uint8_t> bytes{0xAA};
  EXPECT_EQ(f.append(6, 3, bytes), 0u);
  ASSERT_EQ(bytes.size(), 1u + 3u * 36u);
  const protocol::FrameEncoder encoder(layout);
  for (std::size_t j = 0; j < 3; ++j) {
    std::vector<std::uint8_t> one;
    encoder.append(f.sample(6 + j), one);
    EXPECT_TRUE(std::equal(one.begin(), one.end(), bytes.begin() + 1 + 36 * j)) << j;
  }
}

TEST(RecordingFrames, CountsClampedFrames) {
  protocol::Recording rec = simulated(3);
  rec.raw_x_dps[1] = 5000.0;  // beyond the STIM300's +-512 deg/s
  const RecordingFrames f = frames_of(rec, protocol::stim300_rate_layout());
  std::vector<std::uint8_t> bytes;
  EXPECT_EQ(f.append(0, 6, bytes), 2u);  // frames 1 and 4
}

TEST(RecordingFrames, RefusesAnEmptyRecordingAndABadLayout) {
  auto empty = RecordingFrames::make(protocol::Recording{}, protocol::stim300_rate_layout());
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().where, "recording");
  protocol::FrameLayout bad = protocol::stim300_rate_layout();
  bad.length = 0;
  auto refused = RecordingFrames::make(simulated(2), bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().where, "frame layout 'stim300_rate'");
}

// ---- frame_pacing ----------------------------------------------------------------------------

TEST(PacingSchedule, DueTimesAreAbsoluteWithoutDrift) {
  const Nanoseconds start = 123'456'789ns;
  const PacingSchedule s(2000.0, start, 250ms);
  EXPECT_EQ(s.due_time(0), start);
  EXPECT_EQ(s.due_time(1), start + 500us);
  EXPECT_EQ(s.due_time(7'200'000), start + 3600s);  // one hour of a 2 kHz gyro
  const PacingSchedule third(3.0, start, 250ms);    // a period of 333 333 333.3 ns
  EXPECT_EQ(third.due_time(1), start + 333'333'333ns);
  EXPECT_EQ(third.due_time(2), start + 666'666'667ns);
  EXPECT_EQ(third.due_time(3), start + 1s);
  EXPECT_EQ(third.due_time(3 * 86'400), start + 86'400s);
}

TEST(PacingSchedule, FramesDueAgreesWithDueTimes) {
  for (const double rate : {3.0, 997.0, 2000.0, 48'000.0}) {
    const PacingSchedule s(rate, 5s, 250ms);
    EXPECT_EQ(s.frames_due(4s), 0u);
    for (std::uint64_t k = 0; k < 5000; k += 7) {
      EXPECT_EQ(s.frames_due(s.due_time(k)), k + 1) << rate << " Hz, frame " << k;
      if (k > 0) {
        EXPECT_EQ(s.frames_due(s.due_time(k) - 1ns), k) << rate << " Hz, frame " << k;
      }
    }
  }
}

TEST(PacingSchedule, WakesForTheNextFrameButNotTooOften) {
  const PacingSchedule s(100.0, 0ns, 250ms);  // 10 ms period
  EXPECT_EQ(s.wake_time(3, 25ms, 1ms), 30ms);
  const PacingSchedule fast(10'000.0, 0ns, 250ms);  // 0.1 ms period
  EXPECT_EQ(fast.wake_time(11, 1ms, 1ms), 2ms);
}

TEST(PacingSchedule, RebasesOnlyWhenLaterThanTheMaximumLag) {
  PacingSchedule s(100.0, 0ns, 250ms);
  EXPECT_FALSE(s.rebase_if_late(10, 100ms + 250ms));  // exactly the maximum lag: kept
  EXPECT_EQ(s.due_time(10), 100ms);
  EXPECT_TRUE(s.rebase_if_late(10, 2s));
  EXPECT_EQ(s.due_time(10), 2s);
  EXPECT_EQ(s.due_time(11), 2s + 10ms);
  EXPECT_EQ(s.frames_due(2s + 15ms), 12u);
}

// ---- stream_loop with a fake clock and output -------------------------------------------------

class FakeClock final : public StreamClock {
 public:
  Nanoseconds now() override { return now_; }
  void sleep_until(Nanoseconds t) override {
    ++sleeps;
    now_ = std::max(now_, t);
  }
  void advance(Nanoseconds d) { now_ += d; }

  int sleeps = 0;

 private:
  Nanoseconds now_ = 1000s;
};

class FakeOutput final : public StreamOutput {
 public:
  explicit FakeOutput(FakeClock& clock) : clock_(clock) {}

  Expected<WriteProgress> write_all(std::span<const std::uint8_t> bytes) override {
    if (fail_on_write == static_cast<int>(writes.size())) {
      return Error{"fake", "the device went away"};
    }
    writes.push_back({clock_.now(), bytes.size()});
    std::size_t n = bytes.size();
    bool stopped = false;
    if (stop_after_bytes && all.size() + n >= *stop_after_bytes) {
      n = *stop_after_bytes - all.size();
      stop.store(true);
      stopped = true;
    }
    all.insert(all.end(), bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
    if (stall_on_write == static_cast<int>(writes.size())) clock_.advance(stall);
    return WriteProgress{n, stopped};
  }
  Expected<DrainEnd> finish() override {
    ++finishes;
    return DrainEnd::kDrained;
  }

  struct Write {
    Nanoseconds at;
    std::size_t bytes;
  };
  std::vector<Write> writes;
  std::vector<std::uint8_t> all;
  int finishes = 0;
  int stall_on_write = -1;  // after this many writes, the clock jumps by `stall`
  Nanoseconds stall{0};
  int fail_on_write = -1;
  std::optional<std::size_t> stop_after_bytes;  // take this many bytes in all, then stop
  std::atomic<bool> stop{false};

 private:
  FakeClock& clock_;
};

TEST(StreamLoop, AsFastAsPossibleInBatchesAndThenFinishes) {
  const protocol::Recording rec = simulated(1000);
  const RecordingFrames f = frames_of(rec, protocol::stim300_rate_layout());
  FakeClock clock;
  FakeOutput out(clock);
  StreamLoopOptions options;  // no rate: not paced
  auto totals = stream_frames(f, out, clock, options, nullptr);
  ASSERT_TRUE(totals.ok()) << totals.error().message();
  EXPECT_EQ(totals.value().frames, 1000u);
  EXPECT_EQ(totals.value().bytes, 18'000u);
  EXPECT_FALSE(totals.value().stopped);
  EXPECT_EQ(clock.sleeps, 0);
  ASSERT_EQ(out.writes.size(), 2u);
  EXPECT_EQ(out.writes[0].bytes, 16384u / 18u * 18u);  // 910 frames in the first batch
  EXPECT_EQ(out.finishes, 1);
  expect_frames(protocol::stim300_rate_layout(), rec, out.all, 1000);
}

TEST(StreamLoop, PacedFramesGoOutWhenDueAFewPerWakeUp) {
  const protocol::Recording rec = simulated(101);
  const RecordingFrames f = frames_of(rec, protocol::stim300_rate_layout());
  FakeClock clock;
  const Nanoseconds start = clock.now();
  FakeOutput out(clock);
  StreamLoopOptions options;
  options.rate_hz = 2000.0;  // 0.5 ms period; min_wake_interval 1 ms: about 2 frames per write
  auto totals = stream_frames(f, out, clock, options, nullptr);
  ASSERT_TRUE(totals.ok()) << totals.error().message();
  EXPECT_EQ(totals.value().frames, 101u);
  EXPECT_EQ(totals.value().rebases, 0u);
  std::uint64_t k = 0;
  for (const FakeOutput::Write& w : out.writes) {
    // The first frame of a write is due, and none of the write was due more than a wake-up ago.
    EXPECT_GE(w.at, start + k * 500us) << "frame " << k;
    k += w.bytes / 18;
    EXPECT_LE(w.at, start + (k - 1) * 500us + 1ms) << "frame " << k - 1;
    EXPECT_LE(w.bytes / 18, 3u);
  }
  EXPECT_EQ(k, 101u);
  EXPECT_EQ(totals.value().elapsed, 50ms);  // frame 100 at 50 ms: no drift
  expect_frames(protocol::stim300_rate_layout(), rec, out.all, 101);
}

TEST(StreamLoop, SlowRateSendsOneFrameExactlyWhenDue) {
  const RecordingFrames f = frames_of(simulated(20), protocol::kvh_dsp1760_layout());
  FakeClock clock;
  const Nanoseconds start = clock.now();
  FakeOutput out(clock);
  StreamLoopOptions options;
  options.rate_hz = 3.0;
  ASSERT_TRUE(stream_frames(f, out, clock, options, nullptr).ok());
  ASSERT_EQ(out.writes.size(), 20u);
  const PacingSchedule expected(3.0, start, 250ms);
  for (std::size_t k = 0; k < 20; ++k) {
    EXPECT_EQ(out.writes[k].at, expected.due_time(k)) << k;
    EXPECT_EQ(out.writes[k].bytes, 36u);
  }
}

TEST(StreamLoop, AStalledOutputRestartsTheScheduleInsteadOfBursting) {
  const protocol::Recording rec = simulated(30);
  const RecordingFrames f = frames_of(rec, protocol::stim300_rate_layout());
  FakeClock clock;
  FakeOutput out(clock);
  out.stall_on_write = 10;  // the 10th write (frame 9) blocks for 2 s
  out.stall = 2s;
  StreamLoopOptions options;
  options.rate_hz = 100.0;
  auto totals = stream_frames(f, out, clock, options, nullptr);
  ASSERT_TRUE(totals.ok()) << totals.error().message();
  EXPECT_EQ(totals.value().frames, 30u);
  EXPECT_EQ(totals.value().rebases, 1u);
  ASSERT_EQ(out.writes.size(), 30u);  // one frame per write: no catch-up burst
  const Nanoseconds resumed = out.writes[10].at;
  EXPECT_EQ(resumed, out.writes[9].at + 2s);
  for (std::size_t k = 10; k < 30; ++k) {
    EXPECT_EQ(out.writes[k].at, resumed + (k - 10) * 10ms) << k;
  }
  expect_frames(protocol::stim300_rate_layout(), rec, out.all, 30);
}

TEST(StreamLoop, RepeatLoopsOverTheRecordingUntilStopped) {
  const protocol::Recording rec = simulated(7);
  const protocol::FrameLayout layout = protocol::kvh_dsp1760_layout();
  const RecordingFrames f = frames_of(rec, layout);
  FakeClock clock;
  FakeOutput out(clock);
  out.stop_after_bytes = 1000 * 36 + 10;  // 1000 frames and a piece of the next
  StreamLoopOptions options;
  options.repeat = true;
  options.max_batch_bytes = 36 * 64;
  auto totals = stream_frames(f, out, clock, options, &out.stop);
  ASSERT_TRUE(totals.ok()) << totals.error().message();
  EXPECT_TRUE(totals.value().stopped);
  EXPECT_EQ(totals.value().frames, 1000u);
  EXPECT_EQ(totals.value().bytes, 1000u * 36u + 10u);
  EXPECT_EQ(out.finishes, 0);  // a stop does not wait for a reader
  // The counter goes on over 142 passes (mod 128); the piece of frame 1000 is left out.
  const std::vector<std::uint8_t> whole(out.all.begin(), out.all.begin() + 1000 * 36);
  expect_frames(layout, rec, whole, 1000);
}

TEST(StreamLoop, AStopBeforeTheFirstFrameSendsNothing) {
  const RecordingFrames f = frames_of(simulated(7), protocol::stim300_rate_layout());
  FakeClock clock;
  FakeOutput out(clock);
  out.stop.store(true);
  auto totals = stream_frames(f, out, clock, StreamLoopOptions{}, &out.stop);
  ASSERT_TRUE(totals.ok());
  EXPECT_TRUE(totals.value().stopped);
  EXPECT_EQ(totals.value().frames, 0u);
  EXPECT_TRUE(out.writes.empty());
}

TEST(StreamLoop, AnOutputErrorEndsTheStream) {
  const RecordingFrames f = frames_of(simulated(100), protocol::stim300_rate_layout());
  FakeClock clock;
  FakeOutput out(clock);
  out.fail_on_write = 3;
  StreamLoopOptions options;
  options.max_batch_bytes = 18 * 10;
  auto totals = stream_frames(f, out, clock, options, nullptr);
  ASSERT_FALSE(totals.ok());
  EXPECT_EQ(totals.error().message(), "fake: the device went away");
  EXPECT_EQ(out.finishes, 0);
  options.rate_hz = -1.0;
  EXPECT_FALSE(stream_frames(f, out, clock, options, nullptr).ok());
}

// ---- frame_stream on real pseudo-terminals ---------------------------------------------------

class StreamThroughPty : public ::testing::TestWithParam<const char*> {};

// gyrocal --pty: frames go into a pty created by FrameStream; a reader opens the link, reads the
// slave and decodes every frame. More than the pty holds, so the writer waits for room.
TEST_P(StreamThroughPty, EveryFrameArrivesDecodedAndInOrder) {
  const protocol::FrameLayout layout = preset(GetParam());
  const std::size_t n = 3000;  // 54 to 108 KB: several times what a pty keeps
  const protocol::Recording rec = simulated(n);
  const RecordingFrames f = frames_of(rec, layout);
  const std::string link = temp_path(std::string("link-") + GetParam());
  auto stream = FrameStream::create_pty(link);
  ASSERT_TRUE(stream.ok()) << stream.error().message();
  EXPECT_TRUE(stream.value().is_pty());
  EXPECT_EQ(stream.value().path(), link);

  Expected<StreamTotals> totals = Error{"", "not run"};
  std::thread writer([&] {
    const WaitOptions wait;  // no stop, no timeout: wait for the reader
    FrameStreamOutput output(stream.value(), wait);
    MonotonicClock clock;
    totals = stream_frames(f, output, clock, StreamLoopOptions{}, nullptr);
    stream.value().close();  // after drain(): the reader has every byte; it sees a hangup
  });
  const int fd = ::open(link.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  EXPECT_GE(fd, 0) << link << ": " << std::strerror(errno);
  std::vector<std::uint8_t> bytes;
  if (fd >= 0) {
    bytes = read_until_hangup(fd);
    ::close(fd);
  }
  writer.join();
  ASSERT_TRUE(totals.ok()) << totals.error().message();
  EXPECT_EQ(totals.value().frames, n);
  EXPECT_EQ(totals.value().bytes, n * layout.length);
  EXPECT_FALSE(totals.value().stopped);
  EXPECT_EQ(bytes.size(), n * layout.length);
  expect_frames(layout, rec, bytes, n);
  EXPECT_FALSE(fs::is_symlink(link));
}

INSTANTIATE_TEST_SUITE_P(Presets, StreamThroughPty,
                         ::testing::Values("stim300_rate", "kvh_dsp1760", "epson_g370pdf1_burst"));

TEST(FrameStream, APacedStreamIsReadInFull) {
  const protocol::FrameLayout layout = protocol::stim300_rate_layout();
  const protocol::Recording rec = simulated(400);
  const RecordingFrames f = frames_of(rec, layout);
  auto stream = FrameStream::create_pty("");
  ASSERT_TRUE(stream.ok()) << stream.error().message();
  const std::string slave = stream.value().slave_path();
  EXPECT_EQ(stream.value().path(), slave);
  // 7 200 bytes, which the pty keeps even before the reader opens the slave; the stream then
  // waits in drain() until the reader has them all.
  Expected<StreamTotals> totals = Error{"", "not run"};
  std::thread writer([&] {
    const WaitOptions wait;
    FrameStreamOutput output(stream.value(), wait);
    MonotonicClock clock;
    StreamLoopOptions options;
    options.rate_hz = 4000.0;
    totals = stream_frames(f, output, clock, options, nullptr);
    stream.value().close();
  });
  const int fd = ::open(slave.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  ASSERT_GE(fd, 0) << slave << ": " << std::strerror(errno);
  const std::vector<std::uint8_t> bytes = read_until_hangup(fd);
  ::close(fd);
  writer.join();
  ASSERT_TRUE(totals.ok()) << totals.error().message();
  EXPECT_EQ(totals.value().frames, 400u);
  expect_frames(layout, rec, bytes, 400);
}

// gyrocal --stream: the device is the slave of a pty the test made; the test reads the master.
TEST(FrameStream, StreamsIntoAnExistingTty) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  ASSERT_GE(master, 0) << std::strerror(errno);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  std::array<char, 128> name{};
  ASSERT_EQ(::ptsname_r(master, name.data(), name.size()), 0);
  termios t{};
  ASSERT_EQ(::tcgetattr(master, &t), 0);
  ::cfmakeraw(&t);
  ASSERT_EQ(::tcsetattr(master, TCSANOW, &t), 0);
  ASSERT_EQ(::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK), 0);

  const protocol::FrameLayout layout = protocol::epson_g370pdf1_burst_layout();
  const std::size_t n = 4000;  // 88 KB
  const protocol::Recording rec = simulated(n, 11);
  const RecordingFrames f = frames_of(rec, layout);
  auto stream = FrameStream::open_tty(name.data(), 921'600);
  ASSERT_TRUE(stream.ok()) << stream.error().message();
  EXPECT_FALSE(stream.value().is_pty());
  EXPECT_EQ(stream.value().path(), name.data());
  termios applied{};
  ASSERT_EQ(::tcgetattr(stream.value().fd(), &applied), 0);
  EXPECT_EQ(::cfgetospeed(&applied), B921600);
  EXPECT_EQ(applied.c_lflag & (ICANON | ECHO | ISIG), 0u);
  EXPECT_EQ(applied.c_oflag & OPOST, 0u);

  Expected<StreamTotals> totals = Error{"", "not run"};
  std::thread writer([&] {
    const WaitOptions wait;
    FrameStreamOutput output(stream.value(), wait);
    MonotonicClock clock;
    totals = stream_frames(f, output, clock, StreamLoopOptions{}, nullptr);
    stream.value().close();  // the master then reads the rest, then EIO with POLLHUP
  });
  const std::vector<std::uint8_t> bytes = read_until_hangup(master);
  writer.join();
  ::close(master);
  ASSERT_TRUE(totals.ok()) << totals.error().message();
  EXPECT_EQ(totals.value().frames, n);
  expect_frames(layout, rec, bytes, n);
}

TEST(FrameStream, PtyLinkIsCreatedReplacedAndRemoved) {
  const std::string link = temp_path("link");
  fs::remove(link);
  std::error_code ec;
  fs::create_symlink("/nonexistent/old-pty", link, ec);  // an older link: replaced
  ASSERT_FALSE(ec) << ec.message();
  {
    auto stream = FrameStream::create_pty(link);
    ASSERT_TRUE(stream.ok()) << stream.error().message();
    EXPECT_THAT(stream.value().slave_path(), ::testing::StartsWith("/dev/pts/"));
    EXPECT_TRUE(fs::is_symlink(link));
    EXPECT_EQ(link_target(link), stream.value().slave_path());
    FrameStream moved = std::move(stream).value();  // the link moves with the ownership
    EXPECT_TRUE(fs::is_symlink(link));
  }
  EXPECT_FALSE(fs::is_symlink(link));
  EXPECT_FALSE(fs::exists(fs::symlink_status(link)));
}

TEST(FrameStream, ALinkTakenOverByANewerPtyIsLeftAlone) {
  const std::string link = temp_path("takeover");
  fs::remove(link);
  auto first = FrameStream::create_pty(link);
  ASSERT_TRUE(first.ok()) << first.error().message();
  auto second = FrameStream::create_pty(link);
  ASSERT_TRUE(second.ok()) << second.error().message();
  first.value().close();
  EXPECT_EQ(link_target(link), second.value().slave_path());
  second.value().close();
  EXPECT_FALSE(fs::exists(fs::symlink_status(link)));
}

TEST(FrameStream, RefusesToReplaceAFileThatIsNoLink) {
  const std::string path = temp_path("regular");
  std::ofstream(path) << "keep me\n";
  auto stream = FrameStream::create_pty(path);
  ASSERT_FALSE(stream.ok());
  EXPECT_EQ(stream.error().where, path);
  EXPECT_THAT(stream.error().what, HasSubstr("not a symbolic link"));
  std::ifstream in(path);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "keep me");
  fs::remove(path);
}

TEST(FrameStream, AMissingOrUnwritableDeviceGetsAClearError) {
  const std::string missing = temp_path("missing") + "/ttyUSB9";
  auto s = FrameStream::open_tty(missing, 921'600);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().where, missing);
  EXPECT_THAT(s.error().what, HasSubstr("open(O_WRONLY | O_NOCTTY | O_CLOEXEC"));
  EXPECT_THAT(s.error().what, HasSubstr("No such file or directory (ENOENT)"));
  EXPECT_FALSE(fs::exists(missing));  // nothing created

  const std::string dir = temp_path("dir");
  fs::create_directories(dir);
  s = FrameStream::open_tty(dir, 921'600);  // root may write anything, but not a directory
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().where, dir);
  EXPECT_THAT(s.error().what, HasSubstr("(EISDIR)"));
  fs::remove(dir);

  const std::string file = temp_path("file");
  std::ofstream(file) << "not a tty";
  s = FrameStream::open_tty(file, 921'600);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error().message(), HasSubstr(file + ": tcgetattr failed"));
  EXPECT_THAT(s.error().what, HasSubstr("(ENOTTY): not a terminal"));
  fs::remove(file);

  s = FrameStream::open_tty("/dev/null", 1'234'567);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error().what, HasSubstr("1234567 is not a standard termios rate"));
}

TEST(FrameStream, StandardRatesOnly) {
  EXPECT_EQ(termios_speed(921'600), B921600);
  EXPECT_EQ(termios_speed(115'200), B115200);
  EXPECT_EQ(termios_speed(4'000'000), B4000000);
  EXPECT_FALSE(termios_speed(0).has_value());
  EXPECT_FALSE(termios_speed(1'843'200).has_value());  // a STIM300 rate, but no B constant
}

// Nobody reads: the writer waits (it does not give up), and a stop flag ends the wait.
TEST(FrameStream, AStopEndsTheWaitForAReader) {
  auto stream = FrameStream::create_pty("");
  ASSERT_TRUE(stream.ok()) << stream.error().message();
  const std::vector<std::uint8_t> bytes(1 << 20, 0x55);  // far more than a pty keeps
  std::atomic<bool> stop{false};
  Expected<WriteProgress> progress = Error{"", "not run"};
  std::thread writer([&] {
    WaitOptions wait;
    wait.stop = &stop;
    progress = stream.value().write_all(bytes, wait);
  });
  // The stop comes once the pty is full (no POLLOUT on the master), so the writer is waiting
  // for room: a stop set before its first write would not show that it ends the wait.
  const auto full_by = std::chrono::steady_clock::now() + std::chrono::milliseconds(kHangGuardMs);
  bool full = false;
  while (!full && std::chrono::steady_clock::now() < full_by) {
    pollfd p{stream.value().fd(), POLLOUT, 0};
    full = ::poll(&p, 1, 0) == 0;
    if (!full) std::this_thread::sleep_for(1ms);
  }
  EXPECT_TRUE(full) << "the writer did not fill the pty within " << kHangGuardMs << " ms";
  stop.store(true);
  writer.join();
  ASSERT_TRUE(progress.ok()) << progress.error().message();
  EXPECT_TRUE(progress.value().stopped);
  EXPECT_GT(progress.value().bytes_written, 0u);
  EXPECT_LT(progress.value().bytes_written, bytes.size());
}

TEST(FrameStream, AReaderTimeoutGivesUpWithTheLinkInTheMessage) {
  const std::string link = temp_path("timeout");
  fs::remove(link);
  auto stream = FrameStream::create_pty(link);
  ASSERT_TRUE(stream.ok()) << stream.error().message();
  WaitOptions wait;
  wait.stall_timeout = 200ms;
  const std::vector<std::uint8_t> bytes(1 << 20, 0x55);
  auto progress = stream.value().write_all(bytes, wait);
  ASSERT_FALSE(progress.ok());
  EXPECT_EQ(progress.error().where, link);
  EXPECT_THAT(progress.error().what, HasSubstr("no byte taken for 0.2 s"));

  auto small = FrameStream::create_pty("");
  ASSERT_TRUE(small.ok());
  ASSERT_TRUE(small.value().write_all(std::vector<std::uint8_t>(100, 1), wait).ok());
  auto drained = small.value().drain(wait);  // written, kept, but never read
  ASSERT_FALSE(drained.ok());
  EXPECT_THAT(drained.error().what, HasSubstr("the reader took no byte for 0.2 s"));
}

TEST(FrameStream, AClosedStreamReportsEbadf) {
  auto stream = FrameStream::create_pty("");
  ASSERT_TRUE(stream.ok());
  FrameStream s = std::move(stream).value();
  s.close();
  EXPECT_EQ(s.fd(), -1);
  auto w = s.write_all(std::vector<std::uint8_t>(3, 0), WaitOptions{});
  ASSERT_FALSE(w.ok());
  EXPECT_THAT(w.error().what, HasSubstr("EBADF"));
}

}  // namespace
}  // namespace gyrogate::calib
