#include "protocol/can_layout.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <set>
#include <utility>

#include "base/hex_text.hpp"
#include "base/number_text.hpp"
#include "protocol/can_signal_bits.hpp"

namespace gyrogate::protocol {
namespace {

using can_bits::bits_range;
using can_bits::for_each_bit;
using can_bits::RawRange;

// ---- the table ------------------------------------------------------------------------------

constexpr double kRateMinDps = -512.0;               // -2^23 LSB
constexpr double kRateMaxDps = 8388607.0 / 16384.0;  // 2^23 - 1 LSB
constexpr double kTempMinDegC = -327.68;             // -2^15 LSB
constexpr double kTempMaxDegC = 327.67;              // 2^15 - 1 LSB

CanSignal signal(std::string_view name, std::uint16_t start_bit, std::uint8_t length,
                 bool is_signed, double factor, double min, double max, std::string_view unit,
                 std::string_view comment) {
  CanSignal s;
  s.name = std::string(name);
  s.start_bit = start_bit;
  s.length = length;
  s.little_endian = true;
  s.is_signed = is_signed;
  s.factor = factor;
  s.offset = 0.0;
  s.min = min;
  s.max = max;
  s.unit = std::string(unit);
  s.comment = std::string(comment);
  return s;
}

// An unsigned integer signal of `length` bits, factor 1, full range.
CanSignal uint_signal(std::string_view name, std::uint16_t start_bit, std::uint8_t length,
                      std::string_view unit, std::string_view comment) {
  const double max = static_cast<double>((std::uint64_t{1} << length) - 1);
  return signal(name, start_bit, length, false, 1.0, 0.0, max, unit, comment);
}

constexpr std::string_view kStatusComment =
    "bit 0: a model file is in use; bit 1: compensation on (clear: rates bypass the model); "
    "bit 2: gyro frames were lost before this sample; bit 3: a rate was out of range and "
    "clamped; bit 4: a fault is active (see gyro_error); bit 5: the gyro's own status reports "
    "a problem; bit 6: the last model reload was refused, the previous model is in use; "
    "bit 7: the sample was outside the model's trained envelope (the rates are its lead filter "
    "and linear stage alone)";

CanFrameLayout rate_frame(std::uint32_t id, bool extended) {
  CanFrameLayout f;
  f.name = "gyro_rate";
  f.id = id;
  f.extended = extended;
  f.dlc = 8;
  f.trigger = CanTrigger::kPerSample;
  f.comment =
      "Corrected gyro rates, one frame per published sample (every sample, every N-th, "
      "averaged over N, or on each SYNC)";
  f.signals = {
      signal(kCanSignalRateX, 0, 24, true, kCanRateFactorDpsPerLsb, kRateMinDps, kRateMaxDps,
             "deg/s", "Corrected angular rate about X (the raw rate when compensation is off)"),
      signal(kCanSignalRateY, 24, 24, true, kCanRateFactorDpsPerLsb, kRateMinDps, kRateMaxDps,
             "deg/s", "Corrected angular rate about Y (the raw rate when compensation is off)"),
      uint_signal(kCanSignalCounter, 48, 8, "",
                  "Frame counter: +1 per published frame, wraps from 255 to 0"),
      uint_signal(kCanSignalStatus, 56, 8, "", kStatusComment),
  };
  return f;
}

CanFrameLayout rate_z_frame(std::uint32_t id, bool extended) {
  CanFrameLayout f;
  f.name = "gyro_rate_z";
  f.id = id;
  f.extended = extended;
  f.dlc = 8;
  f.trigger = CanTrigger::kPerSample;
  f.comment =
      "The third axis: corrected and raw rate about Z, sent right after each gyro_rate frame "
      "when the gyro's frame has a Z rate (with its counter; status as gyro_rate's, for Z)";
  f.signals = {
      signal(kCanSignalRateZ, 0, 24, true, kCanRateFactorDpsPerLsb, kRateMinDps, kRateMaxDps,
             "deg/s", "Corrected angular rate about Z (the raw rate when Z is not compensated)"),
      signal(kCanSignalRawRateZ, 24, 24, true, kCanRateFactorDpsPerLsb, kRateMinDps, kRateMaxDps,
             "deg/s", "Raw angular rate about Z, before compensation (mean of N when averaged)"),
      uint_signal(kCanSignalCounter, 48, 8, "",
                  "The counter of the gyro_rate frame this frame follows"),
      uint_signal(kCanSignalStatus, 56, 8, "",
                  "The gyro_rate frame's status bits, with bit 1 (compensation on) for Z and bit "
                  "3 (clamped) for this frame's rates"),
  };
  return f;
}

CanFrameLayout aux_frame(std::uint32_t id, bool extended, std::uint32_t period_ms) {
  CanFrameLayout f;
  f.name = "gyro_aux";
  f.id = id;
  f.extended = extended;
  f.dlc = 8;
  f.trigger = CanTrigger::kPeriodic;
  f.period_ms = period_ms;
  f.comment = "Gyro temperature and raw (uncompensated) rates of the latest sample";
  f.signals = {
      signal(kCanSignalTemperature, 0, 16, true, kCanTemperatureFactorDegCPerLsb, kTempMinDegC,
             kTempMaxDegC, "degC", "Gyro temperature (0 when the gyro frame carries none)"),
      signal(kCanSignalRawRateX, 16, 24, true, kCanRateFactorDpsPerLsb, kRateMinDps, kRateMaxDps,
             "deg/s", "Raw angular rate about X, before compensation"),
      signal(kCanSignalRawRateY, 40, 24, true, kCanRateFactorDpsPerLsb, kRateMinDps, kRateMaxDps,
             "deg/s", "Raw angular rate about Y, before compensation"),
  };
  return f;
}

CanFrameLayout heartbeat_frame(std::uint32_t id, bool extended, std::uint32_t period_ms) {
  CanFrameLayout f;
  f.name = "gyro_heartbeat";
  f.id = id;
  f.extended = extended;
  f.dlc = 1;
  f.trigger = CanTrigger::kPeriodic;
  f.period_ms = period_ms;
  f.comment =
      "CiA 301 heartbeat (and boot-up, state 0): one byte, the NMT state; period = object 0x1017";
  CanSignal state = uint_signal(kCanSignalState, 0, 8, "", "CANopen NMT state");
  state.values = {{kCanNmtPreOperational, "pre_operational"},
                  {kCanNmtOperational, "operational"},
                  {kCanNmtStopped, "stopped"},
                  {kCanNmtBootUp, "boot_up"}};
  f.signals = {std::move(state)};
  return f;
}

CanFrameLayout diagnostic_frame(std::uint32_t id, bool extended, std::uint32_t period_ms) {
  CanFrameLayout f;
  f.name = "gyro_diagnostic";
  f.id = id;
  f.extended = extended;
  f.dlc = 8;
  f.trigger = CanTrigger::kPeriodic;
  f.period_ms = period_ms;
  f.comment =
      "Device status and counters (TPDO4), with each heartbeat while the node is operational";
  f.signals = {
      uint_signal(kCanSignalDeviceStatus, 0, 8, "",
                  "Same bits as gyro_rate status: " + std::string(kStatusComment)),
      uint_signal(kCanSignalUptime, 8, 32, "s", "Seconds since the gateway started"),
      uint_signal(kCanSignalCanDropped, 40, 16, "",
                  "CAN frames dropped (queue full, interface down, bus-off) since start, "
                  "modulo 65536"),
  };
  return f;
}

CanFrameLayout error_frame(std::uint32_t id, bool extended) {
  CanFrameLayout f;
  f.name = "gyro_error";
  f.id = id;
  f.extended = extended;
  f.dlc = 8;
  f.trigger = CanTrigger::kOnEvent;
  f.comment = "CANopen-like emergency frame, sent when a fault appears or clears";
  CanSignal code = uint_signal(kCanSignalFaultCode, 0, 16, "",
                               "Fault code (CiA 301 emergency code classes); 0 = faults cleared");
  code.values = {
      {static_cast<std::int64_t>(CanFaultCode::kGyroStatus), "gyro_status"},
      {static_cast<std::int64_t>(CanFaultCode::kGyroFrameErrors), "gyro_frame_errors"},
      {static_cast<std::int64_t>(CanFaultCode::kGyroTimeout), "gyro_timeout"},
      {static_cast<std::int64_t>(CanFaultCode::kGyroDeviceLost), "gyro_device_lost"},
      {static_cast<std::int64_t>(CanFaultCode::kCanRecoveredBusOff), "can_recovered_bus_off"},
      {static_cast<std::int64_t>(CanFaultCode::kCanOverrun), "can_overrun"},
      {static_cast<std::int64_t>(CanFaultCode::kModelRejected), "model_rejected"},
      {static_cast<std::int64_t>(CanFaultCode::kGeneric), "generic"},
      {static_cast<std::int64_t>(CanFaultCode::kNone), "no_error"},
  };
  f.signals = {
      std::move(code),
      uint_signal(kCanSignalErrorRegister, 16, 8, "",
                  "CiA 301 error register: bit 0 generic (any fault active), bit 4 "
                  "communication (CAN or serial link), bit 7 manufacturer (gyro or model)"),
      uint_signal(kCanSignalFaultEvents, 24, 16, "", "Faults raised since start, modulo 65536"),
      uint_signal(kCanSignalFaultDetail, 40, 24, "",
                  "Fault-specific count (bad checksums, dropped frames, ...), saturating at "
                  "16777215"),
  };
  return f;
}

// ---- validation -----------------------------------------------------------------------------

bool is_identifier(std::string_view name) {
  if (name.empty()) return false;
  const auto alpha = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
  };
  if (!alpha(name[0])) return false;
  return std::all_of(name.begin(), name.end(),
                     [&](char c) { return alpha(c) || (c >= '0' && c <= '9'); });
}

bool is_dbc_text(std::string_view text) {
  return std::all_of(text.begin(), text.end(),
                     [](char c) { return c >= 0x20 && c <= 0x7E && c != '"'; });
}

bool is_valid_dlc(unsigned dlc) {
  if (dlc <= 8) return true;
  constexpr std::array<unsigned, 7> kFd = {12, 16, 20, 24, 32, 48, 64};
  return std::find(kFd.begin(), kFd.end(), dlc) != kFd.end();
}

std::string hex(std::uint32_t v) { return format_hex(v); }

std::optional<std::string> validate_signal(const CanFrameLayout& f, const CanSignal& s,
                                           std::vector<bool>& used) {
  const std::string where = "frame '" + f.name + "' signal '" + s.name + "': ";
  if (!is_identifier(s.name)) return where + "name is not a C identifier";
  if (s.length < 1 || s.length > 32) {
    return where + "length " + std::to_string(s.length) + " is out of range [1, 32]";
  }
  if (!std::isfinite(s.factor) || !(s.factor > 0.0)) {
    return where + "factor " + shortest_number_text(s.factor) + " must be finite and > 0";
  }
  if (!std::isfinite(s.offset) || !std::isfinite(s.min) || !std::isfinite(s.max)) {
    return where + "offset, min and max must be finite";
  }
  if (s.min > s.max) {
    return where + "min " + shortest_number_text(s.min) + " is greater than max " +
           shortest_number_text(s.max);
  }
  if (!is_dbc_text(s.unit)) return where + "unit has a '\"' or a non-printable character";
  if (!is_dbc_text(s.comment)) return where + "comment has a '\"' or a non-printable character";
  const RawRange bits = bits_range(s);
  for (const CanValueName& v : s.values) {
    if (!is_identifier(v.name)) return where + "value name '" + v.name + "' is not a C identifier";
    if (v.raw < bits.lo || v.raw > bits.hi) {
      return where + "value " + std::to_string(v.raw) + " does not fit in the signal";
    }
  }
  const std::size_t limit = std::size_t{f.dlc} * 8;
  std::optional<std::string> overlap;
  const bool inside = for_each_bit(s, limit, [&](std::size_t pos, unsigned /*significance*/) {
    if (used[pos] && !overlap) overlap = where + "bit " + std::to_string(pos) + " is used twice";
    used[pos] = true;
  });
  if (!inside) {
    return where + "bits " + std::to_string(s.start_bit) + "|" + std::to_string(s.length) +
           " do not fit in dlc " + std::to_string(f.dlc);
  }
  return overlap;
}

std::optional<std::string> validate_frame(const CanFrameLayout& f,
                                          std::initializer_list<std::string_view> required) {
  const std::string where = "frame '" + f.name + "': ";
  if (!is_identifier(f.name)) return "frame '" + f.name + "': name is not a C identifier";
  const std::uint32_t max_id = f.extended ? kCanMaxExtendedId : kCanMaxStandardId;
  if (f.id > max_id) {
    return where + "id " + hex(f.id) + " is out of range [0x0, " + hex(max_id) + "] (" +
           (f.extended ? "29" : "11") + "-bit id)";
  }
  if (!is_valid_dlc(f.dlc)) {
    return where + "dlc " + std::to_string(f.dlc) +
           " is not a CAN length (0-8, or 12, 16, 20, 24, 32, 48, 64 for CAN FD)";
  }
  if (f.period_ms > kCanMaxPeriodMs) {
    return where + "period_ms " + std::to_string(f.period_ms) + " is out of range [0, " +
           std::to_string(kCanMaxPeriodMs) + "]";
  }
  if (!is_dbc_text(f.comment)) return where + "comment has a '\"' or a non-printable character";
  std::vector<bool> used(std::size_t{f.dlc} * 8, false);
  std::set<std::string_view> names;
  for (const CanSignal& s : f.signals) {
    if (!names.insert(s.name).second) return where + "signal name '" + s.name + "' is used twice";
    if (auto e = validate_signal(f, s, used)) return e;
  }
  for (const std::string_view name : required) {
    if (f.signal(name) == nullptr) {
      return where + "has no signal '" + std::string(name) + "' (the encoder needs it)";
    }
  }
  return std::nullopt;
}

CanSignalHandle handle(const CanFrameLayout& f, std::string_view name) {
  const CanSignal* s = f.signal(name);
  return s == nullptr ? CanSignalHandle{} : CanSignalHandle(*s, f.dlc);
}

CanLayoutHandles resolved_handles(const CanLayout& l) {
  CanLayoutHandles h;
  h.rate = {handle(l.rate, kCanSignalRateX), handle(l.rate, kCanSignalRateY),
            handle(l.rate, kCanSignalCounter), handle(l.rate, kCanSignalStatus)};
  h.rate_z = {handle(l.rate_z, kCanSignalRateZ), handle(l.rate_z, kCanSignalRawRateZ),
              handle(l.rate_z, kCanSignalCounter), handle(l.rate_z, kCanSignalStatus)};
  h.aux = {handle(l.aux, kCanSignalTemperature), handle(l.aux, kCanSignalRawRateX),
           handle(l.aux, kCanSignalRawRateY)};
  h.heartbeat = {handle(l.heartbeat, kCanSignalState)};
  h.diagnostic = {handle(l.diagnostic, kCanSignalDeviceStatus),
                  handle(l.diagnostic, kCanSignalUptime),
                  handle(l.diagnostic, kCanSignalCanDropped)};
  h.error = {handle(l.error, kCanSignalFaultCode), handle(l.error, kCanSignalErrorRegister),
             handle(l.error, kCanSignalFaultEvents), handle(l.error, kCanSignalFaultDetail)};
  return h;
}

}  // namespace

