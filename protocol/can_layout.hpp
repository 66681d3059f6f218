// The gateway's CAN output as one table: six frames, their signals, bit positions and scales.
// The encoders below and the DBC file (generate_dbc) are both derived from this table; no bit
// position is written anywhere else. Sources for the conventions: shared/notes/field-facts.md
// (CANopen CiA 301 identifiers, DBC syntax).
//
// Default layout (default_can_layout(); every frame 8 bytes, all signals Intel/little-endian,
// start bits count from bit 0 of byte 0 as in a DBC file with @1):
//
// gyro_rate      id 0x181 (TPDO1 of node 1), one per published sample (transmission mode)
//   bits  0-23   rate_x    int24  2^-14 deg/s per LSB, [-512, 511.99993896484375] deg/s,
//                          the corrected (compensated) rate; the bypassed raw rate when
//                          compensation is off or no model is loaded (status bits 0/1)
//   bits 24-47   rate_y    int24  same scale
//   bits 48-55   counter   uint8  +1 per published frame, wraps 255 -> 0
//   bits 56-63   status    uint8  kCanStatus* bits below
// gyro_rate_z    id 0x381 (TPDO3 of node 1), right after each gyro_rate frame, only when the
//                gyro's frame has a Z rate (the gateway sends it; the layout always has it)
//   bits  0-23   rate_z      int24  2^-14 deg/s per LSB, corrected rate about Z
//   bits 24-47   raw_rate_z  int24  same scale, the raw rate (the block mean when averaged):
//                            the aux frame has no room left for a third raw rate
//   bits 48-55   counter     uint8  the counter of the gyro_rate frame it follows
//   bits 56-63   status      uint8  the gyro_rate frame's bits, compensation on (bit 1) for Z
//                                   and saturated (bit 3) for this frame's rates
//   A second PDO rather than a wider frame: x and y stay where a servo controller configured
//   for two axes expects them, and the frame fits classic CAN (CAN FD sends the same frames).
// gyro_aux       id 0x281 (TPDO2 of node 1), periodic (aux period, default 100 ms)
//   bits  0-15   temperature  int16  0.01 degC per LSB, [-327.68, 327.67] degC (0 when the
//                             gyro frame carries no temperature)
//   bits 16-39   raw_rate_x   int24  2^-14 deg/s per LSB: the gyro's rate before compensation,
//   bits 40-63   raw_rate_y   int24  at the rate frame's scale so raw and corrected compare
//                             exactly. Chosen over int16 because int16 at this resolution would
//                             cover only +-2 deg/s, and int16 at a coarser scale would hide the
//                             correction (a few millidegrees per second) in quantisation.
// gyro_heartbeat id 0x701 (0x700 + node 1), periodic (heartbeat period, default 1000 ms;
//                CANopen object 0x1017), and the boot-up message (state 0) at start: 1 byte
//   bits  0-7    state          uint8   CANopen NMT state: 0 boot-up, 4 stopped,
//                                       5 operational, 127 pre-operational
// gyro_diagnostic id 0x481 (TPDO4 of node 1), with each heartbeat while operational
//   bits  0-7    device_status  uint8   the same kCanStatus* bits as the rate frame
//   bits  8-39   uptime         uint32  seconds since the gateway started
//   bits 40-55   can_dropped    uint16  CAN frames dropped (queue full, interface down,
//                                       bus-off) since start, modulo 65536
//   (until map version 2 these three rode in an 8-byte heartbeat, which a CiA 301 heartbeat
//   consumer refuses)
// gyro_error     id 0x081 (EMCY of node 1), sent when a fault appears or clears
//   bits  0-15   fault_code      uint16  CanFaultCode (CiA 301 emergency error code classes;
//                                        0x0000 = the faults cleared)
//   bits 16-23   error_register  uint8   CiA 301 error register, kCanErrorRegister* bits
//   bits 24-39   fault_events    uint16  faults raised since start, modulo 65536
//   bits 40-63   fault_detail    uint24  fault-specific count (for example bad checksums or
//                                        dropped frames so far), saturating at 0xFFFFFF
//
// Ids are parameters (CanLayoutIds): 11-bit (0..0x7FF) or, with `extended`, 29-bit
// (0..0x1FFFFFFF). CanFrameBytes::id never carries flag bits; `extended` says which kind.
//
// One concept a file: protocol/can_layout.cpp (the table above, its validation and the signal
// handles), protocol/can_signal_packing.cpp (CanSignalHandle, read_signal, write_signal; the bit
// numbering in protocol/can_signal_bits.hpp), protocol/can_frame_codecs.cpp (encode_*_frame,
// decode_*_frame), protocol/can_dbc.cpp (generate_dbc).
//
// Everything here is pure: plain data and functions without state, callable from any thread.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace gyrogate::protocol {

