// Writing settings: Settings to the TOML text load_settings() reads back (config/settings.hpp,
// to_toml()).
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <sstream>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "config/settings.hpp"

namespace gyrogate::config {
namespace {

using protocol::FrameChecksum;
using protocol::FrameField;
using protocol::FrameFieldRole;
using protocol::FrameLayout;

// An integer that toml++ writes in hexadecimal ("0x181"; 0 is "0x0").
toml::value<std::int64_t> hex_value(std::int64_t v) {
  toml::value<std::int64_t> out(v);
  out.flags(toml::value_flags::format_as_hexadecimal);
  return out;
}

toml::array hex_bytes(const std::vector<std::uint8_t>& bytes) {
  toml::array out;
  for (const std::uint8_t b : bytes) out.push_back(hex_value(b));
  return out;
}

std::int64_t int_value(std::size_t v) { return static_cast<std::int64_t>(v); }

toml::table layout_table(const FrameLayout& l) {
  const FrameChecksum& c = l.checksum;
  toml::array fields;  // empty: fails validate(), but reads back
  for (const FrameField& f : l.fields) {
    toml::table t{
        {"name", f.name},
        {"role", protocol::to_string(f.role)},
        {"offset", int_value(f.offset)},
        {"type", protocol::to_string(f.type)},
        {"order", protocol::to_string(f.order)},
        {"scale", f.scale},
        {"physical_offset", f.physical_offset},
        {"counter_modulus", static_cast<std::int64_t>(f.counter_modulus)},
        {"counter_step", std::int64_t{f.counter_step}},
    };
    // Other roles must keep the default rule (FrameLayout::validate()): written for status only.
    if (f.role == FrameFieldRole::kStatus) {
      t.insert("status_ok_mask", hex_value(f.status_ok_mask));
      t.insert("status_ok_value", hex_value(f.status_ok_value));
    }
    fields.push_back(std::move(t));
  }
  return toml::table{
      {"name", l.name},
      {"sync", hex_bytes(l.sync)},
      {"length", int_value(l.length)},
      {"trailer", hex_bytes(l.trailer)},
      {"optional_suffix", hex_bytes(l.optional_suffix)},
      {"checksum", toml::table{{"kind", protocol::to_string(c.kind)},
                               {"begin", int_value(c.begin)},
                               {"end", int_value(c.end)},
                               {"position", int_value(c.position)},
                               {"order", protocol::to_string(c.order)},
                               {"pad_to_multiple", int_value(c.pad_to_multiple)}}},
      {"fields", std::move(fields)},
  };
}

// The six node-dependent CAN ids into `can`: every one, or those that differ from node_id's
// CANopen defaults (CanIdKeys). With extended_ids every one: 29-bit ids do not follow the node id
// (config::set_node_id, --node-id and the Modbus node_id register, moves none of them either).
void insert_can_ids(const CanSettings& c, CanIdKeys which, toml::table* can) {
  const protocol::CanLayoutIds defaults = protocol::canopen_ids(c.node_id);
  for (const auto& [key, id, default_id] :
       std::initializer_list<std::tuple<const char*, std::uint32_t, std::uint32_t>>{
           {"rate_id", c.rate_id, defaults.rate},
           {"rate_z_id", c.rate_z_id, defaults.rate_z},
           {"aux_id", c.aux_id, defaults.aux},
           {"heartbeat_id", c.heartbeat_id, defaults.heartbeat},
           {"error_id", c.error_id, defaults.error},
           {"diagnostic_id", c.diagnostic_id, defaults.diagnostic}}) {
    if (which == CanIdKeys::kEvery || c.extended_ids || id != default_id) {
      can->insert(key, hex_value(id));
    }
  }
}

toml::table settings_table(const Settings& s, CanIdKeys can_ids) {
  toml::table frame;
  if (s.frame.layout.has_value()) {
    frame.insert("layout", layout_table(*s.frame.layout));
  } else {
    frame.insert("preset", s.frame.preset);
  }
  const CanSettings& c = s.can;
  const ModbusSettings& m = s.modbus;
  toml::array allow;
  for (const std::string& a : m.allow) allow.push_back(a);
  toml::table table{
      {"serial", toml::table{{"device", s.serial.device},
                             {"baud", std::int64_t{s.serial.baud}},
                             {"parity", protocol::to_string(s.serial.parity)},
                             {"stop_bits", std::int64_t{s.serial.stop_bits}},
                             {"data_bits", std::int64_t{s.serial.data_bits}}}},
      {"frame", std::move(frame)},
      {"model", toml::table{{"path", s.model.path},
                            {"compensation", s.model.compensation},
                            {"bias_trim_x_dps", s.model.bias_trim_x_dps},
                            {"bias_trim_y_dps", s.model.bias_trim_y_dps},
                            {"bias_trim_z_dps", s.model.bias_trim_z_dps},
                            {"bias_capture_s", std::int64_t{s.model.bias_capture_s}},
                            {"bias_capture_noise_dps_per_sqrt_hz",
                             s.model.bias_capture_noise_dps_per_sqrt_hz}}},
      {"can", toml::table{{"interface", c.interface},
                          {"node_id", std::int64_t{c.node_id}},
                          {"z_frame", c.z_frame},
                          {"start_operational", c.start_operational},
                          {"extended_ids", c.extended_ids},
                          {"sync_id", hex_value(c.sync_id)},
                          {"mode", to_string(c.mode)},
                          {"decimation", std::int64_t{c.decimation}},
                          {"aux_period_ms", std::int64_t{c.aux_period_ms}},
                          {"heartbeat_period_ms", std::int64_t{c.heartbeat_period_ms}},
                          {"fd", c.fd},
                          {"sync_every", std::int64_t{c.sync_every}},
                          {"inhibit_time_100us", std::int64_t{c.inhibit_time_100us}},
                          {"bitrate_bps", std::int64_t{c.bitrate_bps}},
                          {"gyro_rate_hz", std::int64_t{c.gyro_rate_hz}},
                          {"sync_rate_hz", std::int64_t{c.sync_rate_hz}},
                          {"allow_bus_load_over_90_percent", c.allow_bus_load_over_90_percent}}},
      {"modbus", toml::table{{"tcp_enabled", m.tcp_enabled},
                             {"tcp_bind", m.tcp_bind},
                             {"tcp_port", std::int64_t{m.tcp_port}},
                             {"max_clients", std::int64_t{m.max_clients}},
                             {"allow", std::move(allow)},
                             {"rtu_device", m.rtu.device},
                             {"rtu_baud", std::int64_t{m.rtu.baud}},
                             {"rtu_parity", protocol::to_string(m.rtu.parity)},
                             {"rtu_stop_bits", std::int64_t{m.rtu.stop_bits}},
                             {"unit_id", std::int64_t{m.unit_id}},
                             {"word_order", to_string(m.word_order)}}},
      {"record", toml::table{{"path", s.record.path}, {"sample_rate_hz", s.record.sample_rate_hz}}},
      {"log", toml::table{{"level", to_string(s.log.level)}}},
      {"identity", toml::table{{"vendor_name", s.identity.vendor_name},
                               {"vendor_url", s.identity.vendor_url},
                               {"vendor_id", hex_value(s.identity.vendor_id)},
                               {"product_name", s.identity.product_name},
                               {"model_name", s.identity.model_name},
                               {"product_code", s.identity.product_code},
                               {"product_number", hex_value(s.identity.product_number)},
                               {"revision_number", hex_value(s.identity.revision_number)},
                               {"serial_number", std::int64_t{s.identity.serial_number}},
                               {"hardware_version", s.identity.hardware_version}}},
  };
  insert_can_ids(c, can_ids, table["can"].as_table());
  return table;
}

// toml++'s defaults without literal ('...') and multi-line strings and raw tabs, so that every
// string is a basic "..." string with escapes, and without indented sub-tables (the file stays
// flat); long arrays still break over indented lines.
constexpr toml::format_flags kTomlFlags =
    toml::toml_formatter::default_flags & ~toml::format_flags::allow_literal_strings &
    ~toml::format_flags::allow_multi_line_strings &
    ~toml::format_flags::allow_real_tabs_in_strings & ~toml::format_flags::indent_sub_tables;

// toml++ 3.3 writes every double with 17 significant digits (a bias trim of -0.0005 becomes
// -0.00050000000000000001: the same double, but not what the user wrote). This rewrites each float
// outside strings and comments as the shortest text that reads back as the same double
// (std::to_chars; in fixed notation from 1e-6 to 1e15), keeping a '.' or an exponent so that TOML
// still reads a float. Integers (also 0x.. ones), strings, keys and comments pass unchanged.
std::string shortest_floats(std::string_view text) {
  const auto is_word = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
  };
  const auto is_digit = [](char c) { return c >= '0' && c <= '9'; };
  std::string out;
  out.reserve(text.size());
  bool in_string = false;
  bool in_comment = false;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (in_comment || in_string) {
      out += c;
      if (in_comment && c == '\n') in_comment = false;
      if (in_string && c == '\\' && i + 1 < text.size()) {
        out += text[++i];
      } else if (in_string && c == '"') {
        in_string = false;
      }
      ++i;
      continue;
    }
    const bool number_starts =
        (is_digit(c) || (c == '-' && i + 1 < text.size() && is_digit(text[i + 1]))) &&
        (i == 0 || (!is_word(text[i - 1]) && text[i - 1] != '.'));
    if (!number_starts) {
      in_string = c == '"';
      in_comment = c == '#';
      out += c;
      ++i;
      continue;
    }
    std::size_t end = i + 1;
    while (end < text.size() && (is_digit(text[end]) || text[end] == '.' || text[end] == 'e' ||
                                 text[end] == 'E' || text[end] == '+' || text[end] == '-')) {
      ++end;
    }
    if (end < text.size() && is_word(text[end])) {  // 0x80 and the like: not a decimal number
      while (end < text.size() && is_word(text[end])) ++end;
      out.append(text.substr(i, end - i));
      i = end;
      continue;
    }
    const std::string_view token = text.substr(i, end - i);
    double value = 0.0;
    const auto parsed = std::from_chars(token.data(), token.data() + token.size(), value);
    // Fixed notation for the magnitudes a settings file holds (a user writes 0.0005, not 5e-04),
    // the shorter of fixed and scientific beyond them.
    const double magnitude = std::fabs(value);
    const bool fixed = magnitude == 0.0 || (magnitude >= 1e-6 && magnitude < 1e15);
    std::array<char, 64> buffer{};
    const auto written = fixed ? std::to_chars(buffer.data(), buffer.data() + buffer.size(), value,
                                               std::chars_format::fixed)
                               : std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
    std::string shortest(buffer.data(), written.ptr);
    if (token.find_first_of(".eE") == std::string_view::npos ||
        parsed.ptr != token.data() + token.size() || written.ec != std::errc{}) {
      out.append(token);  // an integer, or nothing this function understands: unchanged
    } else {
      if (shortest.find_first_of(".e") == std::string::npos) shortest += ".0";
      out += shortest;
    }
    i = end;
  }
  return out;
}

}  // namespace

std::string to_toml(const Settings& s, CanIdKeys can_ids) {
  std::ostringstream out;
  out << "# gyrogate settings (written by gyrogate; config/gyrogate.toml documents every key)\n\n"
      << toml::toml_formatter(settings_table(s, can_ids), kTomlFlags) << "\n";
  return shortest_floats(out.str());
}

}  // namespace gyrogate::config
