// Reading the settings: TOML text to Settings (config/settings.hpp, load_settings()), every key
// checked for its type and range as it is read, then the whole validated
// (config/settings_validate.cpp); errors located at the line of the key. Errors are values
// throughout (every step returns Status or Expected, as calib/sim/profile_toml.cpp does): only
// toml::parse's own parse_error is caught, at its call.
#include <algorithm>
#include <array>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "config/settings.hpp"
#include "config/settings_messages.hpp"
#include "protocol/checksum.hpp"
#include "protocol/frame_presets.hpp"

namespace gyrogate::config {
namespace {

using protocol::ChecksumKind;
using protocol::FrameByteOrder;
using protocol::FrameChecksum;
using protocol::FrameField;
using protocol::FrameFieldRole;
using protocol::FrameFieldType;
using protocol::FrameLayout;

// ---- names ----------------------------------------------------------------------------------

using protocol::kParities;
constexpr std::array<CanTxMode, 4> kModes = {CanTxMode::kEverySample, CanTxMode::kDecimated,
                                             CanTxMode::kAveraged, CanTxMode::kSync};
constexpr std::array<LogLevel, 7> kLevels = {
    LogLevel::kTrace, LogLevel::kDebug,    LogLevel::kInfo, LogLevel::kWarn,
    LogLevel::kError, LogLevel::kCritical, LogLevel::kOff};
constexpr std::array<FrameFieldType, 9> kTypes = {
    FrameFieldType::kInt8,   FrameFieldType::kUint8,  FrameFieldType::kInt16,
    FrameFieldType::kUint16, FrameFieldType::kInt24,  FrameFieldType::kUint24,
    FrameFieldType::kInt32,  FrameFieldType::kUint32, FrameFieldType::kFloat32};
constexpr std::array<FrameFieldRole, 11> kRoles = {
    FrameFieldRole::kRateX,       FrameFieldRole::kRateY,   FrameFieldRole::kRateZ,
    FrameFieldRole::kTemperature, FrameFieldRole::kCounter, FrameFieldRole::kStatus,
    FrameFieldRole::kLatency,     FrameFieldRole::kOther,   FrameFieldRole::kAccX,
    FrameFieldRole::kAccY,        FrameFieldRole::kAccZ};
constexpr std::array<FrameByteOrder, 2> kOrders = {FrameByteOrder::kBig, FrameByteOrder::kLittle};

// ---- errors ---------------------------------------------------------------------------------

// An error of the reader names the key only; load_settings() adds the file and the line.
Error key_error(std::string key, std::string what) {
  return Error{std::move(key), std::move(what)};
}

std::string_view type_name(toml::node_type t) {
  switch (t) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

Error wrong_type(const std::string& key, std::string_view expected, const toml::node& node) {
  return key_error(
      key, "expected " + std::string(expected) + ", got " + std::string(type_name(node.type())));
}

// The first failure of `steps`, Done when none failed. Every step ran, in order: one after a
// failure may still have written its value, which nobody reads (the whole read fails).
Status first_failure(std::initializer_list<Status> steps) {
  for (const Status& step : steps) {
    if (!step) return step.error();
  }
  return Done{};
}

// ---- reading --------------------------------------------------------------------------------

std::string child_key(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

// A TOML table being read: open() refuses unknown keys up front (so that a misspelt key is
// named as such, not as the missing one it should have been), then get() hands out typed
// values; every get() leaves *out untouched when the key is absent.
class Table {
 public:
  [[nodiscard]] static Expected<Table> open(const toml::table& table, std::string path,
                                            std::initializer_list<std::string_view> known) {
    for (auto&& [key, node] : table) {
      (void)node;
      const std::string_view k = key.str();
      if (std::find(known.begin(), known.end(), k) == known.end()) {
        std::string list;
        for (const std::string_view n : known) {
          if (!list.empty()) list += ", ";
          list += std::string(n);
        }
        return key_error(child_key(path, k), "unknown key (known keys here: " + list + ")");
      }
    }
    return Table(table, std::move(path));
  }

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] std::string key(std::string_view k) const { return child_key(path_, k); }
  [[nodiscard]] const toml::node* node(std::string_view k) const { return table_.get(k); }
  [[nodiscard]] bool has(std::string_view k) const { return node(k) != nullptr; }

  [[nodiscard]] Status require(std::string_view k) const {
    if (!has(k)) return key_error(key(k), "required key is missing");
    return Done{};
  }

  // nullptr when the key is absent.
  [[nodiscard]] Expected<const toml::table*> table(std::string_view k) const {
    const toml::node* n = node(k);
    if (n == nullptr) return static_cast<const toml::table*>(nullptr);
    if (!n->is_table()) return wrong_type(key(k), "a table", *n);
    return n->as_table();
  }

  // nullptr when the key is absent.
  [[nodiscard]] Expected<const toml::array*> array(std::string_view k) const {
    const toml::node* n = node(k);
    if (n == nullptr) return static_cast<const toml::array*>(nullptr);
    if (!n->is_array()) return wrong_type(key(k), "an array", *n);
    return n->as_array();
  }

  [[nodiscard]] Status get(std::string_view k, std::string* out) const {
    if (const toml::node* n = node(k)) {
      if (!n->is_string()) return wrong_type(key(k), "a string", *n);
      const std::string& text = n->as_string()->get();
      // Paths and names go to the C library, which would stop at a NUL: what follows it
      // would escape every check made on the string.
      if (text.find('\0') != std::string::npos) {
        return key_error(key(k), "contains a NUL character (\\u0000)");
      }
      *out = text;
    }
    return Done{};
  }

  [[nodiscard]] Status get(std::string_view k, bool* out) const {
    if (const toml::node* n = node(k)) {
      if (!n->is_boolean()) return wrong_type(key(k), "a boolean", *n);
      *out = n->as_boolean()->get();
    }
    return Done{};
  }

  // An integer or a float.
  [[nodiscard]] Status get(std::string_view k, double* out) const {
    if (const toml::node* n = node(k)) {
      if (n->is_integer()) {
        *out = static_cast<double>(n->as_integer()->get());
      } else if (n->is_floating_point()) {
        *out = n->as_floating_point()->get();
      } else {
        return wrong_type(key(k), "a number", *n);
      }
    }
    return Done{};
  }

  template <typename Int>
  [[nodiscard]] Status get(std::string_view k, Int* out, const IntRange& range,
                           bool as_hex = false) const {
    if (const toml::node* n = node(k)) {
      Expected<Int> v = checked_int<Int>(key(k), *n, range, as_hex);
      if (!v) return v.error();
      *out = v.value();
    }
    return Done{};
  }

  // A name from `all` (compared with to_string()).
  template <typename Enum, std::size_t N>
  [[nodiscard]] Status get_enum(std::string_view k, Enum* out,
                                const std::array<Enum, N>& all) const {
    if (const toml::node* n = node(k)) {
      if (!n->is_string()) return wrong_type(key(k), "a string", *n);
      const std::string& s = n->as_string()->get();
      for (const Enum e : all) {
        if (s == to_string(e)) {
          *out = e;
          return Done{};
        }
      }
      return key_error(key(k), "'" + s + "' is not one of " + names_of(all));
    }
    return Done{};
  }

  template <typename Int>
  [[nodiscard]] static Expected<Int> checked_int(const std::string& key, const toml::node& n,
                                                 const IntRange& range, bool as_hex) {
    if (!n.is_integer()) return wrong_type(key, "an integer", n);
    const std::int64_t v = n.as_integer()->get();
    if (v < range.min || v > range.max) return key_error(key, out_of_range(v, range, as_hex));
    return static_cast<Int>(v);
  }

 private:
  Table(const toml::table& table, std::string path) : table_(table), path_(std::move(path)) {}

  const toml::table& table_;
  std::string path_;
};

// Reads the table `k` of `parent` with `read` (a Status(const Table&)), once its keys are all
// in `known`; Done when there is no such table.
template <typename Read>
Status read_table(const Table& parent, std::string_view k,
                  std::initializer_list<std::string_view> known, Read read) {
  const Expected<const toml::table*> node = parent.table(k);
  if (!node) return node.error();
  if (node.value() == nullptr) return Done{};
  const Expected<Table> table = Table::open(*node.value(), parent.key(k), known);
  if (!table) return table.error();
  return read(table.value());
}

Expected<std::vector<std::uint8_t>> read_bytes(const Table& t, std::string_view k) {
  std::vector<std::uint8_t> out;
  const Expected<const toml::array*> a = t.array(k);
  if (!a) return a.error();
  if (a.value() == nullptr) return out;
  for (std::size_t i = 0; i < a.value()->size(); ++i) {
    const Expected<std::uint8_t> byte = Table::checked_int<std::uint8_t>(
        index_key(t.key(k), i), *a.value()->get(i), IntRange{0, 255}, false);
    if (!byte) return byte.error();
    out.push_back(byte.value());
  }
  return out;
}

Expected<std::vector<std::string>> read_strings(const Table& t, std::string_view k) {
  std::vector<std::string> out;
  const Expected<const toml::array*> a = t.array(k);
  if (!a) return a.error();
  if (a.value() == nullptr) return out;
  for (std::size_t i = 0; i < a.value()->size(); ++i) {
    const toml::node& n = *a.value()->get(i);
    if (!n.is_string()) return wrong_type(index_key(t.key(k), i), "a string", n);
    out.push_back(n.as_string()->get());
  }
  return out;
}

// Byte positions and lengths are stored as size_t: negative or huge values stop here, the
// layout's validate() checks the rest.
constexpr IntRange kOffsetRange{0, static_cast<std::int64_t>(protocol::kMaxFrameLength)};
constexpr IntRange kLengthRange{1, static_cast<std::int64_t>(protocol::kMaxFrameLength)};
constexpr IntRange kPadRange{0, static_cast<std::int64_t>(protocol::kMaxChecksumPadMultiple)};
constexpr IntRange kModulusRange{0, std::int64_t{1} << 32};
constexpr IntRange kStepRange{1, std::numeric_limits<std::uint32_t>::max()};
constexpr IntRange kStatusRuleRange{0, 0xFFFF};

Expected<FrameField> read_field(const toml::node& node, const std::string& path) {
  if (!node.is_table()) return wrong_type(path, "a table", node);
  const Expected<Table> opened =
      Table::open(*node.as_table(), path,
                  {"name", "role", "offset", "type", "order", "scale", "physical_offset",
                   "counter_modulus", "counter_step", "status_ok_mask", "status_ok_value"});
  if (!opened) return opened.error();
  const Table& t = opened.value();
  FrameField f;
  if (Status st = first_failure(
          {t.require("name"), t.require("role"), t.require("offset"), t.require("type"),
           t.get("name", &f.name), t.get_enum("role", &f.role, kRoles),
           t.get("offset", &f.offset, kOffsetRange), t.get_enum("type", &f.type, kTypes),
           t.get_enum("order", &f.order, kOrders), t.get("scale", &f.scale),
           t.get("physical_offset", &f.physical_offset),
           t.get("counter_modulus", &f.counter_modulus, kModulusRange),
           t.get("counter_step", &f.counter_step, kStepRange),
           t.get("status_ok_mask", &f.status_ok_mask, kStatusRuleRange, true),
           t.get("status_ok_value", &f.status_ok_value, kStatusRuleRange, true)});
      !st) {
    return st.error();
  }
  // Checked here as well as by FrameLayout::validate(), to name the offending key and its line.
  for (const std::string_view k : {"status_ok_mask", "status_ok_value"}) {
    if (t.has(k) && f.role != FrameFieldRole::kStatus) {
      return key_error(t.key(k), "applies to role status only (role is " +
                                     std::string(protocol::to_string(f.role)) + ")");
    }
  }
  if ((f.status_ok_value & ~f.status_ok_mask) != 0) {
    return key_error(t.key(t.has("status_ok_value") ? "status_ok_value" : "status_ok_mask"),
                     message_hex(f.status_ok_value) + " has bits outside status_ok_mask " +
                         message_hex(f.status_ok_mask) +
                         ": (status & mask) == value could never hold");
  }
  return f;
}

Status read_checksum(const Table& t, FrameChecksum* c) {
  if (const toml::node* n = t.node("kind")) {
    if (!n->is_string()) return wrong_type(t.key("kind"), "a string", *n);
    const std::string& s = n->as_string()->get();
    if (!protocol::parse_checksum_kind(s, &c->kind)) {
      return key_error(t.key("kind"),
                       "'" + s + "' is not one of " + protocol::checksum_kind_names());
    }
  }
  if (c->kind != ChecksumKind::kNone) {
    if (Status st = first_failure({t.require("begin"), t.require("end"), t.require("position")});
        !st) {
      return st;
    }
  }
  return first_failure(
      {t.get("begin", &c->begin, kOffsetRange), t.get("end", &c->end, kOffsetRange),
       t.get("position", &c->position, kOffsetRange), t.get_enum("order", &c->order, kOrders),
       t.get("pad_to_multiple", &c->pad_to_multiple, kPadRange)});
}

Expected<FrameLayout> read_layout(const Table& t) {
  if (Status st = first_failure({t.require("sync"), t.require("length"), t.require("fields")});
      !st) {
    return st.error();
  }
  FrameLayout l;
  l.name = "custom";
  if (Status st = t.get("name", &l.name); !st) return st.error();
  Expected<std::vector<std::uint8_t>> sync = read_bytes(t, "sync");
  if (!sync) return sync.error();
  l.sync = std::move(sync).value();
  if (Status st = t.get("length", &l.length, kLengthRange); !st) return st.error();
  Expected<std::vector<std::uint8_t>> trailer = read_bytes(t, "trailer");
  if (!trailer) return trailer.error();
  l.trailer = std::move(trailer).value();
  Expected<std::vector<std::uint8_t>> suffix = read_bytes(t, "optional_suffix");
  if (!suffix) return suffix.error();
  l.optional_suffix = std::move(suffix).value();
  if (Status st = read_table(t, "checksum",
                             {"kind", "begin", "end", "position", "order", "pad_to_multiple"},
                             [&](const Table& ct) { return read_checksum(ct, &l.checksum); });
      !st) {
    return st.error();
  }
  const Expected<const toml::array*> fields = t.array("fields");
  if (!fields) return fields.error();
  for (std::size_t i = 0; i < fields.value()->size(); ++i) {
    Expected<FrameField> field = read_field(*fields.value()->get(i), index_key(t.key("fields"), i));
    if (!field) return field.error();
    l.fields.push_back(std::move(field).value());
  }
  return l;
}

// The keys of one serial line: "<prefix>device", "<prefix>baud", "<prefix>parity",
// "<prefix>stop_bits" and, when `has_data_bits`, "<prefix>data_bits" (the baud's own rule, the
// RTU's list of rates, is validate_settings()'s).
Status read_serial_line(const Table& t, const std::string& prefix, bool has_data_bits,
                        SerialLineSettings* s) {
  return first_failure(
      {t.get(prefix + "device", &s->device), t.get(prefix + "baud", &s->baud, kBaudRange),
       t.get_enum(prefix + "parity", &s->parity, kParities),
       t.get(prefix + "stop_bits", &s->stop_bits, kStopBitsRange),
       has_data_bits ? t.get(prefix + "data_bits", &s->data_bits, kDataBitsRange) : Done{}});
}

Status read_frame(const Table& t, FrameSettings* f) {
  if (t.has("preset") && t.has("layout")) {
    return key_error(t.path(), "set either frame.preset or frame.layout, not both");
  }
  if (Status st = t.get("preset", &f->preset); !st) return st;
  return read_table(t, "layout",
                    {"name", "sync", "length", "fields", "checksum", "trailer", "optional_suffix"},
                    [&](const Table& lt) -> Status {
                      Expected<FrameLayout> layout = read_layout(lt);
                      if (!layout) return layout.error();
                      f->layout = std::move(layout).value();
                      f->preset.clear();
                      return Done{};
                    });
}

Status read_model(const Table& t, ModelSettings* m) {
  return first_failure(
      {t.get("path", &m->path), t.get("compensation", &m->compensation),
       t.get("bias_trim_x_dps", &m->bias_trim_x_dps), t.get("bias_trim_y_dps", &m->bias_trim_y_dps),
       t.get("bias_trim_z_dps", &m->bias_trim_z_dps),
       t.get("bias_capture_s", &m->bias_capture_s, kBiasCaptureRange),
       t.get("bias_capture_noise_dps_per_sqrt_hz", &m->bias_capture_noise_dps_per_sqrt_hz)});
}

Status read_can(const Table& t, CanSettings* c) {
  if (Status st = first_failure({t.get("interface", &c->interface),
                                 t.get("node_id", &c->node_id, kNodeIdRange),
                                 t.get("extended_ids", &c->extended_ids)});
      !st) {
    return st;
  }
  // Ids not given follow node_id.
  const protocol::CanLayoutIds ids = protocol::canopen_ids(c->node_id);
  c->rate_id = ids.rate;
  c->rate_z_id = ids.rate_z;
  c->aux_id = ids.aux;
  c->heartbeat_id = ids.heartbeat;
  c->error_id = ids.error;
  c->diagnostic_id = ids.diagnostic;
  const IntRange& id_range = c->extended_ids ? kExtendedIdRange : kStandardIdRange;
  return first_failure({
      t.get("rate_id", &c->rate_id, id_range, true),
      t.get("rate_z_id", &c->rate_z_id, id_range, true),
      t.get("z_frame", &c->z_frame),
      t.get("aux_id", &c->aux_id, id_range, true),
      t.get("heartbeat_id", &c->heartbeat_id, id_range, true),
      t.get("error_id", &c->error_id, id_range, true),
      t.get("diagnostic_id", &c->diagnostic_id, id_range, true),
      t.get("start_operational", &c->start_operational),
      t.get("sync_id", &c->sync_id, kStandardIdRange, true),
      t.get_enum("mode", &c->mode, kModes),
      t.get("decimation", &c->decimation, kDecimationRange),
      t.get("aux_period_ms", &c->aux_period_ms, kPeriodMsRange),
      t.get("heartbeat_period_ms", &c->heartbeat_period_ms, kPeriodMsRange),
      t.get("fd", &c->fd),
      t.get("sync_every", &c->sync_every, kSyncEveryRange),
      t.get("inhibit_time_100us", &c->inhibit_time_100us, kInhibitTimeRange),
      t.get("bitrate_bps", &c->bitrate_bps, kCanBitrateRange),
      t.get("gyro_rate_hz", &c->gyro_rate_hz, kBudgetRateHzRange),
      t.get("sync_rate_hz", &c->sync_rate_hz, kBudgetRateHzRange),
      t.get("allow_bus_load_over_90_percent", &c->allow_bus_load_over_90_percent),
  });
}

Status read_identity(const Table& t, IdentitySettings* i) {
  return first_failure({
      t.get("vendor_name", &i->vendor_name),
      t.get("vendor_url", &i->vendor_url),
      t.get("vendor_id", &i->vendor_id, kIdentityNumberRange, true),
      t.get("product_name", &i->product_name),
      t.get("model_name", &i->model_name),
      t.get("product_code", &i->product_code),
      t.get("product_number", &i->product_number, kIdentityNumberRange, true),
      t.get("revision_number", &i->revision_number, kIdentityNumberRange, true),
      t.get("serial_number", &i->serial_number, kIdentityNumberRange),
      t.get("hardware_version", &i->hardware_version),
  });
}

Status read_modbus(const Table& t, ModbusSettings* m) {
  if (Status st =
          first_failure({t.get("tcp_enabled", &m->tcp_enabled), t.get("tcp_bind", &m->tcp_bind),
                         t.get("tcp_port", &m->tcp_port, kTcpPortRange),
                         t.get("max_clients", &m->max_clients, kMaxClientsRange)});
      !st) {
    return st;
  }
  if (t.has("allow")) {
    Expected<std::vector<std::string>> allow = read_strings(t, "allow");
    if (!allow) return allow.error();
    m->allow = std::move(allow).value();
  }
  return first_failure({read_serial_line(t, "rtu_", false, &m->rtu),
                        t.get("unit_id", &m->unit_id, kUnitIdRange),
                        t.get_enum("word_order", &m->word_order, protocol::kModbusWordOrders)});
}

Expected<Settings> read_settings(const toml::table& root) {
  const Expected<Table> opened = Table::open(
      root, "", {"serial", "frame", "model", "can", "modbus", "record", "log", "identity"});
  if (!opened) return opened.error();
  const Table& top = opened.value();
  Settings s;
  const Status st = first_failure({
      read_table(top, "serial", {"device", "baud", "parity", "stop_bits", "data_bits"},
                 [&](const Table& t) { return read_serial_line(t, "", true, &s.serial); }),
      read_table(top, "frame", {"preset", "layout"},
                 [&](const Table& t) { return read_frame(t, &s.frame); }),
      read_table(top, "model",
                 {"path", "compensation", "bias_trim_x_dps", "bias_trim_y_dps", "bias_trim_z_dps",
                  "bias_capture_s", "bias_capture_noise_dps_per_sqrt_hz"},
                 [&](const Table& t) { return read_model(t, &s.model); }),
      read_table(top, "can",
                 {"interface",
                  "node_id",
                  "rate_id",
                  "z_frame",
                  "rate_z_id",
                  "aux_id",
                  "heartbeat_id",
                  "error_id",
                  "diagnostic_id",
                  "start_operational",
                  "extended_ids",
                  "sync_id",
                  "mode",
                  "decimation",
                  "aux_period_ms",
                  "heartbeat_period_ms",
                  "fd",
                  "sync_every",
                  "inhibit_time_100us",
                  "bitrate_bps",
                  "gyro_rate_hz",
                  "sync_rate_hz",
                  "allow_bus_load_over_90_percent"},
                 [&](const Table& t) { return read_can(t, &s.can); }),
      read_table(top, "modbus",
                 {"tcp_enabled", "tcp_bind", "tcp_port", "max_clients", "allow", "rtu_device",
                  "rtu_baud", "rtu_parity", "rtu_stop_bits", "unit_id", "word_order"},
                 [&](const Table& t) { return read_modbus(t, &s.modbus); }),
      read_table(top, "record", {"path", "sample_rate_hz"},
                 [&](const Table& t) {
                   return first_failure({t.get("path", &s.record.path),
                                         t.get("sample_rate_hz", &s.record.sample_rate_hz)});
                 }),
      read_table(top, "log", {"level"},
                 [&](const Table& t) { return t.get_enum("level", &s.log.level, kLevels); }),
      read_table(
          top, "identity",
          {"vendor_name", "vendor_url", "vendor_id", "product_name", "model_name", "product_code",
           "product_number", "revision_number", "serial_number", "hardware_version"},
          [&](const Table& t) { return read_identity(t, &s.identity); }),
  });
  if (!st) return st.error();
  return s;
}

// The line of `key` in the document, or of the nearest enclosing element that exists; 0 when
// none has one.
std::uint32_t line_of(const toml::table& root, std::string key) {
  while (!key.empty()) {
    const toml::node* n = toml::at_path(root, key).node();
    if (n != nullptr && n->source().begin.line > 0) return n->source().begin.line;
    const std::size_t cut = key.find_last_of(".[");
    if (cut == std::string::npos) break;
    key.resize(cut);
  }
  return 0;
}

Error located(const toml::table& root, std::string_view source, const std::string& key,
              std::string what) {
  const std::uint32_t line = line_of(root, key);
  std::string where(source);
  if (line > 0) where += ":" + std::to_string(line);
  if (!key.empty()) where += ": " + key;
  return Error{std::move(where), std::move(what)};
}

}  // namespace

Expected<Settings> load_settings(std::string_view toml_text, std::string_view source_name) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    const toml::source_position p = e.source().begin;
    return Error{
        std::string(source_name) + ":" + std::to_string(p.line) + ":" + std::to_string(p.column),
        "TOML syntax error: " + std::string(e.description())};
  }
  Expected<Settings> read = read_settings(root);
  if (!read) return located(root, source_name, read.error().where, read.error().what);
  Settings settings = std::move(read).value();
  if (Status valid = validate_settings(settings); !valid) {
    return located(root, source_name, valid.error().where, valid.error().what);
  }
  return settings;
}

}  // namespace gyrogate::config
