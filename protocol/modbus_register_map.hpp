// The gateway's Modbus register map as one table per register kind: the input registers
// (function 04, what the gateway measures and counts) and the holding registers (functions 03,
// 06, 16: what a user changes in the field). The encoders, the write validation and the
// Markdown documentation (generate_register_map_markdown(), printed by
// `gyrogate --print-register-map` and copied into docs/register-map.md) are all derived from these
// tables; no address is written anywhere else except the two constants below that the
// validation treats specially (unlock and command).
//
// Addresses are the 0-based PDU addresses of the Modbus application protocol (what libmodbus
// takes). Tools that count from 1 show input register N as 30001 + N and holding register N as
// 40001 + N.
//
// Data types (every register is 16 bits; a register's high byte goes first on the wire):
// - uint16, int16: one register; int16 is two's complement.
// - Scaled int16 (input registers *_i16, holding bias_trim_*): physical = raw * scale.
//   Encoding rounds half away from zero and saturates at +-32767; 0x8000 (-32768) means "not
//   available" (the value is NaN, e.g. no temperature in the gyro's frame, or no sample yet).
// - float32 and uint32: two registers in the configured word order (holding register
//   word_order, TOML modbus.word_order; see protocol/modbus_word_order.hpp), the same order for
//   every 32-bit value of both tables. A NaN float32 is the quiet NaN 0x7FC00000 (no sample
//   yet). The counters are uint64 inside the gateway; a uint32 register holds the low 32 bits
//   (it wraps modulo 2^32).
// - string: 2 ASCII characters per register, the first in the high byte, padded with NUL.
//
// Reads (validate_read): any range inside the table, 1 to 125 registers; a range that reads
// one half of a 32-bit value is allowed (the client gets what it asked for). A range that
// leaves the table is exception 0x02 ILLEGAL DATA ADDRESS; a count of 0 or more than 125 is
// 0x03 ILLEGAL DATA VALUE (the Modbus specification's order of checks). Reads never need the
// unlock.
//
// Writes (validate_holding_write), checked in this order; the first failure decides and
// NOTHING changes (a multi-register write is all or nothing, the unlock state included):
//   1. count 1 to 123, else 0x03 ILLEGAL DATA VALUE;
//   2. every address of [address, address + count) is a holding register and no 32-bit
//      register is written by halves, else 0x02 ILLEGAL DATA ADDRESS;
//   3. the unlock: a write that includes the unlock register applies its value first (it is
//      register 0, so it is always the first of the write). A write that touches any other
//      register needs the configuration unlocked after that, else 0x01 ILLEGAL FUNCTION. The
//      Modbus specification gives 0x01 for "the server is in the wrong state to process a
//      request of this type"; 0x03 would hide a locked gateway behind "bad value", 0x04
//      (unrecoverable failure) and 0x06 (busy, retry later) would send clients into retries.
//      Every holding register but the unlock register needs the unlock, the command register
//      included: saving, reloading the model and resetting counters change what the gateway
//      publishes or destroy diagnostic evidence;
//   4. every value in its register's range, and then the cross-field rules of
//      validate_holding_values() on the complete result, else 0x03 ILLEGAL DATA VALUE.
// 32-bit values of a write are decoded in the word order in force when the request arrives;
// a new word order written in the same request applies from the next request on.
//
// Command register: write 1 save configuration, 2 reload the model file, 3 reset counters,
// 4 capture the bias, 5 capture the bias and save, 6 restart the CANopen node; 0
// does nothing (so a block read-modify-write is harmless); it always reads 0. A write that
// sets configuration registers and the command applies the values first, then runs the
// command (so "save" saves the new values).
//
// Plain data and pure functions; no I/O, no clock reads, no state: callable from any thread.
//
// One concept a file: protocol/modbus_register_map.cpp (the tables, lookups and encoders),
// protocol/modbus_register_checks.cpp (validate_read, validate_holding_write,
// validate_holding_values), protocol/modbus_register_doc.cpp (generate_register_map_markdown).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "protocol/can_layout.hpp"
#include "protocol/modbus_unlock.hpp"
#include "protocol/modbus_word_order.hpp"

