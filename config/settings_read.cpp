// Reading the settings: TOML text to Settings (config/settings.hpp, load_settings()), every key
// checked for its type and range as it is read, then the whole validated
// (config/settings_validate.cpp); errors located at the line of the key.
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

// Thrown inside the parser and turned into an Error at load_settings(); never escapes.
struct KeyError {
  std::string key;
  std::string what;
};

[[noreturn]] void fail(std::string key, std::string what) {
  throw KeyError{std::move(key), std::move(what)};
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

[[noreturn]] void wrong_type(const std::string& key, std::string_view expected,
                             const toml::node& node) {
  fail(key, "expected " + std::string(expected) + ", got " + std::string(type_name(node.type())));
}

// ---- reading --------------------------------------------------------------------------------

std::string child_key(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

// A TOML table being read: checks for unknown keys up front, then hands out typed values.
class Table {
 public:
  Table(const toml::table& table, std::string path, std::initializer_list<std::string_view> known)
      : table_(table), path_(std::move(path)) {
    for (auto&& [key, node] : table_) {
      (void)node;
      const std::string_view k = key.str();
      if (std::find(known.begin(), known.end(), k) == known.end()) {
        std::string list;
        for (const std::string_view n : known) {
          if (!list.empty()) list += ", ";
          list += std::string(n);
        }
        fail(child_key(path_, k), "unknown key (known keys here: " + list + ")");
      }
    }
  }

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] std::string key(std::string_view k) const { return child_key(path_, k); }
  [[nodiscard]] const toml::node* node(std::string_view k) const { return table_.get(k); }
  [[nodiscard]] bool has(std::string_view k) const { return node(k) != nullptr; }

  void require(std::string_view k) const {
    if (!has(k)) fail(key(k), "required key is missing");
  }

  [[nodiscard]] const toml::table* table(std::string_view k) const {
    const toml::node* n = node(k);
    if (n == nullptr) return nullptr;
    if (!n->is_table()) wrong_type(key(k), "a table", *n);
    return n->as_table();
  }

  [[nodiscard]] const toml::array* array(std::string_view k) const {
    const toml::node* n = node(k);
    if (n == nullptr) return nullptr;
    if (!n->is_array()) wrong_type(key(k), "an array", *n);
    return n->as_array();
  }

  // Leaves *out untouched when the key is absent.
  void get(std::string_view k, std::string* out) const {
    if (const toml::node* n = node(k)) {
      if (!n->is_string()) wrong_type(key(k), "a string", *n);
      const std::string& text = n->as_string()->get();
      // Paths and names go to the C library, which would stop at a NUL: what follows it
      // would escape every check made on the string.
      if (text.find('\0') != std::string::npos) fail(key(k), "contains a NUL character (\\u0000)");
      *out = text;
    }
  }

  void get(std::string_view k, bool* out) const {
    if (const toml::node* n = node(k)) {
      if (!n->is_boolean()) wrong_type(key(k), "a boolean", *n);
      *out = n->as_boolean()->get();
    }
  }

  // An integer or a float.
  void get(std::string_view k, double* out) const {
    if (const toml::node* n = node(k)) {
      if (n->is_integer()) {
        *out = static_cast<double>(n->as_integer()->get());
      } else if (n->is_floating_point()) {
        *out = n->as_floating_point()->get();
      } else {
        wrong_type(key(k), "a number", *n);
      }
    }
  }

  template <typename Int>
  void get(std::string_view k, Int* out, const IntRange& range, bool as_hex = false) const {
    if (const toml::node* n = node(k)) *out = checked_int<Int>(key(k), *n, range, as_hex);
  }

  // A name from `all` (compared with to_string()).
  template <typename Enum, std::size_t N>
  void get_enum(std::string_view k, Enum* out, const std::array<Enum, N>& all) const {
    if (const toml::node* n = node(k)) {
      if (!n->is_string()) wrong_type(key(k), "a string", *n);
      const std::string& s = n->as_string()->get();
      for (const Enum e : all) {
        if (s == to_string(e)) {
          *out = e;
          return;
        }
      }
      fail(key(k), "'" + s + "' is not one of " + names_of(all));
    }
  }

  template <typename Int>
  static Int checked_int(const std::string& key, const toml::node& n, const IntRange& range,
                         bool as_hex) {
    if (!n.is_integer()) wrong_type(key, "an integer", n);
    const std::int64_t v = n.as_integer()->get();
    if (v < range.min || v > range.max) fail(key, out_of_range(v, range, as_hex));
    return static_cast<Int>(v);
  }

 private:
  const toml::table& table_;
  std::string path_;
};

std::vector<std::uint8_t> read_bytes(const Table& t, std::string_view k) {
  std::vector<std::uint8_t> out;
  const toml::array* a = t.array(k);
  if (a == nullptr) return out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    out.push_back(Table::checked_int<std::uint8_t>(index_key(t.key(k), i), *a->get(i),
                                                   IntRange{0, 255}, false));
  }
  return out;
}

