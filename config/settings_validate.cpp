// Validating settings: every range and cross-field rule of config/settings.hpp
// (validate_settings()), the Error naming the dotted key.
#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "base/number_text.hpp"
#include "config/ipv4_network.hpp"
#include "config/settings.hpp"
#include "config/settings_messages.hpp"
#include "protocol/frame_presets.hpp"

namespace gyrogate::config {
namespace {

std::optional<Error> check_range(const std::string& key, std::int64_t value, const IntRange& r,
                                 bool as_hex = false) {
  if (value < r.min || value > r.max) return Error{key, out_of_range(value, r, as_hex)};
  return std::nullopt;
}

std::optional<Error> check_bias_trim(const std::string& key, double v) {
  if (!(std::abs(v) <= kBiasTrimMaxDps)) {
    return Error{key, shortest_number_text(v) + " is out of range [" +
                          shortest_number_text(-kBiasTrimMaxDps) + ", " +
                          shortest_number_text(kBiasTrimMaxDps) + "]"};
  }
  return std::nullopt;
}

std::optional<Error> validate_modbus(const Settings& s) {
  const ModbusSettings& m = s.modbus;
  const std::optional<std::uint32_t> bind = parse_ipv4_address(m.tcp_bind);
  if (!bind) {
    return Error{"modbus.tcp_bind",
                 "'" + m.tcp_bind +
                     "' is not an IPv4 address (a.b.c.d: numbers 0 to 255 without leading "
                     "zeros; 0.0.0.0 = every interface)"};
  }
  if (*bind != 0 && (*bind >> 24) == 0) {
    return Error{"modbus.tcp_bind", "'" + m.tcp_bind +
                                        "' starts with 0, which libmodbus 3.1.6 binds to every "
                                        "interface; write 0.0.0.0 for that"};
  }
  if (auto e = check_range("modbus.tcp_port", m.tcp_port, kTcpPortRange)) return e;
  if (auto e = check_range("modbus.max_clients", m.max_clients, kMaxClientsRange)) return e;
  for (std::size_t i = 0; i < m.allow.size(); ++i) {
    const Expected<Ipv4Network> n = parse_ipv4_network(m.allow[i]);
    if (!n.ok()) return Error{index_key("modbus.allow", i), n.error().what};
  }
  if (!m.rtu.device.empty() && m.rtu.device == s.serial.device) {
    return Error{"modbus.rtu_device", "'" + m.rtu.device + "' is serial.device, the gyro's port"};
  }
  if (std::find(kModbusRtuBauds.begin(), kModbusRtuBauds.end(), m.rtu.baud) ==
      kModbusRtuBauds.end()) {
    std::string list;
    for (const std::uint32_t b : kModbusRtuBauds) {
      if (!list.empty()) list += ", ";
      list += std::to_string(b);
    }
    return Error{"modbus.rtu_baud", std::to_string(m.rtu.baud) + " is not one of " + list +
                                        " (the rates libmodbus 3.1.6 can set)"};
  }
  if (auto e = check_range("modbus.rtu_stop_bits", m.rtu.stop_bits, kStopBitsRange)) return e;
  if (auto e = check_range("modbus.unit_id", m.unit_id, kUnitIdRange)) return e;
  if (!protocol::modbus_word_order_from_register(static_cast<std::uint16_t>(m.word_order))) {
    return Error{"modbus.word_order",
                 std::to_string(static_cast<int>(m.word_order)) + " is not a word order"};
  }
  return std::nullopt;
}

// VISIBLE_STRING (CiA 301) and Modbus device identification text: printable ASCII.
std::optional<Error> check_identity_text(const std::string& key, const std::string& v) {
  if (v.empty() || v.size() > kIdentityTextMax) {
    return Error{key, "'" + v + "' must have 1 to " + std::to_string(kIdentityTextMax) +
                          " characters (it has " + std::to_string(v.size()) + ")"};
  }
  for (const char ch : v) {
    if (ch < 0x20 || ch > 0x7E) {
      return Error{key, "'" + v + "' has a character outside printable ASCII (0x20 to 0x7E)"};
    }
  }
  return std::nullopt;
}

std::optional<Error> validate_identity(const IdentitySettings& i) {
  for (const auto& [key, value] : std::initializer_list<std::pair<const char*, const std::string*>>{
           {"identity.vendor_name", &i.vendor_name},
           {"identity.vendor_url", &i.vendor_url},
           {"identity.product_name", &i.product_name},
           {"identity.model_name", &i.model_name},
           {"identity.product_code", &i.product_code},
           {"identity.hardware_version", &i.hardware_version}}) {
    if (auto e = check_identity_text(key, *value)) return e;
  }
  return std::nullopt;
}

std::optional<Error> validate_all(const Settings& s) {
  if (s.serial.device.empty()) return Error{"serial.device", "must not be empty"};
  if (auto e = check_range("serial.baud", s.serial.baud, kBaudRange)) return e;
  if (auto e = check_range("serial.stop_bits", s.serial.stop_bits, kStopBitsRange)) return e;
  if (auto e = check_range("serial.data_bits", s.serial.data_bits, kDataBitsRange)) return e;

  const bool has_preset = !s.frame.preset.empty();
  if (has_preset == s.frame.layout.has_value()) {
    return Error{"frame", "set exactly one of frame.preset and frame.layout"};
  }
  if (has_preset) {
    if (!protocol::find_frame_preset(s.frame.preset)) {
      return Error{"frame.preset", "'" + s.frame.preset + "' is not one of " +
                                       names_of(protocol::frame_preset_names())};
    }
  } else if (auto e = s.frame.layout->validate()) {
    return Error{"frame.layout", *e};
  }

  if (auto e = check_bias_trim("model.bias_trim_x_dps", s.model.bias_trim_x_dps)) return e;
  if (auto e = check_bias_trim("model.bias_trim_y_dps", s.model.bias_trim_y_dps)) return e;
  if (auto e = check_bias_trim("model.bias_trim_z_dps", s.model.bias_trim_z_dps)) return e;

  const CanSettings& c = s.can;
  if (c.interface.empty()) return Error{"can.interface", "must not be empty"};
  if (c.interface.size() > kMaxInterfaceNameLength) {
    return Error{"can.interface", "'" + c.interface + "' is longer than " +
                                      std::to_string(kMaxInterfaceNameLength) + " characters"};
  }
  if (auto e = check_range("can.node_id", c.node_id, kNodeIdRange)) return e;
  if (auto e = check_range("model.bias_capture_s", s.model.bias_capture_s, kBiasCaptureRange)) {
    return e;
  }
  if (const double nd = s.model.bias_capture_noise_dps_per_sqrt_hz;
      !(nd > 0.0 && nd <= kBiasNoiseMaxDpsPerSqrtHz)) {
    return Error{"model.bias_capture_noise_dps_per_sqrt_hz",
                 std::to_string(nd) + " is out of range (0, 1]"};
  }
  const IntRange& id_range = c.extended_ids ? kExtendedIdRange : kStandardIdRange;
  const std::array<std::pair<std::string_view, std::uint32_t>, 6> ids = {{
      {"can.rate_id", c.rate_id},
      {"can.rate_z_id", c.rate_z_id},
      {"can.aux_id", c.aux_id},
      {"can.heartbeat_id", c.heartbeat_id},
      {"can.error_id", c.error_id},
      {"can.diagnostic_id", c.diagnostic_id},
  }};
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const std::string key(ids[i].first);
    if (auto e = check_range(key, ids[i].second, id_range, true)) return e;
    for (std::size_t j = 0; j < i; ++j) {
      if (ids[j].second == ids[i].second) {
        return Error{
            key, message_hex(ids[i].second) + " is already used by " + std::string(ids[j].first)};
      }
    }
  }
  if (auto e = check_range("can.sync_id", c.sync_id, kStandardIdRange, true)) return e;
  if (!c.extended_ids) {
    for (const auto& [key, id] : ids) {
      if (id == c.sync_id) {
        return Error{std::string(key), message_hex(id) + " is the SYNC id (can.sync_id)"};
      }
    }
  }
  if (auto e = check_range("can.decimation", c.decimation, kDecimationRange)) return e;
  if (auto e = check_range("can.aux_period_ms", c.aux_period_ms, kPeriodMsRange)) return e;
  if (auto e = check_range("can.heartbeat_period_ms", c.heartbeat_period_ms, kPeriodMsRange)) {
    return e;
  }
  if (auto e = check_range("can.sync_every", c.sync_every, kSyncEveryRange)) return e;
  if (auto e = check_range("can.inhibit_time_100us", c.inhibit_time_100us, kInhibitTimeRange)) {
    return e;
  }
  if (auto e = check_range("can.bitrate_bps", c.bitrate_bps, kCanBitrateRange)) return e;
  if (auto e = check_range("can.gyro_rate_hz", c.gyro_rate_hz, kBudgetRateHzRange)) return e;
  if (auto e = check_range("can.sync_rate_hz", c.sync_rate_hz, kBudgetRateHzRange)) return e;
  if (auto e = validate_identity(s.identity)) return e;
  const double record_rate = s.record.sample_rate_hz;
  if (!(record_rate == 0.0 ||
        (std::isfinite(record_rate) && record_rate >= 1.0 && record_rate <= 100000.0))) {
    return Error{"record.sample_rate_hz",
                 shortest_number_text(record_rate) + " is out of range: 0 (off) or 1 to 100000 Hz"};
  }
  return validate_modbus(s);
}

}  // namespace

Status validate_settings(const Settings& settings) {
  if (auto e = validate_all(settings)) return *std::move(e);
  return Done{};
}

}  // namespace gyrogate::config