// Rate frame (and heartbeat device_status) status bits.
inline constexpr std::uint8_t kCanStatusModelLoaded = 1U << 0;  // a model file is in use
// Compensation is on: the rates are the model's output. Clear: bypass, rates are the raw ones.
inline constexpr std::uint8_t kCanStatusCompensationOn = 1U << 1;
// One or more gyro frames were lost (a gap in the gyro's frame counter, or frames rejected for
// a bad checksum) between the previous published sample and this one.
inline constexpr std::uint8_t kCanStatusAfterGap = 1U << 2;
// A rate in this frame was out of the signal's range and was clamped to it. The rate encoder
// sets this bit itself.
inline constexpr std::uint8_t kCanStatusSaturated = 1U << 3;
// A fault is active (the last error frame says which).
inline constexpr std::uint8_t kCanStatusFault = 1U << 4;
// The gyro's own status field reports a problem (STIM300 status byte non-zero, ...).
inline constexpr std::uint8_t kCanStatusGyroStatus = 1U << 5;
// The last model reload was refused (invalid file); the previous model stays in use.
inline constexpr std::uint8_t kCanStatusModelRejected = 1U << 6;
// The sample lay outside the model's trained envelope (a schema-2 model, model/gyro_model.hpp):
// the rates are the model's lead filter and linear stage alone, the network was not evaluated. With
// averaging: a sample of the block did. Never set by a schema-1 model (it records no envelope).
inline constexpr std::uint8_t kCanStatusOutOfEnvelope = 1U << 7;

// CANopen NMT states as the heartbeat carries them (CiA 301).
inline constexpr std::uint8_t kCanNmtBootUp = 0x00;
inline constexpr std::uint8_t kCanNmtStopped = 0x04;
inline constexpr std::uint8_t kCanNmtOperational = 0x05;
inline constexpr std::uint8_t kCanNmtPreOperational = 0x7F;

// Fault codes of the error frame, from the CiA 301 emergency error code classes; 0xFFxx are
// "device specific" codes of this gateway.
enum class CanFaultCode : std::uint16_t {
  kNone = 0x0000,                // error reset: the faults have cleared
  kGeneric = 0x1000,             // generic error
  kCanOverrun = 0x8110,          // CAN frames were dropped (transmit queue full)
  kCanRecoveredBusOff = 0x8140,  // recovered from bus-off / interface down
  kModelRejected = 0x6300,       // data set: the model file was refused, old model kept
  kGyroDeviceLost = 0xFF01,      // the serial device disappeared (adapter unplugged)
  kGyroTimeout = 0xFF02,         // no valid gyro frame within the expected time
  kGyroFrameErrors = 0xFF03,     // bad checksums or lost gyro frames
  kGyroStatus = 0xFF04,          // the gyro's own status reports a problem
};

// CiA 301 error register bits (error frame byte 2).
inline constexpr std::uint8_t kCanErrorRegisterGeneric = 1U << 0;        // any fault active
inline constexpr std::uint8_t kCanErrorRegisterCommunication = 1U << 4;  // CAN or serial link
inline constexpr std::uint8_t kCanErrorRegisterManufacturer = 1U << 7;   // gyro or model fault