// ---- layout ---------------------------------------------------------------------------------

const CanSignal* CanFrameLayout::signal(std::string_view signal_name) const {
  for (const CanSignal& s : signals) {
    if (s.name == signal_name) return &s;
  }
  return nullptr;
}

CanLayoutIds canopen_ids(std::uint8_t node_id) {
  CanLayoutIds ids;
  ids.rate = 0x180U + node_id;
  ids.rate_z = 0x380U + node_id;
  ids.aux = 0x280U + node_id;
  ids.heartbeat = 0x700U + node_id;
  ids.error = 0x080U + node_id;
  ids.diagnostic = 0x480U + node_id;
  ids.extended = false;
  return ids;
}

CanLayout make_can_layout(const CanLayoutParams& params) {
  CanLayout l;
  l.rate = rate_frame(params.ids.rate, params.ids.extended);
  l.rate_z = rate_z_frame(params.ids.rate_z, params.ids.extended);
  l.aux = aux_frame(params.ids.aux, params.ids.extended, params.aux_period_ms);
  l.heartbeat =
      heartbeat_frame(params.ids.heartbeat, params.ids.extended, params.heartbeat_period_ms);
  l.error = error_frame(params.ids.error, params.ids.extended);
  l.diagnostic =
      diagnostic_frame(params.ids.diagnostic, params.ids.extended, params.heartbeat_period_ms);
  l.resolve();
  return l;
}

