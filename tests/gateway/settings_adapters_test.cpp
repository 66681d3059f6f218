// The option adapters: which setting feeds which component option (values, not defaults).
#include "gateway/settings_adapters.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace gyrogate::gateway {
namespace {

TEST(SettingsAdaptersTest, SerialOptionsTakeTheLineAndKeepPendingInput) {
  config::SerialLineSettings s;
  s.device = "/dev/ttyS7";
  s.baud = 460800;
  s.stop_bits = 2;
  const SerialOptions o = serial_options(s, 3);
  EXPECT_EQ(o.path, "/dev/ttyS7");
  EXPECT_EQ(o.baud, 460800U);
  EXPECT_EQ(o.stop_bits, StopBits::kTwo);
  EXPECT_EQ(o.read_timeout_ds, 3);
  EXPECT_FALSE(o.discard_pending_input);
  s.stop_bits = 1;
  EXPECT_EQ(serial_options(s, 1).stop_bits, StopBits::kOne);
}

TEST(SettingsAdaptersTest, DataPathOptionsFollowTheSettings) {
  config::Settings s;
  s.can.mode = config::CanTxMode::kDecimated;
  s.can.decimation = 4;
  s.can.z_frame = false;
  s.can.inhibit_time_100us = 25;
  s.model.compensation = false;
  s.model.bias_trim_x_dps = 0.5;
  s.model.bias_trim_y_dps = -0.25;
  s.model.bias_trim_z_dps = 0.125;
  const DataPathOptions o = data_path_options(s);
  EXPECT_EQ(o.mode, config::CanTxMode::kDecimated);
  EXPECT_EQ(o.decimation, 4U);
  EXPECT_FALSE(o.z_frame);
  EXPECT_EQ(o.inhibit_time_us.count(), 2500);
  EXPECT_FALSE(o.compensation);
  EXPECT_EQ(o.bias_trim_x_dps, 0.5);
  EXPECT_EQ(o.bias_trim_y_dps, -0.25);
  EXPECT_EQ(o.bias_trim_z_dps, 0.125);
  EXPECT_TRUE(o.fault_bit_from_path);
  EXPECT_EQ(o.frame, config::resolved_frame_layout(s.frame));
  EXPECT_TRUE(DataPath::check_options(o));
}

TEST(SettingsAdaptersTest, CanopenOptionsFollowTheSettings) {
  config::Settings s;
  s.can.heartbeat_id = 0x720;
  s.can.start_operational = false;
  const CanopenNodeOptions o = canopen_options(s);
  EXPECT_EQ(o.heartbeat_id, 0x720U);
  EXPECT_FALSE(o.start_operational);
  EXPECT_EQ(o.objects.node_id, s.can.node_id);
}

TEST(SettingsAdaptersTest, RecordSampleClockNeedsARateAndACounter) {
  config::Settings s;
  protocol::FrameLayout frame = config::resolved_frame_layout(s.frame);
  EXPECT_FALSE(record_sample_clock(s, frame));  // no rate set
  s.record.sample_rate_hz = 2000.0;
  std::optional<SampleClock> clock = record_sample_clock(s, frame);
  ASSERT_TRUE(clock);
  const double t0 = clock->time_s(10);
  EXPECT_NEAR(clock->time_s(12) - t0, 2.0 / 2000.0, 1e-12);
  std::erase_if(frame.fields, [](const protocol::FrameField& f) {
    return f.role == protocol::FrameFieldRole::kCounter;
  });
  EXPECT_FALSE(record_sample_clock(s, frame));  // no counter
}

}  // namespace
}  // namespace gyrogate::gateway