// One signal of a frame, in DBC terms. physical = raw * factor + offset.
// - start_bit: little_endian (DBC @1, Intel): the position of the least significant bit,
//   byte * 8 + bit (bit 0 = least significant bit of the byte). Big-endian (@0, Motorola): the
//   position of the most significant bit in the same numbering, following DBC's convention
//   that the signal continues at the next byte's bit 7.
// - length: 1..32 bits. is_signed: two's complement.
// - factor > 0 and finite; min <= max: the physical range an encoder clamps to (intersected
//   with what the raw bits can hold).
// - name, unit: printable ASCII; name a C identifier, unique within the frame. No '"' in unit
//   or comment.
// - values: names of particular raw values (DBC VAL_), e.g. the NMT states; may be empty.
struct CanValueName {
  std::int64_t raw = 0;
  std::string name;  // C identifier
  friend bool operator==(const CanValueName&, const CanValueName&) = default;
};

struct CanSignal {
  std::string name;
  std::uint16_t start_bit = 0;
  std::uint8_t length = 8;
  bool little_endian = true;
  bool is_signed = false;
  double factor = 1.0;
  double offset = 0.0;
  double min = 0.0;
  double max = 0.0;
  std::string unit;
  std::string comment;  // goes into the DBC as CM_ SG_; may be empty
  std::vector<CanValueName> values;

  friend bool operator==(const CanSignal&, const CanSignal&) = default;
};

// When a frame is sent.
enum class CanTrigger : std::uint8_t {
  kPerSample,  // with each published sample (every sample, decimated, averaged or on SYNC)
  kPeriodic,   // every period_ms (0: the frame is disabled)
  kOnEvent,    // when a fault appears or clears
};

struct CanFrameLayout {
  std::string name;       // C identifier, the DBC message name
  std::uint32_t id = 0;   // without flag bits
  bool extended = false;  // 29-bit id
  std::uint8_t dlc = 8;   // data bytes: 0..8, or a CAN FD length (12, 16, 20, 24, 32, 48, 64)
  std::vector<CanSignal> signals;
  CanTrigger trigger = CanTrigger::kPerSample;
  std::uint32_t period_ms = 0;  // kPeriodic only; at most kCanMaxPeriodMs
  std::string comment;          // CM_ BO_ in the DBC

  // The signal called `name`, or nullptr.
  [[nodiscard]] const CanSignal* signal(std::string_view name) const;

  friend bool operator==(const CanFrameLayout&, const CanFrameLayout&) = default;
};

// One signal prepared for packing into, and unpacking from, a payload of a given size: the
// bytes it covers with their masks, and its raw range, computed once from a CanSignal (the work
// write_signal() and read_signal() do on every call). The encoders and decoders below use the
// handles a CanLayout resolves, so they look up no signal by name and compute no range per
// frame. A default-constructed handle stands for a missing signal: it writes nothing (write
// returns false) and reads 0. Plain value, callable from any thread. One cache line (aligned):
// encoding or decoding a signal reads one line (the data path's frames, after the serial thread
// slept, are mostly cache misses).
class alignas(64) CanSignalHandle {
 public:
  CanSignalHandle() = default;
  // For payloads of `payload_bytes` bytes: bits of the signal past them are left out, as
  // write_signal() leaves them out. Lengths above 64 are outside every contract (only the low
  // 64 bits are packed).
  CanSignalHandle(const CanSignal& signal, std::size_t payload_bytes);

  [[nodiscard]] bool present() const { return present_; }

  // What write_signal_raw(), write_signal(), read_signal_raw() and read_signal() do with the
  // signal, bit for bit. `data` must hold payload_bytes bytes.
  bool write_raw(std::int64_t raw, std::span<std::uint8_t> data) const;
  bool write(double physical, std::span<std::uint8_t> data) const;
  [[nodiscard]] std::int64_t read_raw(std::span<const std::uint8_t> data) const;
  [[nodiscard]] double read(std::span<const std::uint8_t> data) const;

  friend bool operator==(const CanSignalHandle&, const CanSignalHandle&) = default;

