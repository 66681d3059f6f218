// The gateway's settings: every setting of the data path (serial input, gyro frame format,
// model, CAN output, Modbus server, recording, logging), their defaults and allowed ranges,
// TOML loading with validation, and TOML writing. config/gyrogate.toml is the annotated example; it
// holds the defaults below.
//
// TOML layout (every key optional; a missing key takes its default; an unknown key is an error):
//
//   [serial]  device = "/dev/ttyUSB0"   tty of the RS422 adapter, not empty
//             baud = 921600             [1, 4000000]; any rate, non-standard ones too
//             parity = "none"           none | even | odd
//             stop_bits = 1             1 | 2
//             data_bits = 8             8 (gyro frames are bytes)
//   [frame]   preset = "stim300_rate"   one of protocol::frame_preset_names()
//     or      [frame.layout]            a declarative protocol::FrameLayout (not both):
//             name = "custom", sync = [0x..] (required), length (required, [1, 1024]),
//             trailer = [], optional_suffix = [],
//             [frame.layout.checksum] kind = "none" | sum8 | xor8 | crc8 | crc16_ccitt |
//                 crc16_modbus | crc32_mpeg2 | sum16_be; begin, end, position (required unless
//                 kind = "none"); order = "big" | "little"; pad_to_multiple = 1 ([0, 64])
//             [[frame.layout.fields]] name, role, offset, type (required); order = "big";
//                 scale = 1.0; physical_offset = 0.0; counter_modulus = 0; counter_step = 1;
//                 status_ok_mask = 0xFFFF, status_ok_value = 0x000 ([0, 0xFFFF], role status
//                 only: "all OK" is (status & mask) == value; value within mask)
//             The layout must pass protocol::FrameLayout::validate().
//   [model]   path = ""                 model file from gyrocal; "" = no model (bypass)
//             compensation = true       false: publish the raw rates even with a model
//             bias_trim_x_dps = 0.0     [-3.2767, 3.2767] (kBiasTrimMaxDps): a residual bias
//             bias_trim_y_dps = 0.0     subtracted from the published rate of the axis, with
//             bias_trim_z_dps = 0.0
//                                       or without compensation (raw rates are not trimmed);
//                                       the Modbus register holds it in steps of 1e-4 deg/s
//             bias_capture_s = 5        [1, 60]: seconds a bias capture averages (Modbus
//                                       command 4 / 5, CANopen object 0x2100)
//             bias_capture_noise_dps_per_sqrt_hz = 0.0025  (0, 1]: the gyro's white noise
//                                       density, for the capture's motion rule
//   [can]     interface = "can0"        1 to 15 characters
//             node_id = 1               [1, 127]; the default of each id below; also the
//                                       CANopen node id (SDO 0x600 / 0x580 + node_id)
//             start_operational = true  true: the node enters NMT operational by itself after
//                                       its boot-up message (and sends PDOs at once); false:
//                                       pre-operational until a master's NMT "start"
//             rate_id, rate_z_id, aux_id, heartbeat_id, error_id, diagnostic_id
//                                       default: CANopen ids of node_id (0x180 / 0x380 /
//                                       0x280 / 0x700 / 0x080 / 0x480 + node_id); [0, 0x7FF], or
//                                       [0, 0x1FFFFFFF] with extended_ids; pairwise distinct
//                                       and, for 11-bit ids, not sync_id
//             z_frame = true            send the z rate frame when the gyro's frame has z
//             extended_ids = false      29-bit ids for the five output frames
//             sync_id = 0x080           [0, 0x7FF], 11-bit SYNC id listened to in mode "sync"
//             mode = "every_sample"     every_sample | decimated | averaged | sync
//             decimation = 10           [1, 65535]: N of decimated and averaged
//             aux_period_ms = 100       [0, 65535]; 0 = no aux frame
//             heartbeat_period_ms = 1000  [0, 65535]; 0 = no heartbeat
//             fd = false                send the frames as CAN FD frames
//             sync_every = 1            [1, 240]: in mode "sync", the rate frames answer every
//                                       n-th SYNC (CiA 301 TPDO transmission type n)
//             inhibit_time_100us = 0    [0, 65535]: the least time between two rate frames, in
//                                       units of 100 us (TPDO1 / TPDO3 sub 3); 0 = none
//   [identity] what the gateway says it is on CAN (0x1008, 0x1009, 0x1018) and Modbus (device
//             identification); every string 1 to kIdentityTextMax printable ASCII characters
//             vendor_name = "gyrogate project"   Modbus VendorName, EDS VendorName
//             vendor_url = kIdentityNotSet...    Modbus VendorUrl
//             vendor_id = 0             [0, 0xFFFFFFFF] CANopen 0x1018 sub 1 (CiA vendor id);
//                                       0 = not set (warned at start)
//             product_name = "gyrogate" 0x1008, Modbus ProductName, EDS ProductName
//             model_name = "gyrogate MEMS gyro gateway"  Modbus ModelName, EDS Description
//             product_code = "GYROGATE" Modbus ProductCode, EDS OrderCode
//             product_number = 0x47470001  0x1018 sub 2 (CiA 301 "product code")
//             revision_number = 0       0x1018 sub 3; 0 = the build's major << 16 | minor
//             serial_number = 0         0x1018 sub 4; 0 = not set (warned at start)
//             hardware_version = "RS422 + SocketCAN host"  0x1009
//             bitrate_bps = 0           [0, 1000000]: the bus's bit rate for the bus budget
//                                       (config/can_bus_budget.hpp) when the kernel reports
//                                       none (vcan); 0 = unknown; the kernel's wins
//             gyro_rate_hz = 2000       [1, 100000]: the gyro's output rate the budget assumes
//             sync_rate_hz = 1000       [1, 100000]: SYNC frames a second the budget assumes
//                                       in mode "sync"
//             allow_bus_load_over_90_percent = false  true: start (and accept settings) with
//                                       a worst-case bus load above 90 % (a warning only)
//   [modbus]  tcp_enabled = true        serve Modbus TCP
//             tcp_bind = "127.0.0.1"    IPv4 address a.b.c.d to listen on (no leading zeros);
//                                       "0.0.0.0" = every interface; no other 0.x.x.x
//                                       (libmodbus 3.1.6 binds any address starting with '0'
//                                       to every interface)
//             tcp_port = 1502           [1, 65535]
//             max_clients = 16          [1, 64]: TCP connections served at once
//             allow = []                TCP clients allowed: IPv4 addresses "a.b.c.d" or
//                                       networks "a.b.c.d/n" (n in [0, 32], no host bits
//                                       set); [] = every client
//             rtu_device = ""           tty of the Modbus RTU port; "" = no RTU; not
//                                       serial.device
//             rtu_baud = 19200          one of kModbusRtuBauds (the rates libmodbus 3.1.6
//                                       sets; any other would silently become 9600)
//             rtu_parity = "even"       none | even | odd (Modbus serial line default: even)
//             rtu_stop_bits = 1         1 | 2
//             unit_id = 1               [1, 247]: the gateway's Modbus unit id (RTU address)
//             word_order = "ABCD"       ABCD | BADC | CDAB | DCBA: the order of every 32-bit
//                                       register value (protocol/modbus_word_order.hpp)
//             TCP and RTU may both be on; both off = no Modbus server.
//   [record]  path = ""                 recording CSV of decoded raw samples; "" = off
//             sample_rate_hz = 0        nominal rate: time_s = frame counter / rate; 0 = off
//   [log]     level = "info"            trace | debug | info | warn | error | critical | off
//
// Errors name the key as a dotted path (with [i] for array elements), the value and the
// allowed range or values, for example
//   "serial.baud: 0 is out of range [1, 4000000]"
//   "can.mode: 'often' is not one of every_sample, decimated, averaged, sync".
//
// The functions live one concept a file: config/settings_read.cpp (load_settings),
// config/settings_validate.cpp (validate_settings), config/settings_write.cpp (to_toml),
// config/settings.cpp (the names and the layouts the settings give); the messages' wording is
// shared by the reader and the validation (config/settings_messages.hpp).
//
// Plain data and pure functions; no I/O (the caller reads and writes files). Thread-safe as
// plain values are.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/expected.hpp"
#include "protocol/can_layout.hpp"
#include "protocol/frame_layout.hpp"
#include "protocol/modbus_word_order.hpp"
#include "protocol/serial_line.hpp"