namespace gyrogate::protocol {

// ---- constants ------------------------------------------------------------------------------

// Input register map_version: +1 whenever an address or a meaning changes.
// 2: the z axis (input registers 56..63, holding registers 22..25) and status bit 11; CANopen
// and bias capture (input registers 64..79, holding registers 32..36, status bits 9 and 10).
// 3: the trained envelope (status bits 7 and 12, input registers 80..81).
// 4: the CAN bus budget and queue-full drops (input registers 82..87).
inline constexpr std::uint16_t kModbusMapVersion = 4;

inline constexpr std::uint16_t kModbusInputRegisterCount = 88;    // addresses 0..87
inline constexpr std::uint16_t kModbusHoldingRegisterCount = 37;  // addresses 0..36

// Holding registers with rules of their own in validate_holding_write().
inline constexpr std::uint16_t kModbusHoldingUnlock = 0;
inline constexpr std::uint16_t kModbusHoldingCommand = 1;

// Request sizes of the Modbus application protocol (libmodbus MODBUS_MAX_READ_REGISTERS,
// MODBUS_MAX_WRITE_REGISTERS).
inline constexpr std::uint16_t kModbusMaxReadRegisters = 125;
inline constexpr std::uint16_t kModbusMaxWriteRegisters = 123;

// Scaled int16 registers.
inline constexpr std::uint16_t kModbusInt16NotAvailable = 0x8000;
inline constexpr std::int16_t kModbusInt16Max = 32767;
inline constexpr double kModbusRateDpsPerLsb = 0.01;  // *_dps_i16 input registers
inline constexpr double kModbusTemperatureDegCPerLsb = 0.01;
inline constexpr double kModbusBiasTrimDpsPerLsb = 1e-4;   // bias_trim_* holding registers
inline constexpr double kModbusBiasTrimLsbPerDps = 10000;  // 1 / kModbusBiasTrimDpsPerLsb

// The model identity string: up to 32 ASCII characters in 16 registers.
inline constexpr std::size_t kModbusModelIdentityLength = 32;

// Input register `status`: bits 0-7 are the kCanStatus* bits of protocol/can_layout.hpp (the
// same byte as the CAN rate frame's status), bits 8-15 are these; the gateway sets them all.
inline constexpr std::uint16_t kModbusStatusConfigUnlocked = 1U << 8;  // holding writes open
inline constexpr std::uint16_t kModbusStatusBiasCapture = 1U << 9;     // a bias capture runs
inline constexpr std::uint16_t kModbusStatusCanDown = 1U << 10;  // CAN interface missing / down
// The gyro's frame has a z rate that no model compensates (the model file has no z axis, e.g.
// a schema-1 file trained on x and y): z is published raw (minus its trim) while x and y are
// compensated.
inline constexpr std::uint16_t kModbusStatusZUncompensated = 1U << 11;
// The latest sample lay outside the model's trained envelope (kCanStatusOutOfEnvelope of its
// own frame; bit 7 carries the published frame's).
inline constexpr std::uint16_t kModbusStatusOutOfEnvelope = 1U << 12;
// Bits 13-15 are reserved and 0.

// Exception codes of the Modbus application protocol (libmodbus MODBUS_EXCEPTION_*; pass the
// number to modbus_reply_exception()).
enum class ModbusExceptionCode : std::uint8_t {
  kIllegalFunction = 0x01,      // here: configuration writes are locked
  kIllegalDataAddress = 0x02,   // an address outside the table, or half of a 32-bit register
  kIllegalDataValue = 0x03,     // a count or a value out of range, a cross-field rule
  kServerDeviceFailure = 0x04,  // not produced here (the daemon's own failures)
};

// The command register's values.
enum class ModbusCommand : std::uint16_t {
  kNone = 0,
  kSaveConfiguration = 1,   // write the running settings to the configuration file
  kReloadModel = 2,         // load the model file again (as SIGHUP)
  kResetCounters = 3,       // zero the frame, CAN and Modbus counters of the input registers
  kCaptureBias = 4,         // average the next bias_capture_s seconds, set the bias trims
  kCaptureBiasAndSave = 5,  // the same, then save the configuration
  kRestartNode = 6,         // restart the CANopen node as NMT reset node (a new node id applies)
};

enum class ModbusRegisterType : std::uint8_t { kUint16, kInt16, kUint32, kFloat32, kString };

enum class ModbusTable : std::uint8_t { kInputRegisters, kHoldingRegisters };

// ---- the tables -----------------------------------------------------------------------------

// One entry of a table. Holding registers only: [min, max] is the register's own range of raw
// values (int16: signed; uint32: the whole pair), before cross-field rules; hex says that the
// documentation prints the range in hexadecimal.
struct ModbusRegister {
  std::string_view name;  // C identifier, unique within the table
  std::uint16_t address = 0;
  std::uint16_t count = 1;  // registers: 1, 2 (uint32, float32) or more (string)
  ModbusRegisterType type = ModbusRegisterType::kUint16;
  double scale = 1.0;     // physical unit per LSB (scaled int16), else 1
  std::string_view unit;  // "deg/s", "degC", "ms", "s" or empty
  std::int64_t min = 0;
  std::int64_t max = 0;
  bool hex = false;
  std::string_view description;  // one sentence or a few; no '|' and no line break
};

// The tables, in address order; the registers of each table cover [0, its count) without gap
// or overlap.
[[nodiscard]] std::span<const ModbusRegister> modbus_input_registers();
[[nodiscard]] std::span<const ModbusRegister> modbus_holding_registers();
[[nodiscard]] std::span<const ModbusRegister> modbus_registers(ModbusTable table);

// The register called `name`, or nullptr.
[[nodiscard]] const ModbusRegister* find_modbus_register(ModbusTable table, std::string_view name);
// The register that contains `address` (for a 32-bit register: either half), or nullptr.
[[nodiscard]] const ModbusRegister* modbus_register_at(ModbusTable table, std::uint16_t address);

[[nodiscard]] std::string_view to_string(ModbusRegisterType type);  // "uint16", "float32", ...
[[nodiscard]] std::string_view to_string(ModbusCommand command);    // "save_configuration", ...

// ---- input registers ------------------------------------------------------------------------

// What the input registers publish; the gateway fills it (plain, trivially copyable: it can
// travel through a seqlock or a double buffer). Rates and the temperature are NaN while not
// available.
struct ModbusInputValues {
  double rate_x_dps = std::numeric_limits<double>::quiet_NaN();      // published (corrected)
  double rate_y_dps = std::numeric_limits<double>::quiet_NaN();      // published (corrected)
  double raw_rate_x_dps = std::numeric_limits<double>::quiet_NaN();  // as decoded from the gyro
  double raw_rate_y_dps = std::numeric_limits<double>::quiet_NaN();
  // z: NaN while there is no sample, and always when the gyro's frame has no z rate.
  double rate_z_dps = std::numeric_limits<double>::quiet_NaN();
  double raw_rate_z_dps = std::numeric_limits<double>::quiet_NaN();
  double temp_degC = std::numeric_limits<double>::quiet_NaN();
  std::uint16_t status = 0;            // kCanStatus* bits 0-7, kModbusStatus* bits 8-15
  std::uint16_t fault_code = 0;        // the active CanFaultCode, 0 = none
  std::uint16_t model_generation = 0;  // +1 per model (re)load, wraps; 0 = none loaded yet
  std::uint64_t published_samples = 0;
  std::uint64_t good_frames = 0;
  std::uint64_t bad_checksums = 0;
  std::uint64_t bytes_skipped = 0;  // skipped while resynchronising
  std::uint64_t lost_frames = 0;    // gaps in the gyro's frame counter
  std::uint64_t can_frames_sent = 0;
  std::uint64_t can_frames_dropped = 0;
  std::uint64_t modbus_requests = 0;    // requests answered, exceptions included
  std::uint64_t modbus_exceptions = 0;  // exception responses sent
  std::uint64_t uptime_s = 0;
  std::uint16_t rate_axes = 0;         // rate fields of the gyro's frame layout: 1, 2 or 3
  std::uint16_t compensated_axes = 0;  // bit 0 x, bit 1 y, bit 2 z: compensated by a model
  // The loaded model's identity (e.g. its file name or content hash), NUL-padded; set it with
  // set_model_identity().
  std::array<char, kModbusModelIdentityLength> model_identity{};
  std::uint16_t nmt_state = kCanNmtOperational;
  std::uint16_t bias_capture_result = 0;  // see the register's description
  std::array<double, 3> bias_capture_dps = {std::numeric_limits<double>::quiet_NaN(),
                                            std::numeric_limits<double>::quiet_NaN(),
                                            std::numeric_limits<double>::quiet_NaN()};
  std::array<double, 3> bias_capture_u_dps = {std::numeric_limits<double>::quiet_NaN(),
                                              std::numeric_limits<double>::quiet_NaN(),
                                              std::numeric_limits<double>::quiet_NaN()};
  double bias_capture_s = 0.0;
  std::uint64_t out_of_envelope_samples = 0;  // samples outside the trained envelope
  // The CAN bus budget (config/can_bus_budget.hpp) of the settings in force.
  std::uint16_t can_bus_load_permille = 0;  // worst case, 0.1 % steps; 0 = bit rate unknown
  std::uint16_t can_frames_per_s = 0;       // configured frames a second, saturated at 65535
  std::uint64_t can_bitrate_bps = 0;        // the bit rate the budget used; 0 = unknown
  std::uint64_t can_queue_full_drops = 0;   // frames dropped on a full queue (ENOBUFS, EAGAIN)
};

// Stores `identity` in values.model_identity: the first 32 characters, every character
// outside printable ASCII (0x20..0x7E) replaced by '?', the rest NUL.
void set_model_identity(ModbusInputValues& values, std::string_view identity);

// The whole input table for `order` (the 32-bit values in that order, word_order = order,
// map_version = kModbusMapVersion). No allocation.
[[nodiscard]] std::array<std::uint16_t, kModbusInputRegisterCount> encode_input_registers(
    const ModbusInputValues& values, ModbusWordOrder order);

// round(physical / scale) as a register (half away from zero), saturated to +-32767;
// kModbusInt16NotAvailable for a NaN. +-infinity saturate.
[[nodiscard]] std::uint16_t encode_modbus_scaled_int16(double physical, double scale);
// The characters of string registers up to the first NUL.
[[nodiscard]] std::string decode_modbus_string(std::span<const std::uint16_t> registers);

// ---- holding registers ----------------------------------------------------------------------

// What the holding registers configure (the unlock and command registers are not values).
// Defaults: those of config::Settings.
struct ModbusHoldingValues {
  bool compensation = true;
  std::uint8_t can_mode = 0;                 // 0 every_sample, 1 decimated, 2 averaged, 3 sync
  std::uint16_t decimation = 10;             // [1, 65535]
  std::uint16_t aux_period_ms = 100;         // 0 = no aux frame
  std::uint16_t heartbeat_period_ms = 1000;  // 0 = no heartbeat
  bool extended_ids = false;
  ModbusWordOrder word_order = ModbusWordOrder::kABCD;
  std::uint8_t unit_id = 1;          // [1, 247]
  std::int16_t bias_trim_x_lsb = 0;  // kModbusBiasTrimDpsPerLsb; [-32767, 32767]
  std::int16_t bias_trim_y_lsb = 0;
  std::int16_t bias_trim_z_lsb = 0;
  std::uint32_t rate_id = kCanDefaultRateId;
  bool z_frame = true;
  std::uint32_t rate_z_id = kCanDefaultRateZId;
  std::uint32_t aux_id = kCanDefaultAuxId;
  std::uint32_t heartbeat_id = kCanDefaultHeartbeatId;
  std::uint32_t error_id = kCanDefaultErrorId;
  std::uint32_t sync_id = kCanSyncId;  // 11-bit
  std::uint8_t node_id = 1;            // [1, 127]
  bool start_operational = true;
  std::uint32_t diagnostic_id = kCanDefaultDiagnosticId;
  std::uint16_t bias_capture_s = 5;  // [1, 60]