 private:
  // The signal's bits in one payload byte. The pieces are kept in order of significance, from
  // the lowest: a piece's significance in the raw value is that of the one before plus the
  // bits of the one before.
  struct Piece {
    std::uint8_t byte = 0;  // index in the payload (at most 64 bytes)
    std::uint8_t low = 0;   // lowest bit of the signal in that byte
    std::uint8_t bits = 0;  // how many bits of the signal that byte holds (1 to 8)
    [[nodiscard]] unsigned mask() const { return ((1U << bits) - 1U) << low; }
    friend bool operator==(const Piece&, const Piece&) = default;
  };
  static constexpr std::size_t kMaxPieces = 9;  // 64 bits starting mid-byte span 9 bytes

  void put(std::uint64_t raw, std::span<std::uint8_t> data) const;

  bool present_ = false;
  std::uint8_t piece_count_ = 0;
  std::uint8_t length_ = 0;
  bool is_signed_ = false;
  std::uint8_t first_shift_ = 0;  // significance in the raw value of pieces_[0]'s bit `low`
  std::array<Piece, kMaxPieces> pieces_{};
  double factor_ = 1.0;
  double offset_ = 0.0;
  // What the bits can hold intersected with [min, max], in raw units.
  std::int64_t raw_lo_ = 0;
  std::int64_t raw_hi_ = 0;
};

// The signals each encoder and decoder uses, by frame (kCanSignal* names below).
struct CanRateHandles {
  CanSignalHandle rate_x, rate_y, counter, status;
  friend bool operator==(const CanRateHandles&, const CanRateHandles&) = default;
};
struct CanRateZHandles {
  CanSignalHandle rate_z, raw_rate_z, counter, status;
  friend bool operator==(const CanRateZHandles&, const CanRateZHandles&) = default;
};
struct CanAuxHandles {
  CanSignalHandle temperature, raw_rate_x, raw_rate_y;
  friend bool operator==(const CanAuxHandles&, const CanAuxHandles&) = default;
};
struct CanHeartbeatHandles {
  CanSignalHandle state;
  friend bool operator==(const CanHeartbeatHandles&, const CanHeartbeatHandles&) = default;
};
struct CanDiagnosticHandles {
  CanSignalHandle device_status, uptime, can_dropped;
  friend bool operator==(const CanDiagnosticHandles&, const CanDiagnosticHandles&) = default;
};
struct CanErrorHandles {
  CanSignalHandle fault_code, error_register, fault_events, fault_detail;
  friend bool operator==(const CanErrorHandles&, const CanErrorHandles&) = default;
};
struct CanLayoutHandles {
  CanRateHandles rate;
  CanRateZHandles rate_z;
  CanAuxHandles aux;
  CanHeartbeatHandles heartbeat;
  CanErrorHandles error;
  CanDiagnosticHandles diagnostic;
  friend bool operator==(const CanLayoutHandles&, const CanLayoutHandles&) = default;
};

// Default ids: CANopen identifiers of node 1.
inline constexpr std::uint32_t kCanDefaultRateId = 0x181;        // TPDO1
inline constexpr std::uint32_t kCanDefaultRateZId = 0x381;       // TPDO3
inline constexpr std::uint32_t kCanDefaultAuxId = 0x281;         // TPDO2
inline constexpr std::uint32_t kCanDefaultHeartbeatId = 0x701;   // heartbeat (NMT error control)
inline constexpr std::uint32_t kCanDefaultErrorId = 0x081;       // EMCY
inline constexpr std::uint32_t kCanDefaultDiagnosticId = 0x481;  // TPDO4
inline constexpr std::uint32_t kCanSyncId = 0x080;               // CANopen SYNC
inline constexpr std::uint32_t kCanMaxStandardId = 0x7FF;
inline constexpr std::uint32_t kCanMaxExtendedId = 0x1FFFFFFF;
inline constexpr std::uint32_t kCanMaxPeriodMs = 65535;  // as CANopen's 16-bit heartbeat time

