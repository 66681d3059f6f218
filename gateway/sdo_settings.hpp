// What an accepted SDO download (CanopenEvent::write) changes in the gateway's settings: which
// object feeds which setting, as a pure function (no I/O, no log line, no clock; the control
// thread calls it and applies the result: gateway/gateway_canopen.cpp).
//
//   0x1005 / 0x1014       can.sync_id / can.error_id (config::settings_with_cob_id)
//   0x1011 sub 1 "load"   heartbeat time, transmission type, inhibit time, event timer, bias
//                         capture duration back to their defaults (saved only by a store)
//   0x1800 / 0x1802 sub 2 transmission type: 1-240 mode sync with can.sync_every; 0xFE / 0xFF
//                         from mode sync to every_sample (other modes stay)
//   0x1800 / 0x1802 sub 3 can.inhibit_time_100us
//   0x1801 sub 5          can.aux_period_ms (the aux period restarts)
//   0x1017                can.heartbeat_period_ms (the heartbeat period restarts)
//   0x2100 sub 1          start a bias capture (value 2: then save); sub 3 its duration
// Anything else (0x1010 "store", 0x1003, the PDO values) changes no setting.
#pragma once

#include <optional>
#include <string>

#include "config/settings.hpp"
#include "protocol/canopen_sdo.hpp"

namespace gyrogate::gateway {

struct SdoSettingsChange {
  std::optional<config::Settings> settings;  // to apply (nullopt: the settings stay as they are)
  std::string log;                           // what the change is, for the log (empty: nothing)
  bool restart_aux = false;                  // the aux period starts again now
  bool restart_heartbeat = false;            // the heartbeat period starts again now
  std::optional<bool> start_bias_capture;    // a capture to start (true: save its trims)
};

// `intended`: the settings the change starts from (the running ones with a pending node id);
// `running`: the settings in use (a transmission type that changes nothing is not applied).
[[nodiscard]] SdoSettingsChange sdo_settings_change(const config::Settings& intended,
                                                    const config::Settings& running,
                                                    const protocol::SdoWrite& write);

}  // namespace gyrogate::gateway