  friend bool operator==(const ModbusHoldingValues&, const ModbusHoldingValues&) = default;
};

// std::nullopt when the values are consistent, else one message naming the register, the
// value and the rule: can_mode <= 3, decimation >= 1, unit_id in [1, 247], bias trims in
// [-32767, 32767], rate/rate_z/aux/heartbeat/error ids in [0, 0x7FF] (or [0, 0x1FFFFFFF] with
// extended_ids) and pairwise distinct, sync_id in [0, 0x7FF], and with 11-bit ids no id equal
// to sync_id. The same rules as config::validate_settings() for these keys.
[[nodiscard]] std::optional<std::string> validate_holding_values(const ModbusHoldingValues& v);

// The whole holding table: the values (32-bit ones in values.word_order), the unlock register
// as unlock.register_value(now), the command register 0. No allocation.
[[nodiscard]] std::array<std::uint16_t, kModbusHoldingRegisterCount> encode_holding_registers(
    const ModbusHoldingValues& values, const ModbusUnlock& unlock,
    ModbusUnlock::Clock::time_point now);

// A refused request: the exception to answer with, and a reason for the log that names the
// register and the rule (e.g. "holding register 12 (rate_id): 0x800 is out of range ...").
struct ModbusRejection {
  ModbusExceptionCode code = ModbusExceptionCode::kIllegalDataAddress;
  std::string reason;
};

// An accepted write: the holding values after it (equal to the current ones when only the
// unlock or the command register was written), the command to run after applying them, and
// the unlock state to keep.
struct ModbusWriteAccepted {
  ModbusHoldingValues values;
  ModbusCommand command = ModbusCommand::kNone;
  ModbusUnlock unlock;
};

class [[nodiscard]] ModbusWriteResult {
 public:
  ModbusWriteResult(ModbusWriteAccepted accepted)  // NOLINT(runtime/explicit)
      : state_(std::move(accepted)) {}
  ModbusWriteResult(ModbusRejection rejection)  // NOLINT(runtime/explicit)
      : state_(std::move(rejection)) {}

