// What an SDO download changes in the settings: each object's setting, the defaults of "load",
// and the writes that change nothing.
#include "gateway/sdo_settings.hpp"

#include <gtest/gtest.h>

#include "protocol/canopen_object_dictionary.hpp"

namespace gyrogate::gateway {
namespace {

protocol::SdoWrite sdo_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value) {
  protocol::SdoWrite w;
  w.index = index;
  w.subindex = sub;
  w.value = value;
  return w;
}

TEST(SdoSettingsTest, HeartbeatTimeSetsThePeriodAndRestartsIt) {
  const config::Settings s;
  const SdoSettingsChange c = sdo_settings_change(s, s, sdo_write(0x1017, 0, 250));
  ASSERT_TRUE(c.settings);
  EXPECT_EQ(c.settings->can.heartbeat_period_ms, 250U);
  EXPECT_TRUE(c.restart_heartbeat);
  EXPECT_FALSE(c.restart_aux);
  EXPECT_EQ(c.log, "CANopen SDO: heartbeat time 250 ms");
}

TEST(SdoSettingsTest, EventTimerSetsTheAuxPeriodAndInhibitTimeTheRateTpdos) {
  const config::Settings s;
  const SdoSettingsChange aux = sdo_settings_change(s, s, sdo_write(0x1801, 5, 40));
  ASSERT_TRUE(aux.settings);
  EXPECT_EQ(aux.settings->can.aux_period_ms, 40U);
  EXPECT_TRUE(aux.restart_aux);
  const SdoSettingsChange inhibit = sdo_settings_change(s, s, sdo_write(0x1802, 3, 7));
  ASSERT_TRUE(inhibit.settings);
  EXPECT_EQ(inhibit.settings->can.inhibit_time_100us, 7U);
}

TEST(SdoSettingsTest, TransmissionTypeSwitchesModeSyncOnAndOff) {
  config::Settings s;
  s.can.mode = config::CanTxMode::kDecimated;
  const SdoSettingsChange on = sdo_settings_change(s, s, sdo_write(0x1800, 2, 4));
  ASSERT_TRUE(on.settings);
  EXPECT_EQ(on.settings->can.mode, config::CanTxMode::kSync);
  EXPECT_EQ(on.settings->can.sync_every, 4U);
  const SdoSettingsChange off =
      sdo_settings_change(*on.settings, *on.settings, sdo_write(0x1800, 2, 0xFF));
  ASSERT_TRUE(off.settings);
  EXPECT_EQ(off.settings->can.mode, config::CanTxMode::kEverySample);
  // 0xFE outside mode sync changes nothing: not applied, still logged.
  const SdoSettingsChange same = sdo_settings_change(s, s, sdo_write(0x1800, 2, 0xFE));
  EXPECT_FALSE(same.settings);
  EXPECT_FALSE(same.log.empty());
}

TEST(SdoSettingsTest, LoadRestoresTheDefaultsOfWhatSdoChanges) {
  config::Settings s;
  s.can.heartbeat_period_ms = 50;
  s.can.aux_period_ms = 10;
  s.model.bias_capture_s = 30;
  s.can.decimation = 7;  // not an SDO object: kept
  const SdoSettingsChange c = sdo_settings_change(s, s, sdo_write(0x1011, 1, 0x64616F6C));
  ASSERT_TRUE(c.settings);
  const config::Settings d;
  EXPECT_EQ(c.settings->can.heartbeat_period_ms, d.can.heartbeat_period_ms);
  EXPECT_EQ(c.settings->can.aux_period_ms, d.can.aux_period_ms);
  EXPECT_EQ(c.settings->model.bias_capture_s, d.model.bias_capture_s);
  EXPECT_EQ(c.settings->can.decimation, 7U);
}

TEST(SdoSettingsTest, BiasCaptureCommandStartsACaptureAndStoreChangesNothing) {
  const config::Settings s;
  const SdoSettingsChange save = sdo_settings_change(s, s, sdo_write(0x2100, 1, 2));
  EXPECT_EQ(save.start_bias_capture, std::optional<bool>(true));
  EXPECT_FALSE(save.settings);
  const SdoSettingsChange plain = sdo_settings_change(s, s, sdo_write(0x2100, 1, 1));
  EXPECT_EQ(plain.start_bias_capture, std::optional<bool>(false));
  const SdoSettingsChange duration = sdo_settings_change(s, s, sdo_write(0x2100, 2, 12));
  ASSERT_TRUE(duration.settings);
  EXPECT_EQ(duration.settings->model.bias_capture_s, 12U);
  const SdoSettingsChange store = sdo_settings_change(s, s, sdo_write(0x1010, 1, 0x65766173));
  EXPECT_FALSE(store.settings);
  EXPECT_FALSE(store.start_bias_capture);
  EXPECT_TRUE(store.log.empty());
}

TEST(SdoSettingsTest, SyncCobIdSetsTheSyncId) {
  const config::Settings s;
  const SdoSettingsChange c = sdo_settings_change(s, s, sdo_write(0x1005, 0, 0x90));
  ASSERT_TRUE(c.settings);
  EXPECT_EQ(c.settings->can.sync_id, 0x90U);
  const SdoSettingsChange refused = sdo_settings_change(s, s, sdo_write(0x1005, 0, 0x40000090));
  EXPECT_FALSE(refused.settings);
}

}  // namespace
}  // namespace gyrogate::gateway
