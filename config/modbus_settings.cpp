#include "config/modbus_settings.hpp"

#include "config/canopen_objects.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace gyrogate::config {
namespace {

using protocol::ModbusHoldingValues;

// The register's CAN mode numbers, in the order the holding register documents them.
constexpr std::array<CanTxMode, 4> kRegisterModes = {CanTxMode::kEverySample, CanTxMode::kDecimated,
                                                     CanTxMode::kAveraged, CanTxMode::kSync};

std::uint8_t mode_register(CanTxMode mode) {
  for (std::size_t i = 0; i < kRegisterModes.size(); ++i) {
    if (kRegisterModes[i] == mode) return static_cast<std::uint8_t>(i);
  }
  return 0;
}

std::int16_t trim_lsb(double dps) {
  const double lsb = std::round(dps * protocol::kModbusBiasTrimLsbPerDps);
  constexpr double kMax = protocol::kModbusInt16Max;
  return static_cast<std::int16_t>(std::clamp(lsb, -kMax, kMax));
}

}  // namespace

ModbusHoldingValues holding_values_from_settings(const Settings& settings) {
  const CanSettings& c = settings.can;
  ModbusHoldingValues v;
  v.compensation = settings.model.compensation;
  v.can_mode = mode_register(c.mode);
  v.decimation = static_cast<std::uint16_t>(c.decimation);
  v.aux_period_ms = static_cast<std::uint16_t>(c.aux_period_ms);
  v.heartbeat_period_ms = static_cast<std::uint16_t>(c.heartbeat_period_ms);
  v.extended_ids = c.extended_ids;
  v.word_order = settings.modbus.word_order;
  v.unit_id = settings.modbus.unit_id;
  v.bias_trim_x_lsb = trim_lsb(settings.model.bias_trim_x_dps);
  v.bias_trim_y_lsb = trim_lsb(settings.model.bias_trim_y_dps);
  v.bias_trim_z_lsb = trim_lsb(settings.model.bias_trim_z_dps);
  v.rate_id = c.rate_id;
  v.z_frame = c.z_frame;
  v.rate_z_id = c.rate_z_id;
  v.aux_id = c.aux_id;
  v.heartbeat_id = c.heartbeat_id;
  v.error_id = c.error_id;
  v.sync_id = c.sync_id;
  v.node_id = c.node_id;
  v.start_operational = c.start_operational;
  v.diagnostic_id = c.diagnostic_id;
  v.bias_capture_s = static_cast<std::uint16_t>(settings.model.bias_capture_s);
  return v;
}

Expected<Settings> settings_with_holding(const Settings& settings,
                                         const ModbusHoldingValues& values) {
  if (values.can_mode >= kRegisterModes.size()) {
    return Error{"can.mode", std::to_string(values.can_mode) + " is out of range [0, 3]"};
  }
  Settings s = settings;
  CanSettings& c = s.can;
  s.model.compensation = values.compensation;
  c.mode = kRegisterModes[values.can_mode];
  c.decimation = values.decimation;
  c.aux_period_ms = values.aux_period_ms;
  c.heartbeat_period_ms = values.heartbeat_period_ms;
  c.extended_ids = values.extended_ids;
  s.modbus.word_order = values.word_order;
  s.modbus.unit_id = values.unit_id;
  s.model.bias_trim_x_dps = values.bias_trim_x_lsb / protocol::kModbusBiasTrimLsbPerDps;
  s.model.bias_trim_y_dps = values.bias_trim_y_lsb / protocol::kModbusBiasTrimLsbPerDps;
  s.model.bias_trim_z_dps = values.bias_trim_z_lsb / protocol::kModbusBiasTrimLsbPerDps;
  c.rate_id = values.rate_id;
  c.z_frame = values.z_frame;
  c.rate_z_id = values.rate_z_id;
  c.aux_id = values.aux_id;
  c.heartbeat_id = values.heartbeat_id;
  c.error_id = values.error_id;
  c.sync_id = values.sync_id;
  c.node_id = values.node_id;
  c.start_operational = values.start_operational;
  c.diagnostic_id = values.diagnostic_id;
  s.model.bias_capture_s = values.bias_capture_s;
  if (values.node_id != settings.can.node_id) {
    // The ids this write left as they were and that are the previous node's CANopen defaults
    // follow the node id (as --node-id does).
    Settings moved = s;
    moved.can.node_id = settings.can.node_id;
    set_node_id(moved, values.node_id);
    for (std::uint32_t CanSettings::*id :
         {&CanSettings::rate_id, &CanSettings::rate_z_id, &CanSettings::aux_id,
          &CanSettings::heartbeat_id, &CanSettings::error_id, &CanSettings::diagnostic_id}) {
      if (s.can.*id == settings.can.*id) s.can.*id = moved.can.*id;
    }
  }
  Status valid = validate_settings(s);
  if (!valid.ok()) return valid.error();
  return s;
}

Expected<std::vector<Ipv4Network>> modbus_allow_list(const ModbusSettings& modbus) {
  std::vector<Ipv4Network> out;
  out.reserve(modbus.allow.size());
  for (std::size_t i = 0; i < modbus.allow.size(); ++i) {
    Expected<Ipv4Network> n = parse_ipv4_network(modbus.allow[i]);
    if (!n.ok()) return Error{"modbus.allow[" + std::to_string(i) + "]", n.error().what};
    out.push_back(n.value());
  }
  return out;
}

}  // namespace gyrogate::config