struct CanLayoutIds {
  std::uint32_t rate = kCanDefaultRateId;
  std::uint32_t rate_z = kCanDefaultRateZId;
  std::uint32_t aux = kCanDefaultAuxId;
  std::uint32_t heartbeat = kCanDefaultHeartbeatId;
  std::uint32_t error = kCanDefaultErrorId;
  std::uint32_t diagnostic = kCanDefaultDiagnosticId;
  bool extended = false;  // all six ids are 29-bit

  friend bool operator==(const CanLayoutIds&, const CanLayoutIds&) = default;
};

// The CANopen default ids of `node_id` (1..127): TPDO1 0x180 + n, TPDO3 0x380 + n, TPDO2 0x280 + n,
// heartbeat 0x700 + n, EMCY 0x080 + n, TPDO4 (diagnostic) 0x480 + n; 11-bit.
[[nodiscard]] CanLayoutIds canopen_ids(std::uint8_t node_id);

struct CanLayoutParams {
  CanLayoutIds ids;
  std::uint32_t aux_period_ms = 100;         // 0: no aux frame
  std::uint32_t heartbeat_period_ms = 1000;  // 0: no heartbeat (CANopen convention)

  friend bool operator==(const CanLayoutParams&, const CanLayoutParams&) = default;
};

struct CanLayout {
  CanFrameLayout rate;
  CanFrameLayout rate_z;
  CanFrameLayout aux;
  CanFrameLayout heartbeat;
  CanFrameLayout error;
  CanFrameLayout diagnostic;

  // The six frames in the order rate, rate_z, aux, heartbeat, error, diagnostic.
  [[nodiscard]] std::array<const CanFrameLayout*, 6> frames() const {
    return {&rate, &rate_z, &aux, &heartbeat, &error, &diagnostic};
  }

  // std::nullopt when usable, else one message naming the frame (and signal) and the violated
  // constraint with the values: ids in range for their kind and pairwise distinct, names C
  // identifiers, dlc a valid length, signals inside the dlc and not overlapping, lengths
  // 1..32, factor > 0 and offset, min, max finite with min <= max, value names C identifiers
  // that fit the signal, period_ms <= kCanMaxPeriodMs, the signals the encoders need present
  // (kCanSignal* names below), no '"' in units and comments, and handles() resolved from
  // the frames as they are.
  [[nodiscard]] std::optional<std::string> validate() const;

  // Resolves handles() from the six frames. make_can_layout() does it; call it again after
  // changing a frame's signals or dlc (until then validate() reports the layout as stale, and
  // the encoders would pack the old signals).
  void resolve();

  // The signals of the encoders and decoders, resolved by resolve(): empty handles in a
  // default-constructed layout.
  [[nodiscard]] const CanLayoutHandles& handles() const { return handles_; }

  // Equal frames (and handles, which follow from the frames once resolved).
  friend bool operator==(const CanLayout&, const CanLayout&) = default;

 private:
  CanLayoutHandles handles_;
};

// The table above with the given ids and periods. The result passes validate() when the ids are
// in range for their kind and distinct.
[[nodiscard]] CanLayout make_can_layout(const CanLayoutParams& params = {});
[[nodiscard]] CanLayout default_can_layout();

// Signal names the encoders and decoders use.
inline constexpr std::string_view kCanSignalRateX = "rate_x";
inline constexpr std::string_view kCanSignalRateY = "rate_y";
inline constexpr std::string_view kCanSignalRateZ = "rate_z";
inline constexpr std::string_view kCanSignalRawRateZ = "raw_rate_z";
inline constexpr std::string_view kCanSignalCounter = "counter";
inline constexpr std::string_view kCanSignalStatus = "status";
inline constexpr std::string_view kCanSignalTemperature = "temperature";
inline constexpr std::string_view kCanSignalRawRateX = "raw_rate_x";
inline constexpr std::string_view kCanSignalRawRateY = "raw_rate_y";
inline constexpr std::string_view kCanSignalState = "state";
inline constexpr std::string_view kCanSignalDeviceStatus = "device_status";
inline constexpr std::string_view kCanSignalUptime = "uptime";
inline constexpr std::string_view kCanSignalCanDropped = "can_dropped";
inline constexpr std::string_view kCanSignalFaultCode = "fault_code";
inline constexpr std::string_view kCanSignalErrorRegister = "error_register";
inline constexpr std::string_view kCanSignalFaultEvents = "fault_events";
inline constexpr std::string_view kCanSignalFaultDetail = "fault_detail";