namespace gyrogate::config {

// An inclusive range of integer values.
struct IntRange {
  std::int64_t min;
  std::int64_t max;
};

inline constexpr IntRange kBaudRange{1, 4'000'000};
inline constexpr IntRange kStopBitsRange{1, 2};
inline constexpr IntRange kDataBitsRange{8, 8};
inline constexpr IntRange kNodeIdRange{1, 127};
inline constexpr IntRange kBiasCaptureRange{1, 60};  // seconds
inline constexpr double kBiasNoiseMaxDpsPerSqrtHz = 1.0;
inline constexpr IntRange kStandardIdRange{0, protocol::kCanMaxStandardId};
inline constexpr IntRange kExtendedIdRange{0, protocol::kCanMaxExtendedId};
inline constexpr IntRange kDecimationRange{1, 65535};
inline constexpr IntRange kPeriodMsRange{0, protocol::kCanMaxPeriodMs};
inline constexpr IntRange kCanBitrateRange{0, 1'000'000};  // classic / FD nominal, bit/s
inline constexpr IntRange kBudgetRateHzRange{1, 100'000};
inline constexpr std::size_t kMaxInterfaceNameLength = 15;  // IFNAMSIZ - 1
inline constexpr IntRange kTcpPortRange{1, 65535};
inline constexpr IntRange kMaxClientsRange{1, 64};
inline constexpr IntRange kUnitIdRange{1, 247};         // 0 is broadcast, 248..255 reserved
inline constexpr IntRange kSyncEveryRange{1, 240};      // CiA 301 synchronous transmission types
inline constexpr IntRange kInhibitTimeRange{0, 65535};  // 100 us units (UNSIGNED16)
inline constexpr IntRange kIdentityNumberRange{0, 0xFFFFFFFF};
inline constexpr std::size_t kIdentityTextMax = 100;  // characters of an identity string
// The default of identity.vendor_url: says that it must be set (no address is made up).
inline constexpr std::string_view kIdentityNotSetUrl = "not set: identity.vendor_url";
// The bias trims: +-32767 steps of 1e-4 deg/s (the Modbus bias_trim_* registers, int16).
inline constexpr double kBiasTrimMaxDps = 3.2767;
// The baud rates libmodbus 3.1.6 can set on Linux (_modbus_rtu_connect maps them to B*
// constants; it replaces any other rate by 9600 without an error).
inline constexpr std::array<std::uint32_t, 23> kModbusRtuBauds = {
    110,     300,     600,     1200,    2400,    4800,    9600,   19200,
    38400,   57600,   115200,  230400,  460800,  500000,  576000, 921600,
    1000000, 1152000, 1500000, 2500000, 3000000, 3500000, 4000000};

// The serial line parity of [serial] and [modbus] (protocol/serial_line.hpp; the gateway's
// serial port takes the same type).
using protocol::Parity;

// How rate frames are triggered.
enum class CanTxMode : std::uint8_t {
  kEverySample,  // one rate frame per gyro sample
  kDecimated,    // every N-th sample (N = decimation)
  kAveraged,     // the mean of each N samples
  kSync,         // one frame set per received SYNC frame (sync_id), with the latest sample
};

enum class LogLevel : std::uint8_t { kTrace, kDebug, kInfo, kWarn, kError, kCritical, kOff };

// One asynchronous serial line: the gyro's port ([serial]: device, baud, parity, stop_bits,
// data_bits) and the Modbus RTU port ([modbus]: rtu_device, rtu_baud, rtu_parity, rtu_stop_bits;
// 8 data bits, no key). The defaults are each line's (Settings::serial, ModbusSettings::rtu).
struct SerialLineSettings {
  std::string device;      // the tty; [serial] not empty, [modbus] "" = no RTU port
  std::uint32_t baud = 0;  // [serial] kBaudRange, [modbus] one of kModbusRtuBauds
  Parity parity = Parity::kNone;
  std::uint8_t stop_bits = 1;  // kStopBitsRange
  std::uint8_t data_bits = 8;  // kDataBitsRange

  friend bool operator==(const SerialLineSettings&, const SerialLineSettings&) = default;
};

// Exactly one of: a preset name (layout empty), or a declarative layout (preset empty).
struct FrameSettings {
  std::string preset = "stim300_rate";
  std::optional<protocol::FrameLayout> layout;

  friend bool operator==(const FrameSettings&, const FrameSettings&) = default;
};

struct ModelSettings {
  std::string path;          // "" = no model: rates pass through
  bool compensation = true;  // false: bypass the model even when one is loaded
  // Subtracted from the published rate of each axis; [-kBiasTrimMaxDps, kBiasTrimMaxDps].
  double bias_trim_x_dps = 0.0;
  double bias_trim_y_dps = 0.0;
  double bias_trim_z_dps = 0.0;

  std::uint32_t bias_capture_s = 5;  // kBiasCaptureRange
  // The gyro's white noise (angle random walk) for the bias capture's motion rule;
  // (0, kBiasNoiseMaxDpsPerSqrtHz]. Default: the STIM300's 0.15 deg/sqrt(h).
  double bias_capture_noise_dps_per_sqrt_hz = 0.0025;
  friend bool operator==(const ModelSettings&, const ModelSettings&) = default;
};

struct CanSettings {
  std::string interface = "can0";
  std::uint8_t node_id = 1;  // kNodeIdRange
  std::uint32_t rate_id = protocol::kCanDefaultRateId;
  // The z rate frame: sent after each rate frame when the gyro's frame has z and z_frame.
  bool z_frame = true;
  std::uint32_t rate_z_id = protocol::kCanDefaultRateZId;
  std::uint32_t aux_id = protocol::kCanDefaultAuxId;
  std::uint32_t heartbeat_id = protocol::kCanDefaultHeartbeatId;
  std::uint32_t error_id = protocol::kCanDefaultErrorId;
  std::uint32_t diagnostic_id = protocol::kCanDefaultDiagnosticId;
  bool start_operational = true;
  bool extended_ids = false;
  std::uint32_t sync_id = protocol::kCanSyncId;  // kStandardIdRange
  CanTxMode mode = CanTxMode::kEverySample;
  std::uint32_t decimation = 10;             // kDecimationRange
  std::uint32_t aux_period_ms = 100;         // kPeriodMsRange
  std::uint32_t heartbeat_period_ms = 1000;  // kPeriodMsRange
  bool fd = false;
  std::uint32_t sync_every = 1;          // kSyncEveryRange: mode sync answers every n-th SYNC
  std::uint32_t inhibit_time_100us = 0;  // kInhibitTimeRange: least time between rate frames
  // The bus budget (config/can_bus_budget.hpp).
  std::uint32_t bitrate_bps = 0;      // kCanBitrateRange; 0 = unknown (the kernel's wins)
  std::uint32_t gyro_rate_hz = 2000;  // kBudgetRateHzRange
  std::uint32_t sync_rate_hz = 1000;  // kBudgetRateHzRange
  bool allow_bus_load_over_90_percent = false;

  friend bool operator==(const CanSettings&, const CanSettings&) = default;
};

struct ModbusSettings {
  bool tcp_enabled = true;
  std::string tcp_bind = "127.0.0.1";  // IPv4 a.b.c.d; "0.0.0.0" = every interface
  std::uint16_t tcp_port = 1502;       // kTcpPortRange
  std::uint8_t max_clients = 16;       // kMaxClientsRange
  std::vector<std::string> allow;      // "a.b.c.d" or "a.b.c.d/n"; empty = every client
  // The RTU port: rtu_device ("" = no RTU port), rtu_baud, rtu_parity (the Modbus serial line
  // default: even), rtu_stop_bits.
  SerialLineSettings rtu{.device = "", .baud = 19200, .parity = Parity::kEven};
  std::uint8_t unit_id = 1;  // kUnitIdRange
  protocol::ModbusWordOrder word_order = protocol::ModbusWordOrder::kABCD;

  friend bool operator==(const ModbusSettings&, const ModbusSettings&) = default;
};

struct RecordSettings {
  std::string path;  // "" = no recording
  // The gyro's nominal output rate: with it (and a frame counter) the recording's time_s is the
  // sample time, counter x 1 / rate, and the arrival time a column of its own; 0 = off (time_s is
  // the arrival time). 0 or 1 to 100000.
  double sample_rate_hz = 0.0;

  friend bool operator==(const RecordSettings&, const RecordSettings&) = default;
};

// What identifies the unit (protocol/device_identity.hpp; config/identity.hpp builds it). The
// numbers 0 mean "not set": a deployment sets vendor_id (its CiA vendor id) and serial_number
// (one per unit), and the gateway warns at start while they are 0.
struct IdentitySettings {
  std::string vendor_name = "gyrogate project";
  std::string vendor_url = std::string(kIdentityNotSetUrl);
  std::uint32_t vendor_id = 0;
  std::string product_name = "gyrogate";
  std::string model_name = "gyrogate MEMS gyro gateway";
  std::string product_code = "GYROGATE";
  std::uint32_t product_number = 0x47470001;  // "GG", 1
  std::uint32_t revision_number = 0;          // 0 = the build's version
  std::uint32_t serial_number = 0;
  std::string hardware_version = "RS422 + SocketCAN host";

  friend bool operator==(const IdentitySettings&, const IdentitySettings&) = default;
};

struct LogSettings {
  LogLevel level = LogLevel::kInfo;

  friend bool operator==(const LogSettings&, const LogSettings&) = default;
};

struct Settings {
  SerialLineSettings serial{.device = "/dev/ttyUSB0", .baud = 921600, .parity = Parity::kNone};
  FrameSettings frame;
  ModelSettings model;
  CanSettings can;
  ModbusSettings modbus;
  RecordSettings record;
  LogSettings log;
  IdentitySettings identity;

  friend bool operator==(const Settings&, const Settings&) = default;
};

// Checks every range and cross-field rule listed at the top of this file. The Error's `where`
// is the dotted key ("serial.baud", "can.aux_id", "frame.layout", "modbus.allow[1]"), `what`
// the violated rule with the value and the range. Done when the settings are usable.
[[nodiscard]] Status validate_settings(const Settings& settings);

// Parses TOML text (source_name names it in messages, e.g. the file path) and validates it.
// Every failure comes back as an Error whose `where` is "<source_name>:<line>: <key>" (the line
// of the offending key or, for a missing key, of its table; the line is left out when unknown)
// and whose `what` is the rule, e.g. where "gyrogate.toml:3: serial.baud", what "0 is out of
// range [1, 4000000]". A TOML syntax error gives where "<source_name>:<line>:<column>" and
// what "TOML syntax error: ...".
[[nodiscard]] Expected<Settings> load_settings(std::string_view toml_text,
                                               std::string_view source_name);

// Which of the six node-dependent CAN ids (rate_id, rate_z_id, aux_id, heartbeat_id, error_id,
// diagnostic_id) to_toml() writes.
enum class CanIdKeys : std::uint8_t {
  kEvery,       // all six: the effective ids (gyrogate --print-config)
  kNonDefault,  // only those that differ from node_id's CANopen defaults (protocol::canopen_ids):
                // the others are left out and follow node_id when read back, so that a node_id
                // edited by hand later moves them (the saved file, config/settings_file.hpp);
                // all six with extended_ids, whose ids do not follow the node id (set_node_id)
};

// TOML text that load_settings() reads back as `settings` (equal by operator==): a header
// comment line, then the tables as toml++ formats them (keys in alphabetical order in each table,
// CAN ids, frame bytes and status rules in hexadecimal, each double as the shortest text that
// reads back as the same number). Every key is written, except the CAN ids `can_ids` leaves out.
// The same settings give the same text. Precondition: validate_settings(settings) is Done
// (otherwise the text may not load).
[[nodiscard]] std::string to_toml(const Settings& settings, CanIdKeys can_ids = CanIdKeys::kEvery);

// The frame layout the settings describe: the declarative one, or the preset's. An unknown
// preset gives an empty layout (which fails validate()).
[[nodiscard]] protocol::FrameLayout resolved_frame_layout(const FrameSettings& frame);

// The CAN output layout of these settings (ids, kind, aux and heartbeat periods).
[[nodiscard]] protocol::CanLayout can_layout(const CanSettings& can);

// Names as the TOML file spells them (Parity: protocol::to_string).
[[nodiscard]] std::string_view to_string(CanTxMode mode);
[[nodiscard]] std::string_view to_string(LogLevel level);

}  // namespace gyrogate::config
