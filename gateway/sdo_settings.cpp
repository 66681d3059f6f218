#include "gateway/sdo_settings.hpp"

#include <spdlog/fmt/fmt.h>

#include "config/canopen_objects.hpp"
#include "protocol/canopen_object_dictionary.hpp"

namespace gyrogate::gateway {

SdoSettingsChange sdo_settings_change(const config::Settings& intended,
                                      const config::Settings& running,
                                      const protocol::SdoWrite& w) {
  SdoSettingsChange c;
  config::Settings next = intended;
  if (w.index == protocol::kOdSyncCobId || w.index == protocol::kOdEmcyCobId) {
    Expected<config::Settings> s = config::settings_with_cob_id(intended, w.index, w.value);
    if (s) {
      c.log = fmt::format("CANopen SDO: {} 0x{:X}",
                          w.index == protocol::kOdSyncCobId ? "SYNC id" : "EMCY id", w.value);
      c.settings = std::move(s).value();
    }
    return c;
  }
  if (w.index == protocol::kOdRestoreDefaults && w.subindex == protocol::kOdStoreAll) {
    // "load": what the dictionary lets a master change back to the defaults, applied now
    // (saved only by a store).
    const config::Settings d;
    next.can.heartbeat_period_ms = d.can.heartbeat_period_ms;
    next.can.mode = d.can.mode;
    next.can.sync_every = d.can.sync_every;
    next.can.inhibit_time_100us = d.can.inhibit_time_100us;
    next.can.aux_period_ms = d.can.aux_period_ms;
    next.model.bias_capture_s = d.model.bias_capture_s;
    c.log =
        "CANopen SDO: defaults restored (heartbeat time, transmission type, inhibit time, event "
        "timer, bias capture duration)";
    c.settings = std::move(next);
    return c;
  }
  if ((w.index == protocol::kOdTpdo1Comm || w.index == protocol::kOdTpdo3Comm) &&
      w.subindex == protocol::kOdTpdoInhibitTime) {
    next.can.inhibit_time_100us = w.value;
    c.log = fmt::format("CANopen SDO: rate TPDO inhibit time {} x 100 us", w.value);
    c.settings = std::move(next);
    return c;
  }
  if (w.index == protocol::kOdTpdo2Comm && w.subindex == protocol::kOdTpdoEventTimer) {
    next.can.aux_period_ms = w.value;
    c.log = fmt::format("CANopen SDO: aux TPDO event timer {} ms", w.value);
    c.settings = std::move(next);
    c.restart_aux = true;
    return c;
  }
  if (w.index == protocol::kOdBiasCapture) {
    if (w.subindex == protocol::kOdBiasCaptureCommand) {
      c.start_bias_capture = w.value == 2;
    } else if (w.subindex == protocol::kOdBiasCaptureDuration) {
      next.model.bias_capture_s = w.value;
      c.settings = std::move(next);
    }
  } else if (w.index == protocol::kOdHeartbeatTime) {
    next.can.heartbeat_period_ms = w.value;
    c.log = fmt::format("CANopen SDO: heartbeat time {} ms", w.value);
    c.settings = std::move(next);
    c.restart_heartbeat = true;
  } else if ((w.index == protocol::kOdTpdo1Comm || w.index == protocol::kOdTpdo3Comm) &&
             w.subindex == 2) {
    if (w.value >= protocol::kTransmissionSync && w.value <= protocol::kTransmissionSyncMax) {
      next.can.mode = config::CanTxMode::kSync;
      next.can.sync_every = w.value;
    } else if (next.can.mode == config::CanTxMode::kSync) {
      next.can.mode = config::CanTxMode::kEverySample;
    }
    c.log = fmt::format("CANopen SDO: rate TPDO transmission type 0x{:02X}: mode {}", w.value,
                        config::to_string(next.can.mode));
    if (next != running) c.settings = std::move(next);
  }
  return c;
}

}  // namespace gyrogate::gateway
