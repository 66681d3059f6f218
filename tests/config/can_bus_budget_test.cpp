#include "config/can_bus_budget.hpp"

#include <string>

#include <gtest/gtest.h>

namespace gyrogate::config {
namespace {

// The default settings: stim300_rate (three axes), every sample at 2 kHz, the z frame, aux
// every 100 ms, heartbeat (and diagnostic) every second.
Settings defaults() { return Settings{}; }

double frames_of(const BusBudget& b, std::string_view name) {
  for (const protocol::CanTrafficItem& t : b.traffic) {
    if (t.name == name) return t.frames_per_s;
  }
  return -1.0;
}

TEST(CanBusBudget, DefaultIsFourThousandRateFramesASecond) {
  const BusBudget b = evaluate_bus_budget(defaults(), CanBitrates{1'000'000, 0});
  EXPECT_DOUBLE_EQ(frames_of(b, "rate"), 2000.0);
  EXPECT_DOUBLE_EQ(frames_of(b, "rate_z"), 2000.0);
  EXPECT_DOUBLE_EQ(frames_of(b, "aux"), 10.0);
  EXPECT_DOUBLE_EQ(frames_of(b, "heartbeat"), 1.0);
  EXPECT_DOUBLE_EQ(frames_of(b, "diagnostic"), 1.0);
  EXPECT_DOUBLE_EQ(frames_of(b, "sync"), -1.0);
  EXPECT_DOUBLE_EQ(b.load.frames_per_s, 4012.0);
}

TEST(CanBusBudget, RefusesTheDefaultOn500kAndAcceptsItOn1M) {
  const BusBudget slow = evaluate_bus_budget(defaults(), CanBitrates{500'000, 0});
  EXPECT_EQ(slow.verdict, BusBudgetVerdict::kRefused);
  EXPECT_GT(slow.load.load, 1.08);  // 4000 x 135 bits alone are 108 %
  EXPECT_NE(slow.summary.find("refused"), std::string::npos) << slow.summary;
  EXPECT_NE(slow.summary.find("500000 bit/s (the kernel)"), std::string::npos) << slow.summary;
  const BusBudget fast = evaluate_bus_budget(defaults(), CanBitrates{1'000'000, 0});
  EXPECT_EQ(fast.verdict, BusBudgetVerdict::kHigh);  // 54 %: accepted, with a warning
  // 4000 x 135 + 10 x 135 (aux) + 65 (heartbeat) + 135 (diagnostic) bits a second.
  EXPECT_DOUBLE_EQ(fast.load.load, 0.54155);
  EXPECT_EQ(fast.load_permille(), 542);
}

TEST(CanBusBudget, ASettingForcesALoadAbove90Percent) {
  Settings s = defaults();
  s.can.allow_bus_load_over_90_percent = true;
  EXPECT_EQ(evaluate_bus_budget(s, CanBitrates{500'000, 0}).verdict, BusBudgetVerdict::kForced);
}

TEST(CanBusBudget, DecimationAndNoZFrameLowerTheLoad) {
  Settings s = defaults();
  s.can.mode = CanTxMode::kDecimated;
  s.can.decimation = 4;
  BusBudget b = evaluate_bus_budget(s, CanBitrates{500'000, 0});
  EXPECT_DOUBLE_EQ(frames_of(b, "rate"), 500.0);
  EXPECT_DOUBLE_EQ(frames_of(b, "rate_z"), 500.0);
  EXPECT_EQ(b.verdict, BusBudgetVerdict::kOk);  // 1012 frames, at most 27 %
  s.can.mode = CanTxMode::kEverySample;
  s.can.z_frame = false;
  b = evaluate_bus_budget(s, CanBitrates{500'000, 0});
  EXPECT_DOUBLE_EQ(frames_of(b, "rate_z"), -1.0);
  EXPECT_NEAR(b.load.load, 0.5435, 0.001);  // 2000 x 135 bits and the rest on 500 kbit/s
  EXPECT_EQ(b.verdict, BusBudgetVerdict::kHigh);
}

TEST(CanBusBudget, SyncModeCountsTheSyncFramesAndOneAnswerEach) {
  Settings s = defaults();
  s.can.mode = CanTxMode::kSync;
  s.can.sync_rate_hz = 500;
  const BusBudget b = evaluate_bus_budget(s, CanBitrates{500'000, 0});
  EXPECT_DOUBLE_EQ(frames_of(b, "sync"), 500.0);
  EXPECT_DOUBLE_EQ(frames_of(b, "rate"), 500.0);
  EXPECT_DOUBLE_EQ(frames_of(b, "rate_z"), 500.0);
  EXPECT_DOUBLE_EQ(frames_of(b, "aux"), 500.0);  // the aux frame follows each SYNC answer
}

TEST(CanBusBudget, ExtendedIdsCostMoreBits) {
  Settings s = defaults();
  s.can.extended_ids = true;
  const BusBudget b = evaluate_bus_budget(s, CanBitrates{1'000'000, 0});
  EXPECT_NEAR(b.load.load, 4000 * 160e-6, 0.01);
}

TEST(CanBusBudget, BitrateFromTheKernelThenTheSettingThenUnknown) {
  Settings s = defaults();
  EXPECT_EQ(evaluate_bus_budget(s, std::nullopt).verdict, BusBudgetVerdict::kUnknownBitrate);
  EXPECT_EQ(evaluate_bus_budget(s, CanBitrates{}).bitrate_source, "unknown");
  EXPECT_EQ(evaluate_bus_budget(s, std::nullopt).load_permille(), 0);
  s.can.bitrate_bps = 500'000;
  const BusBudget from_setting = evaluate_bus_budget(s, std::nullopt);
  EXPECT_EQ(from_setting.bitrate_source, "can.bitrate_bps");
  EXPECT_EQ(from_setting.verdict, BusBudgetVerdict::kRefused);
  const BusBudget from_kernel = evaluate_bus_budget(s, CanBitrates{1'000'000, 0});
  EXPECT_EQ(from_kernel.bitrate_source, "the kernel");
  EXPECT_EQ(from_kernel.bitrates.nominal_bps, 1'000'000U);
}

TEST(CanBusBudget, FdFramesWithoutBitRateSwitchCostMoreBitsThanClassic) {
  Settings s = defaults();
  s.can.fd = true;
  const BusBudget b = evaluate_bus_budget(s, CanBitrates{1'000'000, 4'000'000});
  // 8-byte FD frames at the nominal rate (the gateway sends no BRS): 34 + 113 = 147 bits.
  EXPECT_NEAR(b.load.load, 4000 * 147e-6, 0.01);
}

}  // namespace
}  // namespace gyrogate::config
