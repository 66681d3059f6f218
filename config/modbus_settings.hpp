// The Modbus face's view of the settings: the holding-register values the settings give, the
// settings a validated holding-register write gives, and the parsed TCP allow-list.
//
// Holding register <-> setting:
//   compensation        model.compensation (0/1)
//   can_mode            can.mode (0 every_sample, 1 decimated, 2 averaged, 3 sync)
//   decimation, aux_period_ms, heartbeat_period_ms, extended_ids, rate_id, z_frame, rate_z_id,
//   aux_id,
//   heartbeat_id, error_id, sync_id
//                       can.<same name>
//   word_order          modbus.word_order
//   unit_id             modbus.unit_id
//   bias_trim_x_dps, bias_trim_y_dps, bias_trim_z_dps
//                       model.bias_trim_{x,y,z}_dps: the register holds
//                       round(dps * 10000) (steps of 1e-4 deg/s, half away from zero), the
//                       setting register / 10000 (so 0.0123 stays 0.0123 in the TOML file)
//   node_id             can.node_id; the CAN ids the same write leaves unchanged that are the
//                       previous node's CANopen defaults follow it (config::set_node_id)
// Settings that have no register (serial, frame, model path, CAN interface, fd,
// the Modbus server's own addresses and ports, record, log) are kept as they are.
//
// Pure functions of their arguments; callable from any thread.
#pragma once

#include <vector>

#include "base/expected.hpp"
#include "config/ipv4_network.hpp"
#include "config/settings.hpp"
#include "protocol/modbus_register_map.hpp"

namespace gyrogate::config {

// The holding-register values of `settings`. Precondition: validate_settings(settings) is Done
// (then every value fits its register and the result passes
// protocol::validate_holding_values()).
[[nodiscard]] protocol::ModbusHoldingValues holding_values_from_settings(const Settings& settings);

// `settings` with the values of the holding registers, validated with validate_settings(): the
// Error of a value the settings refuse (for example a can_mode beyond 3 given directly, or a
// bias that fails model.bias_trim_*), with the settings' key in `where`. For values that
// passed protocol::validate_holding_write() from settings that passed validate_settings() it
// always succeeds (the register rules are the settings' rules).
[[nodiscard]] Expected<Settings> settings_with_holding(const Settings& settings,
                                                       const protocol::ModbusHoldingValues& values);

// modbus.allow parsed, in order. An Error names the entry ("modbus.allow[2]") and the rule;
// after validate_settings() it cannot fail. An empty list allows every client
// (ipv4_allowed()).
[[nodiscard]] Expected<std::vector<Ipv4Network>> modbus_allow_list(const ModbusSettings& modbus);

}  // namespace gyrogate::config