inline constexpr double kCanRateFactorDpsPerLsb = 1.0 / 16384.0;  // 2^-14 deg/s
inline constexpr double kCanTemperatureFactorDegCPerLsb = 0.01;

// One CAN or CAN FD frame's bytes: data[0, dlc) is the payload, the rest is 0.
struct CanFrameBytes {
  std::uint32_t id = 0;  // without flag bits (no CAN_EFF_FLAG)
  bool extended = false;
  std::uint8_t dlc = 0;
  std::array<std::uint8_t, 64> data{};

  [[nodiscard]] std::span<const std::uint8_t> payload() const { return {data.data(), dlc}; }
  friend bool operator==(const CanFrameBytes&, const CanFrameBytes&) = default;
};

// Signal access. `data` must hold the signal's bytes (the layout's dlc); the functions assume
// a signal that passed CanLayout::validate().
// The raw value, sign-extended when is_signed.
[[nodiscard]] std::int64_t read_signal_raw(const CanSignal& signal,
                                           std::span<const std::uint8_t> data);
// raw * factor + offset.
[[nodiscard]] double read_signal(const CanSignal& signal, std::span<const std::uint8_t> data);
// Writes `raw` clamped to what the bits can hold and to [min, max] of the signal; returns
// true when it had to clamp.
bool write_signal_raw(const CanSignal& signal, std::int64_t raw, std::span<std::uint8_t> data);
// Writes round((physical - offset) / factor) (half away from zero), clamped as above; returns
// true when the rounded value was out of range and was clamped. A NaN is written as the raw
// value nearest to physical 0 and counts as clamped; +-infinity clamp to max / min.
bool write_signal(const CanSignal& signal, double physical, std::span<std::uint8_t> data);

// Values as the frames carry them.
struct CanRateValues {
  double rate_x_dps = 0.0;
  double rate_y_dps = 0.0;
  std::uint8_t counter = 0;
  std::uint8_t status = 0;  // kCanStatus* bits
  friend bool operator==(const CanRateValues&, const CanRateValues&) = default;
};

struct CanRateZValues {
  double rate_z_dps = 0.0;
  double raw_rate_z_dps = 0.0;
  std::uint8_t counter = 0;
  std::uint8_t status = 0;  // kCanStatus* bits
  friend bool operator==(const CanRateZValues&, const CanRateZValues&) = default;
};

struct CanAuxValues {
  double temp_degC = 0.0;
  double raw_rate_x_dps = 0.0;
  double raw_rate_y_dps = 0.0;
  friend bool operator==(const CanAuxValues&, const CanAuxValues&) = default;
};

// The heartbeat frame carries `state`, the diagnostic frame the rest.
struct CanHeartbeatValues {
  std::uint8_t state = kCanNmtOperational;
  std::uint8_t device_status = 0;  // kCanStatus* bits
  std::uint32_t uptime_s = 0;
  std::uint16_t can_dropped = 0;  // modulo 65536: pass the count cast to uint16
  friend bool operator==(const CanHeartbeatValues&, const CanHeartbeatValues&) = default;
};

struct CanErrorValues {
  CanFaultCode fault_code = CanFaultCode::kNone;
  std::uint8_t error_register = 0;  // kCanErrorRegister* bits
  std::uint16_t fault_events = 0;   // modulo 65536
  std::uint32_t fault_detail = 0;   // saturates at 0xFFFFFF on encoding
  friend bool operator==(const CanErrorValues&, const CanErrorValues&) = default;
};

