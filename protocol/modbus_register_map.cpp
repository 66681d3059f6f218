// The register map's tables (input and holding, protocol/modbus_register_map.hpp), the lookups
// by name and address, and the register values they give (encode_input_registers,
// encode_holding_registers). The request checks are protocol/modbus_register_checks.cpp, the
// Markdown protocol/modbus_register_doc.cpp.
#include "protocol/modbus_register_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include "protocol/can_layout.hpp"
#include "protocol/modbus_holding_entries.hpp"

namespace gyrogate::protocol {
namespace {

using modbus_map::HoldingEntry;
using modbus_map::HoldingGetter;
using modbus_map::HoldingSetter;
using modbus_map::kU16Max;
using Type = ModbusRegisterType;

static_assert(std::is_trivially_copyable_v<ModbusInputValues>);

constexpr std::uint32_t kQuietNanBits = 0x7FC00000U;

// The nearest float; beyond the float range +-infinity (a plain cast would be undefined).
float to_float(double v) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (v > kMax) return std::numeric_limits<float>::infinity();
  if (v < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(v);
}

// ---- the input table ------------------------------------------------------------------------

using RealGetter = double (*)(const ModbusInputValues&);
using IntegerGetter = std::uint64_t (*)(const ModbusInputValues&, ModbusWordOrder);

struct InputEntry {
  ModbusRegister reg;
  RealGetter real = nullptr;        // float32, int16
  IntegerGetter integer = nullptr;  // uint16, uint32
};

constexpr InputEntry u16(std::string_view name, std::uint16_t address, IntegerGetter get,
                         std::string_view description) {
  InputEntry e;
  e.reg = {name, address, 1, Type::kUint16, 1.0, "", 0, 0, false, description};
  e.integer = get;
  return e;
}

constexpr InputEntry i16(std::string_view name, std::uint16_t address, double scale,
                         std::string_view unit, RealGetter get, std::string_view description) {
  InputEntry e;
  e.reg = {name, address, 1, Type::kInt16, scale, unit, 0, 0, false, description};
  e.real = get;
  return e;
}

constexpr InputEntry f32(std::string_view name, std::uint16_t address, std::string_view unit,
                         RealGetter get, std::string_view description) {
  InputEntry e;
  e.reg = {name, address, 2, Type::kFloat32, 1.0, unit, 0, 0, false, description};
  e.real = get;
  return e;
}

constexpr InputEntry u32(std::string_view name, std::uint16_t address, std::string_view unit,
                         IntegerGetter get, std::string_view description) {
  InputEntry e;
  e.reg = {name, address, 2, Type::kUint32, 1.0, unit, 0, 0, false, description};
  e.integer = get;
  return e;
}

constexpr InputEntry text(std::string_view name, std::uint16_t address, std::uint16_t count,
                          std::string_view description) {
  InputEntry e;
  e.reg = {name, address, count, Type::kString, 1.0, "", 0, 0, false, description};
  return e;
}

using V = const ModbusInputValues&;
using O = ModbusWordOrder;

constexpr std::array kInputTable = {
    u16(
        "map_version", 0, [](V, O) -> std::uint64_t { return kModbusMapVersion; },
        "Version of this register map (3); it changes whenever an address or a meaning does"),
    u16(
        "status", 1, [](V v, O) -> std::uint64_t { return v.status; },
        "Status bits. 0: a model is in use; 1: compensation on; 2: gyro frames were lost "
        "before the latest sample; 3: a rate was clamped on CAN; 4: a fault is active; 5: the "
        "gyro's own status reports a problem; 6: the last model reload was refused; 7: the "
        "latest sample was outside the model's trained envelope (as bit 12); 8: configuration "
        "writes are unlocked; 9: a bias capture is running; 10: the CAN "
        "interface is missing or down; 11: the gyro sends z but no model compensates it (z is "
        "published raw); 12: the latest sample was outside the model's trained envelope (its "
        "rates are the model's lead filter and linear stage alone); others 0"),
    u16(
        "fault_code", 2, [](V v, O) -> std::uint64_t { return v.fault_code; },
        "Active fault, the code of the CAN error frame (CiA 301 classes; 0 = none)"),
    u16(
        "model_generation", 3, [](V v, O) -> std::uint64_t { return v.model_generation; },
        "+1 at each model load or reload, wraps from 65535 to 0; 0 = no model loaded yet"),
    u16(
        "word_order", 4, [](V, O o) -> std::uint64_t { return static_cast<std::uint16_t>(o); },
        "Order of every 32-bit value in both tables: 0 ABCD, 1 BADC, 2 CDAB, 3 DCBA"),
    i16(
        "temperature_degC_i16", 5, kModbusTemperatureDegCPerLsb, "degC",
        [](V v) { return v.temp_degC; }, "Gyro temperature"),
    i16(
        "rate_x_dps_i16", 6, kModbusRateDpsPerLsb, "deg/s", [](V v) { return v.rate_x_dps; },
        "Published (corrected) rate about X, saturated at +-327.67 deg/s"),
    i16(
        "rate_y_dps_i16", 7, kModbusRateDpsPerLsb, "deg/s", [](V v) { return v.rate_y_dps; },
        "Published (corrected) rate about Y, saturated at +-327.67 deg/s"),
    i16(
        "raw_rate_x_dps_i16", 8, kModbusRateDpsPerLsb, "deg/s",
        [](V v) { return v.raw_rate_x_dps; }, "Raw rate about X as the gyro sent it"),
    i16(
        "raw_rate_y_dps_i16", 9, kModbusRateDpsPerLsb, "deg/s",
        [](V v) { return v.raw_rate_y_dps; }, "Raw rate about Y as the gyro sent it"),
    f32(
        "rate_x_dps", 10, "deg/s", [](V v) { return v.rate_x_dps; },
        "Published (corrected) rate about X; the raw rate when compensation is off"),
    f32(
        "rate_y_dps", 12, "deg/s", [](V v) { return v.rate_y_dps; },
        "Published (corrected) rate about Y; the raw rate when compensation is off"),
    f32(
        "raw_rate_x_dps", 14, "deg/s", [](V v) { return v.raw_rate_x_dps; },
        "Raw rate about X as the gyro sent it"),
    f32(
        "raw_rate_y_dps", 16, "deg/s", [](V v) { return v.raw_rate_y_dps; },
        "Raw rate about Y as the gyro sent it"),
    f32(
        "temperature_degC", 18, "degC", [](V v) { return v.temp_degC; }, "Gyro temperature"),
    u32(
        "published_samples", 20, "", [](V v, O) { return v.published_samples; },
        "Rate frames published since start (one per sample, per N-th sample, per mean of N or per "
        "SYNC, as can_mode says)"),
    u32(
        "good_frames", 22, "", [](V v, O) { return v.good_frames; },
        "Gyro frames decoded since start"),
    u32(
        "bad_checksums", 24, "", [](V v, O) { return v.bad_checksums; },
        "Gyro frames rejected for a bad checksum"),
    u32(
        "bytes_skipped", 26, "", [](V v, O) { return v.bytes_skipped; },
        "Bytes skipped while resynchronising on the gyro's frames"),
    u32(
        "lost_frames", 28, "", [](V v, O) { return v.lost_frames; },
        "Gyro frames missing from the gyro's frame counter: a frame dropped for a bad checksum "
        "counts here too (as a gap), besides bad_checksums"),
    u32(
        "can_frames_sent", 30, "", [](V v, O) { return v.can_frames_sent; }, "CAN frames sent"),
    u32(
        "can_frames_dropped", 32, "", [](V v, O) { return v.can_frames_dropped; },
        "CAN frames dropped (queue full, interface down, bus-off)"),
    u32(
        "modbus_requests", 34, "", [](V v, O) { return v.modbus_requests; },
        "Modbus requests answered, exceptions included"),
    u32(
        "modbus_exceptions", 36, "", [](V v, O) { return v.modbus_exceptions; },
        "Modbus exception responses sent"),
    u32(
        "uptime_s", 38, "s", [](V v, O) { return v.uptime_s; }, "Time since the gateway started"),
    text("model_identity", 40, 16,
         "Identity of the loaded model, up to 32 ASCII characters, 2 per register (first in "
         "the high byte), NUL-padded; empty without a model"),
    i16(
        "rate_z_dps_i16", 56, kModbusRateDpsPerLsb, "deg/s", [](V v) { return v.rate_z_dps; },
        "Published (corrected) rate about Z, saturated at +-327.67 deg/s; 0x8000 when the "
        "gyro's frame has no z"),
    i16(
        "raw_rate_z_dps_i16", 57, kModbusRateDpsPerLsb, "deg/s",
        [](V v) { return v.raw_rate_z_dps; }, "Raw rate about Z as the gyro sent it"),
    f32(
        "rate_z_dps", 58, "deg/s", [](V v) { return v.rate_z_dps; },
        "Published (corrected) rate about Z; the raw rate when z is not compensated; NaN when "
        "the gyro's frame has no z"),
    f32(
        "raw_rate_z_dps", 60, "deg/s", [](V v) { return v.raw_rate_z_dps; },
        "Raw rate about Z as the gyro sent it"),
    u16(
        "rate_axes", 62, [](V v, O) -> std::uint64_t { return v.rate_axes; },
        "Rate axes in the gyro's frame layout: 1 (x), 2 (x, y) or 3 (x, y, z)"),
    u16(
        "compensated_axes", 63, [](V v, O) -> std::uint64_t { return v.compensated_axes; },
        "Axes whose published rate is a model's output: bit 0 x, bit 1 y, bit 2 z"),
    u16(
        "nmt_state", 64, [](V v, O) -> std::uint64_t { return v.nmt_state; },
        "CANopen NMT state of the node: 4 stopped, 5 operational, 127 pre-operational"),
    u16(
        "bias_capture_result", 65, [](V v, O) -> std::uint64_t { return v.bias_capture_result; },
        "Last bias capture: 0 none yet, 1 running, 2 done (trims set), 3 done and saved, "
        "4 refused: motion (the rate's variance is above what the noise allows), 5 refused: too "
        "few samples, 6 refused: a capture is running, 7 done but the save failed, 8 refused: a "
        "bias beyond the trims' range"),
    f32(
        "bias_capture_x_dps", 66, "deg/s", [](V v) { return v.bias_capture_dps[0]; },
        "Bias about X measured by the last capture (the mean of the published rate plus the "
        "trim in force); NaN when none"),
    f32(
        "bias_capture_y_dps", 68, "deg/s", [](V v) { return v.bias_capture_dps[1]; },
        "Bias about Y measured by the last capture; NaN when none"),
    f32(
        "bias_capture_z_dps", 70, "deg/s", [](V v) { return v.bias_capture_dps[2]; },
        "Bias about Z measured by the last capture; NaN when none or no z axis"),
    f32(
        "bias_capture_x_u_dps", 72, "deg/s", [](V v) { return v.bias_capture_u_dps[0]; },
        "Standard uncertainty of bias_capture_x_dps (the samples' standard deviation over the "
        "square root of their number)"),
    f32(
        "bias_capture_y_u_dps", 74, "deg/s", [](V v) { return v.bias_capture_u_dps[1]; },
        "Standard uncertainty of bias_capture_y_dps"),
    f32(
        "bias_capture_z_u_dps", 76, "deg/s", [](V v) { return v.bias_capture_u_dps[2]; },
        "Standard uncertainty of bias_capture_z_dps"),
    f32(
        "bias_capture_s", 78, "s", [](V v) { return v.bias_capture_s; },
        "Seconds the last capture averaged (the gateway's clock, from start to stop)"),
    u32(
        "out_of_envelope_samples", 80, "", [](V v, O) { return v.out_of_envelope_samples; },
        "Gyro samples outside the model's trained envelope (their rates are the model's lead "
        "filter and linear stage alone) since start or the last counter reset"),
    u16(
        "can_bus_load_permille", 82,
        [](V v, O) -> std::uint64_t { return v.can_bus_load_permille; },
        "Worst-case CAN bus load of the configured output (bit stuffing included), in tenths of "
        "a percent of can_bitrate_bps (542 = 54.2 %); 0 when the bit rate is unknown. Above 500 "
        "the gateway warns; above 900 it refuses unless can.allow_bus_load_over_90_percent"),
    u16(
        "can_frames_per_s", 83, [](V v, O) -> std::uint64_t { return v.can_frames_per_s; },
        "CAN frames a second the configured output sends (rate, z, aux, heartbeat, diagnostic, "
        "and in mode sync the SYNC frames), saturated at 65535"),
    u32(
        "can_bitrate_bps", 84, "bit/s", [](V v, O) { return v.can_bitrate_bps; },
        "Bit rate of the CAN interface the budget used: the kernel's, else can.bitrate_bps; 0 = "
        "unknown (a vcan)"),
    u32(
        "can_queue_full_drops", 86, "", [](V v, O) { return v.can_queue_full_drops; },
        "CAN frames dropped because the interface's queue was full (ENOBUFS) or the socket's "
        "buffer (EAGAIN); also counted in can_frames_dropped"),
};

// ---- the holding table ----------------------------------------------------------------------

constexpr HoldingEntry holding(std::string_view name, std::uint16_t address, Type type,
                               std::int64_t min, std::int64_t max, std::string_view unit,
                               HoldingGetter get, HoldingSetter set, std::string_view description) {
  HoldingEntry e;
  const std::uint16_t count = type == Type::kUint32 ? 2 : 1;
  const double scale = type == Type::kInt16 ? kModbusBiasTrimDpsPerLsb : 1.0;
  e.reg = {name, address, count, type, scale, unit, min, max, type == Type::kUint32, description};
  e.get = get;
  e.set = set;
  return e;
}

using H = const ModbusHoldingValues&;
using M = ModbusHoldingValues&;
using R = std::int64_t;

constexpr std::array kHoldingTable = {
    holding("unlock", kModbusHoldingUnlock, Type::kUint16, 0, kU16Max, "", nullptr, nullptr,
            "Write 0xC0DE to unlock the other holding registers for 60 s (again to restart "
            "the 60 s); any other value locks. Reads 0xC0DE while unlocked, 0 while locked. "
            "Needs no unlock"),
    holding("command", kModbusHoldingCommand, Type::kUint16, 0, 6, "", nullptr, nullptr,
            "1 save the configuration to the settings file, 2 reload the model file, 3 reset "
            "the counters, 4 capture the bias (the platform must be still), 5 capture the bias "
            "and save, 6 restart the CANopen node (as NMT reset node: boot-up message, a new "
            "node_id applies); 0 nothing. Runs after the values of the same write. Reads 0"),
    holding(
        "compensation", 2, Type::kUint16, 0, 1, "", [](H v) -> R { return v.compensation; },
        [](M v, R r) { v.compensation = r != 0; },
        "1 publish the model's corrected rates, 0 bypass the model (TOML model.compensation)"),
    holding(
        "can_mode", 3, Type::kUint16, 0, 3, "", [](H v) -> R { return v.can_mode; },
        [](M v, R r) { v.can_mode = static_cast<std::uint8_t>(r); },
        "When rate frames go out: 0 every_sample, 1 decimated, 2 averaged, 3 sync (can.mode)"),
    holding(
        "decimation", 4, Type::kUint16, 1, kU16Max, "", [](H v) -> R { return v.decimation; },
        [](M v, R r) { v.decimation = static_cast<std::uint16_t>(r); },
        "N of modes decimated and averaged (can.decimation)"),
    holding(
        "aux_period_ms", 5, Type::kUint16, 0, kU16Max, "ms",
        [](H v) -> R { return v.aux_period_ms; },
        [](M v, R r) { v.aux_period_ms = static_cast<std::uint16_t>(r); },
        "Period of the aux frame, 0 = none (can.aux_period_ms)"),
    holding(
        "heartbeat_period_ms", 6, Type::kUint16, 0, kU16Max, "ms",
        [](H v) -> R { return v.heartbeat_period_ms; },
        [](M v, R r) { v.heartbeat_period_ms = static_cast<std::uint16_t>(r); },
        "Period of the heartbeat, 0 = none (can.heartbeat_period_ms)"),
    holding(
        "extended_ids", 7, Type::kUint16, 0, 1, "", [](H v) -> R { return v.extended_ids; },
        [](M v, R r) { v.extended_ids = r != 0; },
        "1: the five output ids are 29-bit (can.extended_ids)"),
    holding(
        "word_order", 8, Type::kUint16, 0, 3, "",
        [](H v) -> R { return static_cast<std::uint16_t>(v.word_order); },
        [](M v, R r) { v.word_order = kModbusWordOrders[static_cast<std::size_t>(r)]; },
        "Order of every 32-bit value of both tables: 0 ABCD, 1 BADC, 2 CDAB, 3 DCBA "
        "(modbus.word_order); applies from the next request"),
    holding(
        "unit_id", 9, Type::kUint16, 1, 247, "", [](H v) -> R { return v.unit_id; },
        [](M v, R r) { v.unit_id = static_cast<std::uint8_t>(r); },
        "Modbus unit id (RTU address) of the gateway (modbus.unit_id)"),
    holding(
        "bias_trim_x_dps", 10, Type::kInt16, -kModbusInt16Max, kModbusInt16Max, "deg/s",
        [](H v) -> R { return v.bias_trim_x_lsb; },
        [](M v, R r) { v.bias_trim_x_lsb = static_cast<std::int16_t>(r); },
        "Bias subtracted from the published rate about X, +-3.2767 deg/s "
        "(model.bias_trim_x_dps)"),
    holding(
        "bias_trim_y_dps", 11, Type::kInt16, -kModbusInt16Max, kModbusInt16Max, "deg/s",
        [](H v) -> R { return v.bias_trim_y_lsb; },
        [](M v, R r) { v.bias_trim_y_lsb = static_cast<std::int16_t>(r); },
        "Bias subtracted from the published rate about Y, +-3.2767 deg/s "
        "(model.bias_trim_y_dps)"),
    holding(
        "rate_id", 12, Type::kUint32, 0, kCanMaxExtendedId, "", [](H v) -> R { return v.rate_id; },
        [](M v, R r) { v.rate_id = static_cast<std::uint32_t>(r); },
        "CAN id of the rate frame; at most 0x7FF unless extended_ids (can.rate_id)"),
    holding(
        "aux_id", 14, Type::kUint32, 0, kCanMaxExtendedId, "", [](H v) -> R { return v.aux_id; },
        [](M v, R r) { v.aux_id = static_cast<std::uint32_t>(r); },
        "CAN id of the aux frame; at most 0x7FF unless extended_ids (can.aux_id)"),
    holding(
        "heartbeat_id", 16, Type::kUint32, 0, kCanMaxExtendedId, "",
        [](H v) -> R { return v.heartbeat_id; },
        [](M v, R r) { v.heartbeat_id = static_cast<std::uint32_t>(r); },
        "CAN id of the heartbeat; at most 0x7FF unless extended_ids (can.heartbeat_id)"),
    holding(
        "error_id", 18, Type::kUint32, 0, kCanMaxExtendedId, "",
        [](H v) -> R { return v.error_id; },
        [](M v, R r) { v.error_id = static_cast<std::uint32_t>(r); },
        "CAN id of the error frame; at most 0x7FF unless extended_ids (can.error_id)"),
    holding(
        "sync_id", 20, Type::kUint32, 0, kCanMaxStandardId, "", [](H v) -> R { return v.sync_id; },
        [](M v, R r) { v.sync_id = static_cast<std::uint32_t>(r); },
        "11-bit id of the SYNC frame listened to in mode sync (can.sync_id)"),
    holding(
        "bias_trim_z_dps", 22, Type::kInt16, -kModbusInt16Max, kModbusInt16Max, "deg/s",
        [](H v) -> R { return v.bias_trim_z_lsb; },
        [](M v, R r) { v.bias_trim_z_lsb = static_cast<std::int16_t>(r); },
        "Bias subtracted from the published rate about Z, +-3.2767 deg/s "
        "(model.bias_trim_z_dps)"),
    holding(
        "z_frame", 23, Type::kUint16, 0, 1, "", [](H v) -> R { return v.z_frame; },
        [](M v, R r) { v.z_frame = r != 0; },
        "1: the z rate frame follows each rate frame when the gyro sends z; 0: x and y only "
        "(can.z_frame)"),
    holding(
        "rate_z_id", 24, Type::kUint32, 0, kCanMaxExtendedId, "",
        [](H v) -> R { return v.rate_z_id; },
        [](M v, R r) { v.rate_z_id = static_cast<std::uint32_t>(r); },
        "CAN id of the z rate frame (sent when the gyro has z); at most 0x7FF unless "
        "extended_ids (can.rate_z_id)"),
    holding(
        "reserved_26", 26, Type::kUint16, 0, 0, "", [](H) -> R { return 0; }, [](M, R) {},
        "Reserved; only 0 is accepted"),
    holding(
        "reserved_27", 27, Type::kUint16, 0, 0, "", [](H) -> R { return 0; }, [](M, R) {},
        "Reserved; only 0 is accepted"),
    holding(
        "reserved_28", 28, Type::kUint16, 0, 0, "", [](H) -> R { return 0; }, [](M, R) {},
        "Reserved; only 0 is accepted"),
    holding(
        "reserved_29", 29, Type::kUint16, 0, 0, "", [](H) -> R { return 0; }, [](M, R) {},
        "Reserved; only 0 is accepted"),
    holding(
        "reserved_30", 30, Type::kUint16, 0, 0, "", [](H) -> R { return 0; }, [](M, R) {},
        "Reserved; only 0 is accepted"),
    holding(
        "reserved_31", 31, Type::kUint16, 0, 0, "", [](H) -> R { return 0; }, [](M, R) {},
        "Reserved; only 0 is accepted"),
    holding(
        "node_id", 32, Type::kUint16, 1, 127, "", [](H v) -> R { return v.node_id; },
        [](M v, R r) { v.node_id = static_cast<std::uint8_t>(r); },
        "CANopen node id (can.node_id): NMT address, SDO 0x600 / 0x580 + node id; each CAN id "
        "at the CANopen default of the previous node id moves to the new one's (the others keep "
        "their values); applies at an NMT reset node, the restart command (6) or a restart"),
    holding(
        "start_operational", 33, Type::kUint16, 0, 1, "",
        [](H v) -> R { return v.start_operational; },
        [](M v, R r) { v.start_operational = r != 0; },
        "1: NMT operational by itself after the boot-up message, 0: pre-operational until a "
        "master's start (can.start_operational); applies at the next start or NMT reset"),
    holding(
        "diagnostic_id", 34, Type::kUint32, 0, kCanMaxExtendedId, "",
        [](H v) -> R { return v.diagnostic_id; },
        [](M v, R r) { v.diagnostic_id = static_cast<std::uint32_t>(r); },
        "CAN id of the diagnostic frame (TPDO4); at most 0x7FF unless extended_ids "
        "(can.diagnostic_id)"),
    holding(
        "bias_capture_s", 36, Type::kUint16, 1, 60, "s", [](H v) -> R { return v.bias_capture_s; },
        [](M v, R r) { v.bias_capture_s = static_cast<std::uint16_t>(r); },
        "Seconds a bias capture (command 4 or 5) averages (model.bias_capture_s)"),
};

// Each table covers [0, count) in address order, without gap or overlap.
template <typename Entry, std::size_t N>
constexpr bool covers(const std::array<Entry, N>& table, std::uint16_t count) {
  std::uint32_t next = 0;
  for (const Entry& e : table) {
    if (e.reg.address != next || e.reg.count == 0) return false;
    next += e.reg.count;
  }
  return next == count;
}
static_assert(covers(kInputTable, kModbusInputRegisterCount));
static_assert(covers(kHoldingTable, kModbusHoldingRegisterCount));
static_assert(kHoldingTable[kModbusHoldingUnlock].reg.name == "unlock");
static_assert(kHoldingTable[kModbusHoldingCommand].reg.name == "command");
static_assert(kModbusBiasTrimDpsPerLsb * kModbusBiasTrimLsbPerDps == 1.0);

template <typename Entry, std::size_t N>
constexpr std::array<ModbusRegister, N> registers_of(const std::array<Entry, N>& table) {
  std::array<ModbusRegister, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = table[i].reg;
  return out;
}

constexpr std::array kInputRegisters = registers_of(kInputTable);
constexpr std::array kHoldingRegisters = registers_of(kHoldingTable);

}  // namespace

// ---- tables ---------------------------------------------------------------------------------

std::span<const ModbusRegister> modbus_input_registers() { return kInputRegisters; }
std::span<const ModbusRegister> modbus_holding_registers() { return kHoldingRegisters; }

std::span<const ModbusRegister> modbus_registers(ModbusTable table) {
  return table == ModbusTable::kInputRegisters ? modbus_input_registers()
                                               : modbus_holding_registers();
}

const ModbusRegister* find_modbus_register(ModbusTable table, std::string_view name) {
  for (const ModbusRegister& r : modbus_registers(table)) {
    if (r.name == name) return &r;
  }
  return nullptr;
}

const ModbusRegister* modbus_register_at(ModbusTable table, std::uint16_t address) {
  for (const ModbusRegister& r : modbus_registers(table)) {
    if (address >= r.address && address < r.address + r.count) return &r;
  }
  return nullptr;
}

std::string_view to_string(ModbusRegisterType type) {
  switch (type) {
    case Type::kUint16:
      return "uint16";
    case Type::kInt16:
      return "int16";
    case Type::kUint32:
      return "uint32";
    case Type::kFloat32:
      return "float32";
    case Type::kString:
      return "string";
  }
  return "?";
}

std::string_view to_string(ModbusCommand command) {
  switch (command) {
    case ModbusCommand::kNone:
      return "none";
    case ModbusCommand::kSaveConfiguration:
      return "save_configuration";
    case ModbusCommand::kReloadModel:
      return "reload_model";
    case ModbusCommand::kResetCounters:
      return "reset_counters";
    case ModbusCommand::kCaptureBias:
      return "capture_bias";
    case ModbusCommand::kCaptureBiasAndSave:
      return "capture_bias_and_save";
    case ModbusCommand::kRestartNode:
      return "restart_node";
  }
  return "?";
}

// ---- input registers ------------------------------------------------------------------------

void set_model_identity(ModbusInputValues& values, std::string_view identity) {
  values.model_identity.fill('\0');
  const std::size_t n = std::min(identity.size(), values.model_identity.size());
  for (std::size_t i = 0; i < n; ++i) {
    const auto u = static_cast<unsigned char>(identity[i]);
    values.model_identity[i] = (u >= 0x20 && u <= 0x7E) ? identity[i] : '?';
  }
}

std::uint16_t encode_modbus_scaled_int16(double physical, double scale) {
  if (std::isnan(physical)) return kModbusInt16NotAvailable;
  const double lsb = physical / scale;
  constexpr double kMax = kModbusInt16Max;
  if (!(lsb < kMax)) return static_cast<std::uint16_t>(kModbusInt16Max);
  if (!(lsb > -kMax)) return static_cast<std::uint16_t>(-kModbusInt16Max);
  const double rounded = std::round(lsb);  // half away from zero
  return static_cast<std::uint16_t>(static_cast<std::int16_t>(rounded));
}

std::string decode_modbus_string(std::span<const std::uint16_t> registers) {
  std::string out;
  for (const std::uint16_t r : registers) {
    for (const auto c : {static_cast<char>(r >> 8), static_cast<char>(r & 0xFF)}) {
      if (c == '\0') return out;
      out += c;
    }
  }
  return out;
}

std::array<std::uint16_t, kModbusInputRegisterCount> encode_input_registers(
    const ModbusInputValues& values, ModbusWordOrder order) {
  std::array<std::uint16_t, kModbusInputRegisterCount> out{};
  for (const InputEntry& e : kInputTable) {
    std::uint16_t* dest = out.data() + e.reg.address;
    switch (e.reg.type) {
      case Type::kUint16:
        dest[0] = static_cast<std::uint16_t>(e.integer(values, order));
        break;
      case Type::kInt16:
        dest[0] = encode_modbus_scaled_int16(e.real(values), e.reg.scale);
        break;
      case Type::kUint32: {
        const auto low32 = static_cast<std::uint32_t>(e.integer(values, order) & 0xFFFFFFFFU);
        const std::array<std::uint16_t, 2> w = encode_modbus_uint32(low32, order);
        dest[0] = w[0];
        dest[1] = w[1];
        break;
      }
      case Type::kFloat32: {
        const double v = e.real(values);
        // One NaN bit pattern (the quiet NaN) whatever the input's sign and payload.
        const std::array<std::uint16_t, 2> w = std::isnan(v)
                                                   ? encode_modbus_uint32(kQuietNanBits, order)
                                                   : encode_modbus_float32(to_float(v), order);
        dest[0] = w[0];
        dest[1] = w[1];
        break;
      }
      case Type::kString: {
        const auto& s = values.model_identity;
        for (std::size_t i = 0; i < e.reg.count; ++i) {
          const std::size_t c = 2 * i;
          const auto hi = c < s.size() ? static_cast<unsigned char>(s[c]) : 0U;
          const auto lo = c + 1 < s.size() ? static_cast<unsigned char>(s[c + 1]) : 0U;
          dest[i] = static_cast<std::uint16_t>((hi << 8) | lo);
        }
        break;
      }
    }
  }
  return out;
}

// ---- holding registers ----------------------------------------------------------------------

std::array<std::uint16_t, kModbusHoldingRegisterCount> encode_holding_registers(
    const ModbusHoldingValues& values, const ModbusUnlock& unlock,
    ModbusUnlock::Clock::time_point now) {
  std::array<std::uint16_t, kModbusHoldingRegisterCount> out{};
  for (const HoldingEntry& e : kHoldingTable) {
    std::uint16_t* dest = out.data() + e.reg.address;
    if (e.reg.address == kModbusHoldingUnlock) {
      dest[0] = unlock.register_value(now);
    } else if (e.reg.address == kModbusHoldingCommand) {
      dest[0] = 0;
    } else if (e.reg.type == Type::kUint32) {
      const std::array<std::uint16_t, 2> w =
          encode_modbus_uint32(static_cast<std::uint32_t>(e.get(values)), values.word_order);
      dest[0] = w[0];
      dest[1] = w[1];
    } else {
      dest[0] = static_cast<std::uint16_t>(e.get(values));  // int16: two's complement
    }
  }
  return out;
}

// The holding entry containing `address`, or nullptr.
const modbus_map::HoldingEntry* modbus_map::holding_entry_at(std::uint32_t address) {
  for (const modbus_map::HoldingEntry& e : kHoldingTable) {
    if (address >= e.reg.address && address < e.reg.address + e.reg.count) return &e;
  }
  return nullptr;
}

std::span<const modbus_map::HoldingEntry> modbus_map::holding_entries() { return kHoldingTable; }

}  // namespace gyrogate::protocol
