#include "protocol/can_layout.hpp"

#include "base/number_text.hpp"

#include "base/hex_text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <utility>

namespace gyrogate::protocol {
namespace {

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

// ---- bits -----------------------------------------------------------------------------------

// Calls fn(bit position in the payload, significance in the raw value) for each bit of `s`.
// Returns false (stopping early) when a position would leave [0, limit_bits). Used by the
// validation; CanSignalHandle visits the same bits a byte at a time (for_each_byte).
template <typename Fn>
bool for_each_bit(const CanSignal& s, std::size_t limit_bits, Fn&& fn) {
  std::size_t pos = s.start_bit;
  for (unsigned i = 0; i < s.length; ++i) {
    if (pos >= limit_bits) return false;
    if (s.little_endian) {
      fn(pos, i);
      ++pos;
    } else {
      fn(pos, s.length - 1U - i);
      // Motorola: after the least significant bit of a byte comes the next byte's bit 7.
      pos = (pos % 8 == 0) ? pos + 15 : pos - 1;
    }
  }
  return true;
}

struct RawRange {
  std::int64_t lo;
  std::int64_t hi;
};

RawRange bits_range(const CanSignal& s) {
  // Only reachable outside validate()'s 1..32: where the bits hold more than an int64 raw (an
  // unsigned 63- or 64-bit signal, a signed 64-bit one), the int64 raw's range.
  if (s.is_signed ? s.length >= 64 : s.length >= 63) {
    return {s.is_signed ? std::numeric_limits<std::int64_t>::min() : 0,
            std::numeric_limits<std::int64_t>::max()};
  }
  if (s.is_signed) {
    const std::int64_t half = std::int64_t{1} << (s.length - 1);
    return {-half, half - 1};
  }
  return {0, (std::int64_t{1} << s.length) - 1};
}

// v as an int64, saturating; 0 for a NaN. For the raw range of signals with extreme factors
// or ranges (outside validate(), or nearly so), where a plain cast would be undefined.
std::int64_t saturating_int64(double v) {
  if (std::isnan(v)) return 0;
  if (v >= 0x1p63) return std::numeric_limits<std::int64_t>::max();
  if (v < -0x1p63) return std::numeric_limits<std::int64_t>::min();
  return static_cast<std::int64_t>(v);
}

// Calls fn(byte index, lowest bit of the signal in that byte, bit count 1..8, significance in
// the raw value of that lowest bit) for each byte `s` covers, in increasing byte order, stopping
// at the end of a payload of `size_bytes` (a signal that runs off it, which validate() refuses,
// gets its bits inside it). The bits are for_each_bit's, a byte at a time: Intel (@1) fills
// each byte upwards from start_bit % 8 (then from bit 0), least significant bits first; Motorola
// (@0) has its most significant bit at start_bit and fills each byte downwards to bit 0, then
// the next byte from bit 7 (DBC's numbering).
template <typename Fn>
void for_each_byte(const CanSignal& s, std::size_t size_bytes, Fn&& fn) {
  std::size_t byte = s.start_bit / 8U;
  const unsigned length = s.length;
  if (s.little_endian) {
    unsigned low = s.start_bit % 8U;
    for (unsigned done = 0; done < length && byte < size_bytes; ++byte) {
      const unsigned n = std::min(8U - low, length - done);
      fn(byte, low, n, done);
      done += n;
      low = 0;
    }
  } else {
    unsigned top = s.start_bit % 8U;  // the highest bit of this byte that belongs to the signal
    for (unsigned remaining = length; remaining > 0 && byte < size_bytes; ++byte) {
      const unsigned n = std::min(top + 1U, remaining);
      remaining -= n;
      fn(byte, top + 1U - n, n, remaining);
      top = 7;
    }
  }
}

// ---- validation helpers ---------------------------------------------------------------------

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

// The same in plain decimal notation ("0.00006103515625"), for DBC numbers: some DBC parsers
// read no exponent.
std::string format_dbc_number(double v) {
  std::array<char, 400> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::fixed);
  return std::string(buf.data(), r.ptr);
}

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

CanFrameBytes empty_frame(const CanFrameLayout& f) {
  CanFrameBytes b;
  b.id = f.id;
  b.extended = f.extended;
  b.dlc = f.dlc;
  return b;
}

bool matches(const CanFrameLayout& f, const CanFrameBytes& b) {
  return b.id == f.id && b.extended == f.extended && b.dlc >= f.dlc;
}

std::span<std::uint8_t> payload_of(CanFrameBytes& b) { return {b.data.data(), b.dlc}; }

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

template <typename T>
T read_uint(const CanSignalHandle& h, const CanFrameBytes& b) {
  return static_cast<T>(h.read_raw(b.payload()));
}

std::uint32_t dbc_id(const CanFrameLayout& f) { return f.extended ? (f.id | 0x80000000U) : f.id; }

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

// ---- signals --------------------------------------------------------------------------------

static_assert(sizeof(CanSignalHandle) == 64, "a signal handle is one cache line");

CanSignalHandle::CanSignalHandle(const CanSignal& s, std::size_t payload_bytes)
    : present_(true),
      length_(s.length),
      is_signed_(s.is_signed),
      factor_(s.factor),
      offset_(s.offset) {
  std::array<std::uint8_t, kMaxPieces> shifts{};
  for_each_byte(s, payload_bytes, [&](std::size_t byte, unsigned low, unsigned n, unsigned shift) {
    if (shift >= 64 || piece_count_ == kMaxPieces) return;  // only past a length of 64
    shifts[piece_count_] = static_cast<std::uint8_t>(shift);
    pieces_[piece_count_++] = Piece{static_cast<std::uint8_t>(byte), static_cast<std::uint8_t>(low),
                                    static_cast<std::uint8_t>(n)};
  });
  // Motorola order visits the bytes from the most significant: keep them from the least.
  if (piece_count_ > 1 && shifts[0] > shifts[1]) {
    std::reverse(pieces_.begin(), pieces_.begin() + piece_count_);
    std::reverse(shifts.begin(), shifts.begin() + piece_count_);
  }
  first_shift_ = shifts[0];
  // What the bits can hold, intersected with [min, max] in raw units.
  const RawRange bits = bits_range(s);
  raw_lo_ = bits.lo;
  raw_hi_ = bits.hi;
  const double lo = std::round((s.min - s.offset) / s.factor);
  const double hi = std::round((s.max - s.offset) / s.factor);
  if (lo > static_cast<double>(raw_lo_)) raw_lo_ = saturating_int64(lo);
  if (hi < static_cast<double>(raw_hi_)) raw_hi_ = saturating_int64(hi);
}

// Writes the low length bits of `raw`; the payload's other bits keep their values.
void CanSignalHandle::put(std::uint64_t raw, std::span<std::uint8_t> data) const {
  std::uint8_t* const bytes = data.data();
  unsigned shift = first_shift_;
  for (std::size_t i = 0; i < piece_count_; ++i) {
    const Piece& p = pieces_[i];
    const unsigned mask = p.mask();
    const unsigned bits = static_cast<unsigned>(raw >> shift) << p.low;
    bytes[p.byte] = static_cast<std::uint8_t>((bytes[p.byte] & ~mask) | (bits & mask));
    shift += p.bits;
  }
}

bool CanSignalHandle::write_raw(std::int64_t raw, std::span<std::uint8_t> data) const {
  if (!present_) return false;
  const std::int64_t clamped = std::clamp(raw, raw_lo_, raw_hi_);
  put(static_cast<std::uint64_t>(clamped), data);
  return clamped != raw;
}

bool CanSignalHandle::write(double physical, std::span<std::uint8_t> data) const {
  if (!present_) return false;
  const auto raw_lo_value = static_cast<double>(raw_lo_);
  const auto raw_hi_value = static_cast<double>(raw_hi_);
  if (std::isnan(physical)) {  // the raw value nearest to physical 0
    const double zero = std::round(-offset_ / factor_);
    put(static_cast<std::uint64_t>(saturating_int64(std::clamp(zero, raw_lo_value, raw_hi_value))),
        data);
    return true;
  }
  const double rounded = std::round((physical - offset_) / factor_);  // +-inf stays inf
  std::int64_t raw = 0;
  bool clamped = false;
  if (rounded < raw_lo_value) {
    raw = raw_lo_;
    clamped = true;
  } else if (rounded > raw_hi_value) {
    raw = raw_hi_;
    clamped = true;
  } else {
    raw = static_cast<std::int64_t>(rounded);
  }
  put(static_cast<std::uint64_t>(raw), data);
  return clamped;
}

std::int64_t CanSignalHandle::read_raw(std::span<const std::uint8_t> data) const {
  const std::uint8_t* const bytes = data.data();
  std::uint64_t raw = 0;
  unsigned shift = first_shift_;
  for (std::size_t i = 0; i < piece_count_; ++i) {
    const Piece& p = pieces_[i];
    raw |= std::uint64_t{(bytes[p.byte] & p.mask()) >> p.low} << shift;
    shift += p.bits;
  }
  if (is_signed_ && length_ < 64 && ((raw >> (length_ - 1)) & 1U)) {
    raw |= ~std::uint64_t{0} << length_;  // sign-extend
  }
  return static_cast<std::int64_t>(raw);
}

double CanSignalHandle::read(std::span<const std::uint8_t> data) const {
  return static_cast<double>(read_raw(data)) * factor_ + offset_;
}

std::int64_t read_signal_raw(const CanSignal& s, std::span<const std::uint8_t> data) {
  return CanSignalHandle(s, data.size()).read_raw(data);
}

double read_signal(const CanSignal& s, std::span<const std::uint8_t> data) {
  return CanSignalHandle(s, data.size()).read(data);
}

bool write_signal_raw(const CanSignal& s, std::int64_t raw, std::span<std::uint8_t> data) {
  return CanSignalHandle(s, data.size()).write_raw(raw, data);
}

bool write_signal(const CanSignal& s, double physical, std::span<std::uint8_t> data) {
  return CanSignalHandle(s, data.size()).write(physical, data);
}

// ---- frames ---------------------------------------------------------------------------------

namespace {

// gyro_rate and gyro_rate_z, which have the same shape (two rates, the counter, the status), by
// one piece of code: the z frame's encoding runs the instructions the rate frame's just ran.
[[gnu::noinline]] void encode_two_rates(const CanFrameLayout& f, const CanSignalHandle& first,
                                        const CanSignalHandle& second,
                                        const CanSignalHandle& counter_signal,
                                        const CanSignalHandle& status_signal, double first_dps,
                                        double second_dps, std::uint8_t counter,
                                        std::uint8_t status, CanFrameBytes& b) {
  // Field by field (not from a temporary frame, whose copy stalls on store forwarding).
  b.id = f.id;
  b.extended = f.extended;
  b.dlc = f.dlc;
  b.data.fill(0);
  const std::span<std::uint8_t> data = payload_of(b);
  bool saturated = first.write(first_dps, data);
  saturated = second.write(second_dps, data) || saturated;
  if (saturated) status = static_cast<std::uint8_t>(status | kCanStatusSaturated);
  (void)counter_signal.write_raw(counter, data);
  (void)status_signal.write_raw(status, data);
}

}  // namespace

CanFrameBytes encode_rate_frame(const CanLayout& layout, double corrected_x_dps,
                                double corrected_y_dps, std::uint8_t counter, std::uint8_t status) {
  const CanRateHandles& h = layout.handles().rate;
  CanFrameBytes b;
  encode_two_rates(layout.rate, h.rate_x, h.rate_y, h.counter, h.status, corrected_x_dps,
                   corrected_y_dps, counter, status, b);
  return b;
}

CanFrameBytes encode_rate_z_frame(const CanLayout& layout, double corrected_z_dps, double raw_z_dps,
                                  std::uint8_t counter, std::uint8_t status) {
  const CanRateZHandles& h = layout.handles().rate_z;
  CanFrameBytes b;
  encode_two_rates(layout.rate_z, h.rate_z, h.raw_rate_z, h.counter, h.status, corrected_z_dps,
                   raw_z_dps, counter, status, b);
  return b;
}

std::size_t encode_rate_frames(const CanLayout& layout, const CanRateFramesValues& v,
                               std::span<CanFrameBytes, 2> frames) {
  const CanLayoutHandles& h = layout.handles();
  encode_two_rates(layout.rate, h.rate.rate_x, h.rate.rate_y, h.rate.counter, h.rate.status,
                   v.rate_x_dps, v.rate_y_dps, v.counter, v.status, frames[0]);
  if (!v.with_z) return 1;
  encode_two_rates(layout.rate_z, h.rate_z.rate_z, h.rate_z.raw_rate_z, h.rate_z.counter,
                   h.rate_z.status, v.rate_z_dps, v.raw_rate_z_dps, v.counter, v.z_status,
                   frames[1]);
  return 2;
}

CanFrameBytes encode_aux_frame(const CanLayout& layout, double temp_degC, double raw_x_dps,
                               double raw_y_dps) {
  const CanAuxHandles& h = layout.handles().aux;
  CanFrameBytes b = empty_frame(layout.aux);
  const std::span<std::uint8_t> data = payload_of(b);
  (void)h.temperature.write(temp_degC, data);
  (void)h.raw_rate_x.write(raw_x_dps, data);
  (void)h.raw_rate_y.write(raw_y_dps, data);
  return b;
}

CanFrameBytes encode_heartbeat_frame(const CanLayout& layout, const CanHeartbeatValues& v) {
  const CanHeartbeatHandles& h = layout.handles().heartbeat;
  CanFrameBytes b = empty_frame(layout.heartbeat);
  const std::span<std::uint8_t> data = payload_of(b);
  (void)h.state.write_raw(v.state, data);
  return b;
}

CanFrameBytes encode_diagnostic_frame(const CanLayout& layout, const CanHeartbeatValues& v) {
  const CanDiagnosticHandles& h = layout.handles().diagnostic;
  CanFrameBytes b = empty_frame(layout.diagnostic);
  const std::span<std::uint8_t> data = payload_of(b);
  (void)h.device_status.write_raw(v.device_status, data);
  (void)h.uptime.write_raw(v.uptime_s, data);
  (void)h.can_dropped.write_raw(v.can_dropped, data);
  return b;
}

CanFrameBytes encode_error_frame(const CanLayout& layout, const CanErrorValues& v) {
  const CanErrorHandles& h = layout.handles().error;
  CanFrameBytes b = empty_frame(layout.error);
  const std::span<std::uint8_t> data = payload_of(b);
  (void)h.fault_code.write_raw(static_cast<std::uint16_t>(v.fault_code), data);
  (void)h.error_register.write_raw(v.error_register, data);
  (void)h.fault_events.write_raw(v.fault_events, data);
  (void)h.fault_detail.write_raw(v.fault_detail, data);
  return b;
}

std::optional<CanRateValues> decode_rate_frame(const CanLayout& layout,
                                               const CanFrameBytes& frame) {
  if (!matches(layout.rate, frame)) return std::nullopt;
  const CanRateHandles& h = layout.handles().rate;
  CanRateValues v;
  v.rate_x_dps = h.rate_x.read(frame.payload());
  v.rate_y_dps = h.rate_y.read(frame.payload());
  v.counter = read_uint<std::uint8_t>(h.counter, frame);
  v.status = read_uint<std::uint8_t>(h.status, frame);
  return v;
}

std::optional<CanRateZValues> decode_rate_z_frame(const CanLayout& layout,
                                                  const CanFrameBytes& frame) {
  if (!matches(layout.rate_z, frame)) return std::nullopt;
  const CanRateZHandles& h = layout.handles().rate_z;
  CanRateZValues v;
  v.rate_z_dps = h.rate_z.read(frame.payload());
  v.raw_rate_z_dps = h.raw_rate_z.read(frame.payload());
  v.counter = read_uint<std::uint8_t>(h.counter, frame);
  v.status = read_uint<std::uint8_t>(h.status, frame);
  return v;
}

std::optional<CanAuxValues> decode_aux_frame(const CanLayout& layout, const CanFrameBytes& frame) {
  if (!matches(layout.aux, frame)) return std::nullopt;
  const CanAuxHandles& h = layout.handles().aux;
  CanAuxValues v;
  v.temp_degC = h.temperature.read(frame.payload());
  v.raw_rate_x_dps = h.raw_rate_x.read(frame.payload());
  v.raw_rate_y_dps = h.raw_rate_y.read(frame.payload());
  return v;
}

std::optional<CanHeartbeatValues> decode_heartbeat_frame(const CanLayout& layout,
                                                         const CanFrameBytes& frame) {
  if (!matches(layout.heartbeat, frame)) return std::nullopt;
  const CanHeartbeatHandles& h = layout.handles().heartbeat;
  CanHeartbeatValues v;
  v.state = read_uint<std::uint8_t>(h.state, frame);
  return v;
}

std::optional<CanHeartbeatValues> decode_diagnostic_frame(const CanLayout& layout,
                                                          const CanFrameBytes& frame) {
  if (!matches(layout.diagnostic, frame)) return std::nullopt;
  const CanDiagnosticHandles& h = layout.handles().diagnostic;
  CanHeartbeatValues v;
  v.device_status = read_uint<std::uint8_t>(h.device_status, frame);
  v.uptime_s = read_uint<std::uint32_t>(h.uptime, frame);
  v.can_dropped = read_uint<std::uint16_t>(h.can_dropped, frame);
  return v;
}

std::optional<CanErrorValues> decode_error_frame(const CanLayout& layout,
                                                 const CanFrameBytes& frame) {
  if (!matches(layout.error, frame)) return std::nullopt;
  const CanErrorHandles& h = layout.handles().error;
  CanErrorValues v;
  v.fault_code = static_cast<CanFaultCode>(read_uint<std::uint16_t>(h.fault_code, frame));
  v.error_register = read_uint<std::uint8_t>(h.error_register, frame);
  v.fault_events = read_uint<std::uint16_t>(h.fault_events, frame);
  v.fault_detail = read_uint<std::uint32_t>(h.fault_detail, frame);
  return v;
}

// ---- DBC ------------------------------------------------------------------------------------

std::string generate_dbc(const CanLayout& layout) {
  std::string out;
  out += "VERSION \"\"\n\n\n";
  out += "NS_ :\n";
  for (const std::string_view ns : {"NS_DESC_",     "CM_",
                                    "BA_DEF_",      "BA_",
                                    "VAL_",         "CAT_DEF_",
                                    "CAT_",         "FILTER",
                                    "BA_DEF_DEF_",  "EV_DATA_",
                                    "ENVVAR_DATA_", "SGTYPE_",
                                    "SGTYPE_VAL_",  "BA_DEF_SGTYPE_",
                                    "BA_SGTYPE_",   "SIG_TYPE_REF_",
                                    "VAL_TABLE_",   "SIG_GROUP_",
                                    "SIG_VALTYPE_", "SIGTYPE_VALTYPE_",
                                    "BO_TX_BU_",    "BA_DEF_REL_",
                                    "BA_REL_",      "BA_DEF_DEF_REL_",
                                    "BU_SG_REL_",   "BU_EV_REL_",
                                    "BU_BO_REL_",   "SG_MUL_VAL_"}) {
    out += "\t";
    out += ns;
    out += "\n";
  }
  out += "\nBS_:\n\nBU_: GYROGATE SERVO\n\n";

  for (const CanFrameLayout* f : layout.frames()) {
    out += "\nBO_ " + std::to_string(dbc_id(*f)) + " " + f->name + ": " + std::to_string(f->dlc) +
           " GYROGATE\n";
    for (const CanSignal& s : f->signals) {
      out += " SG_ " + s.name + " : " + std::to_string(s.start_bit) + "|" +
             std::to_string(s.length) + "@" + (s.little_endian ? "1" : "0") +
             (s.is_signed ? "-" : "+") + " (" + format_dbc_number(s.factor) + "," +
             format_dbc_number(s.offset) + ") [" + format_dbc_number(s.min) + "|" +
             format_dbc_number(s.max) + "] \"" + s.unit + "\" SERVO\n";
    }
  }
  out += "\n\n";

  out +=
      "CM_ \"gyrogate CAN output. Generated from protocol/can_layout.cpp "
      "(gyrogate --print-dbc); do not edit by hand.\";\n";
  out +=
      "CM_ BU_ GYROGATE \"The gyro gateway: gyro rates in on RS422, compensated rates out "
      "on CAN\";\n";
  out += "CM_ BU_ SERVO \"The servo controller that uses the rates as loop feedback\";\n";
  for (const CanFrameLayout* f : layout.frames()) {
    const std::string id = std::to_string(dbc_id(*f));
    if (!f->comment.empty()) out += "CM_ BO_ " + id + " \"" + f->comment + "\";\n";
    for (const CanSignal& s : f->signals) {
      if (!s.comment.empty()) out += "CM_ SG_ " + id + " " + s.name + " \"" + s.comment + "\";\n";
    }
  }

  out += "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 " + std::to_string(kCanMaxPeriodMs) + ";\n";
  out += "BA_DEF_DEF_ \"GenMsgCycleTime\" 0;\n";
  for (const CanFrameLayout* f : layout.frames()) {
    if (f->trigger == CanTrigger::kPeriodic && f->period_ms > 0) {
      out += "BA_ \"GenMsgCycleTime\" BO_ " + std::to_string(dbc_id(*f)) + " " +
             std::to_string(f->period_ms) + ";\n";
    }
  }

  for (const CanFrameLayout* f : layout.frames()) {
    for (const CanSignal& s : f->signals) {
      if (s.values.empty()) continue;
      out += "VAL_ " + std::to_string(dbc_id(*f)) + " " + s.name;
      for (const CanValueName& v : s.values) {
        out += " " + std::to_string(v.raw) + " \"" + v.name + "\"";
      }
      out += " ;\n";
    }
  }
  return out;
}

}  // namespace gyrogate::protocol