  [[nodiscard]] bool ok() const { return std::holds_alternative<ModbusWriteAccepted>(state_); }
  // Only when ok().
  [[nodiscard]] const ModbusWriteAccepted& accepted() const {
    return std::get<ModbusWriteAccepted>(state_);
  }
  // Only when !ok().
  [[nodiscard]] const ModbusRejection& rejection() const {
    return std::get<ModbusRejection>(state_);
  }

 private:
  std::variant<ModbusWriteAccepted, ModbusRejection> state_;
};

// A write of `values` (function 06: one value; function 16: the request's values) starting at
// holding register `address`, checked against the current values and unlock state as described
// at the top of this file. Neither argument is changed; the caller stores the accepted values
// and unlock state.
[[nodiscard]] ModbusWriteResult validate_holding_write(const ModbusHoldingValues& current,
                                                       std::uint16_t address,
                                                       std::span<const std::uint16_t> values,
                                                       const ModbusUnlock& unlock,
                                                       ModbusUnlock::Clock::time_point now);

// A read of `count` registers from `address` (functions 03 and 04): std::nullopt when it may be
// answered from the encoded table, else the exception (see the top of this file).
[[nodiscard]] std::optional<ModbusRejection> validate_read(ModbusTable table, std::uint16_t address,
                                                           std::uint16_t count);

// ---- documentation --------------------------------------------------------------------------

// Both tables as Markdown (a heading per table, then a pipe table with address, registers,
// name, type, scale, unit, range (holding only) and description), followed by the rules
// (word order, unlock, commands, exceptions). Lines end in "\n". Deterministic.
[[nodiscard]] std::string generate_register_map_markdown();

}  // namespace gyrogate::protocol