std::vector<std::string> read_strings(const Table& t, std::string_view k) {
  std::vector<std::string> out;
  const toml::array* a = t.array(k);
  if (a == nullptr) return out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& n = *a->get(i);
    if (!n.is_string()) wrong_type(index_key(t.key(k), i), "a string", n);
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

FrameField read_field(const toml::node& node, const std::string& path) {
  if (!node.is_table()) wrong_type(path, "a table", node);
  const Table t(*node.as_table(), path,
                {"name", "role", "offset", "type", "order", "scale", "physical_offset",
                 "counter_modulus", "counter_step", "status_ok_mask", "status_ok_value"});
  for (const std::string_view k : {"name", "role", "offset", "type"}) t.require(k);
  FrameField f;
  t.get("name", &f.name);
  t.get_enum("role", &f.role, kRoles);
  t.get("offset", &f.offset, kOffsetRange);
  t.get_enum("type", &f.type, kTypes);
  t.get_enum("order", &f.order, kOrders);
  t.get("scale", &f.scale);
  t.get("physical_offset", &f.physical_offset);
  t.get("counter_modulus", &f.counter_modulus, kModulusRange);
  t.get("counter_step", &f.counter_step, kStepRange);
  t.get("status_ok_mask", &f.status_ok_mask, kStatusRuleRange, true);
  t.get("status_ok_value", &f.status_ok_value, kStatusRuleRange, true);
  // Checked here as well as by FrameLayout::validate(), to name the offending key and its line.
  for (const std::string_view k : {"status_ok_mask", "status_ok_value"}) {
    if (t.has(k) && f.role != FrameFieldRole::kStatus) {
      fail(t.key(k), "applies to role status only (role is " +
                         std::string(protocol::to_string(f.role)) + ")");
    }
  }
  if ((f.status_ok_value & ~f.status_ok_mask) != 0) {
    fail(t.key(t.has("status_ok_value") ? "status_ok_value" : "status_ok_mask"),
         message_hex(f.status_ok_value) + " has bits outside status_ok_mask " +
             message_hex(f.status_ok_mask) + ": (status & mask) == value could never hold");
  }
  return f;
}

void read_checksum(const Table& t, FrameChecksum* c) {
  if (const toml::node* n = t.node("kind")) {
    if (!n->is_string()) wrong_type(t.key("kind"), "a string", *n);
    const std::string& s = n->as_string()->get();
    if (!protocol::parse_checksum_kind(s, &c->kind)) {
      fail(t.key("kind"), "'" + s + "' is not one of " + protocol::checksum_kind_names());
    }
  }
  if (c->kind != ChecksumKind::kNone) {
    for (const std::string_view k : {"begin", "end", "position"}) t.require(k);
  }
  t.get("begin", &c->begin, kOffsetRange);
  t.get("end", &c->end, kOffsetRange);
  t.get("position", &c->position, kOffsetRange);
  t.get_enum("order", &c->order, kOrders);
  t.get("pad_to_multiple", &c->pad_to_multiple, kPadRange);
}

FrameLayout read_layout(const Table& t) {
  t.require("sync");
  t.require("length");
  t.require("fields");
  FrameLayout l;
  l.name = "custom";
  t.get("name", &l.name);
  l.sync = read_bytes(t, "sync");
  t.get("length", &l.length, kLengthRange);
  l.trailer = read_bytes(t, "trailer");
  l.optional_suffix = read_bytes(t, "optional_suffix");
  if (const toml::table* c = t.table("checksum")) {
    const Table ct(*c, t.key("checksum"),
                   {"kind", "begin", "end", "position", "order", "pad_to_multiple"});
    read_checksum(ct, &l.checksum);
  }
  const toml::array* fields = t.array("fields");
  for (std::size_t i = 0; i < fields->size(); ++i) {
    l.fields.push_back(read_field(*fields->get(i), index_key(t.key("fields"), i)));
  }
  return l;
}

// The keys of one serial line: "<prefix>device", "<prefix>baud", "<prefix>parity",
// "<prefix>stop_bits" and, when `has_data_bits`, "<prefix>data_bits" (the baud's own rule, the
// RTU's list of rates, is validate_settings()'s).
void read_serial_line(const Table& t, const std::string& prefix, bool has_data_bits,
                      SerialLineSettings* s) {
  t.get(prefix + "device", &s->device);
  t.get(prefix + "baud", &s->baud, kBaudRange);
  t.get_enum(prefix + "parity", &s->parity, kParities);
  t.get(prefix + "stop_bits", &s->stop_bits, kStopBitsRange);
  if (has_data_bits) t.get(prefix + "data_bits", &s->data_bits, kDataBitsRange);
}

void read_frame(const Table& t, FrameSettings* f) {
  const bool has_preset = t.has("preset");
  const bool has_layout = t.has("layout");
  if (has_preset && has_layout) {
    fail(t.path(), "set either frame.preset or frame.layout, not both");
  }
  t.get("preset", &f->preset);
  if (const toml::table* l = t.table("layout")) {
    const Table lt(*l, t.key("layout"),
                   {"name", "sync", "length", "fields", "checksum", "trailer", "optional_suffix"});
    f->layout = read_layout(lt);
    f->preset.clear();
  }
}

void read_model(const Table& t, ModelSettings* m) {
  t.get("path", &m->path);
  t.get("compensation", &m->compensation);
  t.get("bias_trim_x_dps", &m->bias_trim_x_dps);
  t.get("bias_trim_y_dps", &m->bias_trim_y_dps);
  t.get("bias_trim_z_dps", &m->bias_trim_z_dps);
  t.get("bias_capture_s", &m->bias_capture_s, kBiasCaptureRange);
  t.get("bias_capture_noise_dps_per_sqrt_hz", &m->bias_capture_noise_dps_per_sqrt_hz);
}

void read_can(const Table& t, CanSettings* c) {
  t.get("interface", &c->interface);
  t.get("node_id", &c->node_id, kNodeIdRange);
  t.get("extended_ids", &c->extended_ids);
  // Ids not given follow node_id.
  const protocol::CanLayoutIds ids = protocol::canopen_ids(c->node_id);
  c->rate_id = ids.rate;
  c->rate_z_id = ids.rate_z;
  c->aux_id = ids.aux;
  c->heartbeat_id = ids.heartbeat;
  c->error_id = ids.error;
  c->diagnostic_id = ids.diagnostic;
  const IntRange& id_range = c->extended_ids ? kExtendedIdRange : kStandardIdRange;
  t.get("rate_id", &c->rate_id, id_range, true);
  t.get("rate_z_id", &c->rate_z_id, id_range, true);
  t.get("z_frame", &c->z_frame);
  t.get("aux_id", &c->aux_id, id_range, true);
  t.get("heartbeat_id", &c->heartbeat_id, id_range, true);
  t.get("error_id", &c->error_id, id_range, true);
  t.get("diagnostic_id", &c->diagnostic_id, id_range, true);
  t.get("start_operational", &c->start_operational);
  t.get("sync_id", &c->sync_id, kStandardIdRange, true);
  t.get_enum("mode", &c->mode, kModes);
  t.get("decimation", &c->decimation, kDecimationRange);
  t.get("aux_period_ms", &c->aux_period_ms, kPeriodMsRange);
  t.get("heartbeat_period_ms", &c->heartbeat_period_ms, kPeriodMsRange);
  t.get("fd", &c->fd);
  t.get("sync_every", &c->sync_every, kSyncEveryRange);
  t.get("inhibit_time_100us", &c->inhibit_time_100us, kInhibitTimeRange);
  t.get("bitrate_bps", &c->bitrate_bps, kCanBitrateRange);
  t.get("gyro_rate_hz", &c->gyro_rate_hz, kBudgetRateHzRange);
  t.get("sync_rate_hz", &c->sync_rate_hz, kBudgetRateHzRange);
  t.get("allow_bus_load_over_90_percent", &c->allow_bus_load_over_90_percent);
}

void read_identity(const Table& t, IdentitySettings* i) {
  t.get("vendor_name", &i->vendor_name);
  t.get("vendor_url", &i->vendor_url);
  t.get("vendor_id", &i->vendor_id, kIdentityNumberRange, true);
  t.get("product_name", &i->product_name);
  t.get("model_name", &i->model_name);
  t.get("product_code", &i->product_code);
  t.get("product_number", &i->product_number, kIdentityNumberRange, true);
  t.get("revision_number", &i->revision_number, kIdentityNumberRange, true);
  t.get("serial_number", &i->serial_number, kIdentityNumberRange);
  t.get("hardware_version", &i->hardware_version);
}

void read_modbus(const Table& t, ModbusSettings* m) {
  t.get("tcp_enabled", &m->tcp_enabled);
  t.get("tcp_bind", &m->tcp_bind);
  t.get("tcp_port", &m->tcp_port, kTcpPortRange);
  t.get("max_clients", &m->max_clients, kMaxClientsRange);
  if (t.has("allow")) m->allow = read_strings(t, "allow");
  read_serial_line(t, "rtu_", false, &m->rtu);
  t.get("unit_id", &m->unit_id, kUnitIdRange);
  t.get_enum("word_order", &m->word_order, protocol::kModbusWordOrders);
}

Settings read_settings(const toml::table& root) {
  const Table top(root, "",
                  {"serial", "frame", "model", "can", "modbus", "record", "log", "identity"});
  Settings s;
  if (const toml::table* t = top.table("serial")) {
    read_serial_line(Table(*t, "serial", {"device", "baud", "parity", "stop_bits", "data_bits"}),
                     "", true, &s.serial);
  }
  if (const toml::table* t = top.table("frame")) {
    read_frame(Table(*t, "frame", {"preset", "layout"}), &s.frame);
  }
  if (const toml::table* t = top.table("model")) {
    read_model(Table(*t, "model",
                     {"path", "compensation", "bias_trim_x_dps", "bias_trim_y_dps",
                      "bias_trim_z_dps", "bias_capture_s", "bias_capture_noise_dps_per_sqrt_hz"}),
               &s.model);
  }
  if (const toml::table* t = top.table("can")) {
    read_can(Table(*t, "can",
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
                    "allow_bus_load_over_90_percent"}),
             &s.can);
  }
  if (const toml::table* t = top.table("modbus")) {
    read_modbus(Table(*t, "modbus",
                      {"tcp_enabled", "tcp_bind", "tcp_port", "max_clients", "allow", "rtu_device",
                       "rtu_baud", "rtu_parity", "rtu_stop_bits", "unit_id", "word_order"}),
                &s.modbus);
  }
  if (const toml::table* t = top.table("record")) {
    const Table record(*t, "record", {"path", "sample_rate_hz"});
    record.get("path", &s.record.path);
    record.get("sample_rate_hz", &s.record.sample_rate_hz);
  }
  if (const toml::table* t = top.table("log")) {
    Table(*t, "log", {"level"}).get_enum("level", &s.log.level, kLevels);
  }
  if (const toml::table* t = top.table("identity")) {
    read_identity(Table(*t, "identity",
                        {"vendor_name", "vendor_url", "vendor_id", "product_name", "model_name",
                         "product_code", "product_number", "revision_number", "serial_number",
                         "hardware_version"}),
                  &s.identity);
  }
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
  Settings settings;
  try {
    settings = read_settings(root);
  } catch (const KeyError& e) {
    return located(root, source_name, e.key, e.what);
  }
  if (Status valid = validate_settings(settings); !valid) {
    return located(root, source_name, valid.error().where, valid.error().what);
  }
  return settings;
}

}  // namespace gyrogate::config