void CanLayout::resolve() { handles_ = resolved_handles(*this); }

CanLayout default_can_layout() { return make_can_layout(CanLayoutParams{}); }

std::optional<std::string> CanLayout::validate() const {
  if (auto e = validate_frame(
          rate, {kCanSignalRateX, kCanSignalRateY, kCanSignalCounter, kCanSignalStatus})) {
    return e;
  }
  if (auto e = validate_frame(
          rate_z, {kCanSignalRateZ, kCanSignalRawRateZ, kCanSignalCounter, kCanSignalStatus})) {
    return e;
  }
  if (auto e =
          validate_frame(aux, {kCanSignalTemperature, kCanSignalRawRateX, kCanSignalRawRateY})) {
    return e;
  }
  if (auto e = validate_frame(heartbeat, {kCanSignalState})) return e;
  if (auto e = validate_frame(diagnostic,
                              {kCanSignalDeviceStatus, kCanSignalUptime, kCanSignalCanDropped})) {
    return e;
  }
  if (auto e = validate_frame(error, {kCanSignalFaultCode, kCanSignalErrorRegister,
                                      kCanSignalFaultEvents, kCanSignalFaultDetail})) {
    return e;
  }
  const auto all = frames();
  for (std::size_t i = 0; i < all.size(); ++i) {
    for (std::size_t j = i + 1; j < all.size(); ++j) {
      if (all[i]->name == all[j]->name) {
        return "frames " + std::to_string(i) + " and " + std::to_string(j) + ": name '" +
               all[i]->name + "' is used twice";
      }
      if (all[i]->id == all[j]->id && all[i]->extended == all[j]->extended) {
        return "frame '" + all[j]->name + "': id " + hex(all[j]->id) +
               " is already used by frame '" + all[i]->name + "'";
      }
    }
  }
  if (handles_ != resolved_handles(*this)) {
    return "the signal handles do not match the frames: call resolve() after changing a frame "
           "(make_can_layout() resolves)";
  }
  return std::nullopt;
}

}  // namespace gyrogate::protocol