// Encoders. Precondition: layout.validate() is std::nullopt. The frame gets the layout's id,
// kind and dlc; bytes not covered by a signal are 0. No allocation, no lookup by name: they
// pack the layout's handles().
//
// Rates out of the signal's range (+-512 deg/s by default) are clamped and the
// kCanStatusSaturated bit is set in the status sent (the other bits are sent as given).
[[nodiscard]] CanFrameBytes encode_rate_frame(const CanLayout& layout, double corrected_x_dps,
                                              double corrected_y_dps, std::uint8_t counter,
                                              std::uint8_t status);
// The Z frame: both rates clamped as above (kCanStatusSaturated when either was).
[[nodiscard]] CanFrameBytes encode_rate_z_frame(const CanLayout& layout, double corrected_z_dps,
                                                double raw_z_dps, std::uint8_t counter,
                                                std::uint8_t status);
// A rate frame and, with_z, its z frame: what encode_rate_frame() and encode_rate_z_frame() give,
// bit for bit, in one call (the data path's pair, encoded by the same code one after the
// other). Writes frames[0] (and frames[1] with z); returns how many frames it wrote.
struct CanRateFramesValues {
  double rate_x_dps = 0.0;
  double rate_y_dps = 0.0;
  bool with_z = false;
  double rate_z_dps = 0.0;
  double raw_rate_z_dps = 0.0;
  std::uint8_t counter = 0;
  std::uint8_t status = 0;    // the rate frame's
  std::uint8_t z_status = 0;  // the z frame's
};
std::size_t encode_rate_frames(const CanLayout& layout, const CanRateFramesValues& values,
                               std::span<CanFrameBytes, 2> frames);
// Temperature and raw rates are clamped to their ranges (the aux frame has no status bits).
[[nodiscard]] CanFrameBytes encode_aux_frame(const CanLayout& layout, double temp_degC,
                                             double raw_x_dps, double raw_y_dps);
[[nodiscard]] CanFrameBytes encode_heartbeat_frame(const CanLayout& layout,
                                                   const CanHeartbeatValues& values);
[[nodiscard]] CanFrameBytes encode_diagnostic_frame(const CanLayout& layout,
                                                    const CanHeartbeatValues& values);
[[nodiscard]] CanFrameBytes encode_error_frame(const CanLayout& layout,
                                               const CanErrorValues& values);

// Decoders: std::nullopt when the frame's id or kind differs from the layout's frame or its dlc
// is shorter than the layout's.
[[nodiscard]] std::optional<CanRateValues> decode_rate_frame(const CanLayout& layout,
                                                             const CanFrameBytes& frame);
[[nodiscard]] std::optional<CanRateZValues> decode_rate_z_frame(const CanLayout& layout,
                                                                const CanFrameBytes& frame);
[[nodiscard]] std::optional<CanAuxValues> decode_aux_frame(const CanLayout& layout,
                                                           const CanFrameBytes& frame);
[[nodiscard]] std::optional<CanHeartbeatValues> decode_heartbeat_frame(const CanLayout& layout,
                                                                       const CanFrameBytes& frame);
// The diagnostic frame's values (state left at its default).
[[nodiscard]] std::optional<CanHeartbeatValues> decode_diagnostic_frame(const CanLayout& layout,
                                                                        const CanFrameBytes& frame);
[[nodiscard]] std::optional<CanErrorValues> decode_error_frame(const CanLayout& layout,
                                                               const CanFrameBytes& frame);

// A DBC file describing `layout`: VERSION, NS_, BS_, BU_: GYROGATE SERVO, one BO_ per frame
// (transmitter GYROGATE; extended ids written with bit 31 set) with its SG_ lines (receiver
// SERVO), CM_ comments for the file, the frames and the signals, the cycle time of periodic
// frames as the GenMsgCycleTime attribute, and VAL_ tables for the NMT state and fault codes.
// Lines end in "\n". Deterministic: the same layout gives the same text.
// Precondition: layout.validate() is std::nullopt.
[[nodiscard]] std::string generate_dbc(const CanLayout& layout);

}  // namespace gyrogate::protocol
