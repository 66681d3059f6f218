// The gateway's CANopen object dictionary as one table: every object the SDO server serves and
// the EDS file describes (generate_eds(), config/gyrogate.eds). Facts: shared/notes/field-facts.md
// ("CiA 301 node services"); data type codes and object codes as in CiA 301 / CiA 306.
//
// Objects (make_gateway_object_dictionary()):
//   0x1000      device type            UNSIGNED32 ro  0: no device profile
//   0x1001      error register         UNSIGNED8  ro  kCanErrorRegister* bits of the faults
//   0x1003      pre-defined error field (ARRAY): sub 0 UNSIGNED8 rw, the number of EMCY codes
//               recorded (0..kOdErrorHistoryLength; only 0 may be written: it clears the list),
//               subs 1..kOdErrorHistoryLength UNSIGNED32 ro, the latest EMCY error codes
//               (low 16 bits; the newest at sub 1; 0 beyond the number recorded)
//   0x1005      COB-ID SYNC            UNSIGNED32 rw  the SYNC id listened to (11-bit; bit 30
//                                                     clear: the gateway consumes SYNC); the
//                                                     gateway refuses bits 29-31 and ids its
//                                                     settings refuse (kSdoAbortRange)
//   0x1008      device name            VISIBLE_STRING const
//   0x1009      hardware version       VISIBLE_STRING const
//   0x100A      software version       VISIBLE_STRING const
//   0x1010 1    store parameters       UNSIGNED32 rw  reads 1 (stores on command); a write of
//                                                     kOdStoreSignature ("save") stores
//   0x1011 1    restore defaults       UNSIGNED32 rw  reads 1; a write of kOdRestoreSignature
//                                                     ("load") restores (see gateway.hpp)
//               Another value written to either: abort kSdoAbortStore (0x08000020).
//   0x1014      COB-ID EMCY            UNSIGNED32 rw  the EMCY (error frame) id; bit 29: 29-bit
//                                                     (as can.extended_ids); bit 31 (not valid,
//                                                     EMCY off) is never set and refused, as
//                                                     are ids the settings refuse
//   0x1017      producer heartbeat ms  UNSIGNED16 rw  0 = off
//   0x1018 1-4  identity               UNSIGNED32 ro  vendor id, product code, revision, serial
//   0x1800-0x1803 TPDO1-4 communication parameters (rate, aux, rate z, diagnostic), sub 0 = 5:
//     sub 1 COB-ID   UNSIGNED32 ro  bit 31 set: the PDO is not sent (aux period 0, no z axis),
//                                   bit 29 set: a 29-bit id
//     sub 2 transmission type UNSIGNED8: TPDO1 and TPDO3 rw, one of 1..240 (every n-th SYNC:
//                                   can.mode "sync", can.sync_every n) or 0xFE / 0xFF (event
//                                   driven: the other modes); TPDO2 and TPDO4 ro 0xFE (sent by
//                                   the gateway's timer)
//     sub 3 inhibit time UNSIGNED16 (100 us): TPDO1 and TPDO3 rw (can.inhibit_time_100us: the
//                                   least time between two rate frames), TPDO2 and TPDO4 ro 0
//     sub 5 event timer UNSIGNED16 (ms): TPDO2 rw (can.aux_period_ms; 0 = not sent), TPDO4 ro
//                                   (the heartbeat period: it goes with the heartbeat), TPDO1
//                                   and TPDO3 ro 0 (sent per sample or SYNC, no timer)
//   0x1A00-0x1A03 TPDO1-4 mapping parameters, and 0x2000-0x2003 the values they map (the
//               frames' signals, read-only; SDO reads give the latest frame's): see
//               protocol/canopen_pdo_mapping.hpp
//   0x2100 1-3  bias capture (manufacturer): sub 1 command UNSIGNED8 rw (write 1: capture,
//               2: capture and save; reads 0), sub 2 duration s UNSIGNED16 rw [1, 60], sub 3
//               last result UNSIGNED8 ro (gateway/bias_capture result codes)
// Sub-index 0 of each record is const: its highest sub-index.
//
// Plain data, pure functions; callable from any thread as plain values are.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/can_layout.hpp"
#include "protocol/device_identity.hpp"

namespace gyrogate::protocol {

// CiA 301 data type indices (the EDS DataType).
enum class OdType : std::uint16_t {
  kBoolean = 0x0001,  // dummy mapping entries only
  kInteger8 = 0x0002,
  kInteger16 = 0x0003,
  kInteger32 = 0x0004,
  kUnsigned8 = 0x0005,
  kUnsigned16 = 0x0006,
  kUnsigned32 = 0x0007,
  kVisibleString = 0x0009,
  kInteger24 = 0x0010,
  kUnsigned24 = 0x0016,
};
enum class OdAccess : std::uint8_t { kConst, kReadOnly, kReadWrite };

// Bytes of a numeric type (1, 2, 3, 4); 0 for a string.
[[nodiscard]] std::size_t od_type_size(OdType type);
[[nodiscard]] std::string_view od_access_name(OdAccess access);  // const | ro | rw

// One sub-index (or a plain variable, sub-index 0).
struct OdEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::string name;  // the EDS ParameterName
  OdType type = OdType::kUnsigned32;
  OdAccess access = OdAccess::kReadOnly;
  std::uint32_t value = 0;  // numeric types
  std::string text;         // kVisibleString
  // Writes (kReadWrite) must lie in [min, max] and, when `allowed` is not empty, be one of it.
  std::uint32_t min = 0;
  std::uint32_t max = 0xFFFFFFFF;
  std::vector<std::uint32_t> allowed;
  // The EDS writes the default as $NODEID+(value - node id) (COB-IDs of the node).
  bool node_relative = false;
  bool pdo_mappable = false;  // the EDS's PDOMapping=1 (protocol/canopen_pdo_mapping.hpp)
  friend bool operator==(const OdEntry&, const OdEntry&) = default;
};

// An index with sub-indices (a RECORD in the EDS), by name.
struct OdRecord {
  std::uint16_t index = 0;
  std::string name;
  bool array = false;  // an ARRAY (sub-indices of one type, ObjectType 0x8), else a RECORD
  friend bool operator==(const OdRecord&, const OdRecord&) = default;
};

class ObjectDictionary {
 public:
  ObjectDictionary() = default;
  // `entries` sorted by (index, subindex), no duplicates; `records` name each index that has
  // more than sub-index 0.
  ObjectDictionary(std::vector<OdEntry> entries, std::vector<OdRecord> records);

  [[nodiscard]] const OdEntry* find(std::uint16_t index, std::uint8_t subindex) const;
  [[nodiscard]] bool has_index(std::uint16_t index) const;
  [[nodiscard]] const std::vector<OdEntry>& entries() const { return entries_; }
  [[nodiscard]] const std::vector<OdRecord>& records() const { return records_; }
  // The record's name, or nullptr for a plain variable.
  [[nodiscard]] const OdRecord* record(std::uint16_t index) const;

  // The device's own updates (not range-checked: the device knows its values). False when the
  // entry does not exist.
  bool set_value(std::uint16_t index, std::uint8_t subindex, std::uint32_t value);

  friend bool operator==(const ObjectDictionary&, const ObjectDictionary&) = default;

 private:
  std::vector<OdEntry> entries_;
  std::vector<OdRecord> records_;
};

// Object indices the gateway reads and writes.
inline constexpr std::uint16_t kOdDeviceType = 0x1000;
inline constexpr std::uint16_t kOdErrorRegister = 0x1001;
inline constexpr std::uint16_t kOdErrorHistory = 0x1003;
inline constexpr std::uint8_t kOdErrorHistoryLength = 8;
inline constexpr std::uint16_t kOdSyncCobId = 0x1005;
inline constexpr std::uint16_t kOdDeviceName = 0x1008;
inline constexpr std::uint16_t kOdHardwareVersion = 0x1009;
inline constexpr std::uint16_t kOdSoftwareVersion = 0x100A;
inline constexpr std::uint16_t kOdStoreParameters = 0x1010;
inline constexpr std::uint16_t kOdRestoreDefaults = 0x1011;
inline constexpr std::uint8_t kOdStoreAll = 1;                    // sub 1: all parameters
inline constexpr std::uint32_t kOdStoreSignature = 0x65766173;    // "save", little-endian
inline constexpr std::uint32_t kOdRestoreSignature = 0x64616F6C;  // "load", little-endian
inline constexpr std::uint32_t kOdStoreOnCommand = 1;             // what 0x1010 / 0x1011 sub 1 read
inline constexpr std::uint16_t kOdEmcyCobId = 0x1014;
inline constexpr std::uint16_t kOdHeartbeatTime = 0x1017;
inline constexpr std::uint16_t kOdIdentity = 0x1018;
inline constexpr std::uint16_t kOdTpdo1Comm = 0x1800;  // rate
inline constexpr std::uint16_t kOdTpdo2Comm = 0x1801;  // aux
inline constexpr std::uint16_t kOdTpdo3Comm = 0x1802;  // rate z
inline constexpr std::uint16_t kOdTpdo4Comm = 0x1803;  // diagnostic
inline constexpr std::uint16_t kOdBiasCapture = 0x2100;
inline constexpr std::uint8_t kOdBiasCaptureCommand = 1;
inline constexpr std::uint8_t kOdBiasCaptureDuration = 2;
inline constexpr std::uint8_t kOdBiasCaptureResult = 3;
inline constexpr std::uint32_t kOdBiasCaptureMinDuration_s = 1;
inline constexpr std::uint32_t kOdBiasCaptureMaxDuration_s = 60;
inline constexpr std::uint32_t kCobIdNotValid = 1U << 31;
inline constexpr std::uint32_t kCobIdExtended = 1U << 29;
inline constexpr std::uint8_t kOdTpdoCobId = 1;
inline constexpr std::uint8_t kOdTpdoTransmissionType = 2;
inline constexpr std::uint8_t kOdTpdoInhibitTime = 3;  // 100 us
inline constexpr std::uint8_t kOdTpdoEventTimer = 5;   // ms
inline constexpr std::uint8_t kTransmissionSync = 1;   // every SYNC (n: every n-th, up to 240)
inline constexpr std::uint8_t kTransmissionSyncMax = 240;
inline constexpr std::uint8_t kTransmissionEventVendor = 0xFE;  // event driven, manufacturer
inline constexpr std::uint8_t kTransmissionEventProfile = 0xFF;

struct GatewayObjectParams {
  std::uint8_t node_id = 1;
  DeviceIdentity identity = gyrogate_identity();
  std::uint16_t heartbeat_ms = 1000;
  bool extended_ids = false;
  std::uint32_t rate_id = 0x181;
  std::optional<std::uint32_t> aux_id = 0x281;     // nullopt: not sent
  std::optional<std::uint32_t> rate_z_id = 0x381;  // nullopt: no z axis (or z frame off)
  std::optional<std::uint32_t> diagnostic_id = 0x481;
  // 1..240: can.mode sync, every n-th SYNC (can.sync_every); 0xFF: the other modes.
  std::uint8_t rate_transmission = kTransmissionEventProfile;
  std::uint16_t rate_inhibit_time_100us = 0;  // can.inhibit_time_100us
  std::uint16_t aux_period_ms = 100;          // TPDO2's event timer (0: aux_id is nullopt)
  std::uint32_t sync_id = 0x080;              // 0x1005
  std::uint32_t emcy_id = 0x081;              // 0x1014 (the error frame's id)
  std::uint16_t bias_capture_duration_s = 5;
  CanLayout can_layout = default_can_layout();  // what the TPDO mappings describe
};

// The table above. An id equal to its CANopen default (0x180 / 0x280 / 0x380 / 0x480 /
// 0x080 + node id) is marked node_relative. The error history (0x1003) is empty.
[[nodiscard]] ObjectDictionary make_gateway_object_dictionary(const GatewayObjectParams& params);

// A CiA 306 EDS file of the dictionary: [FileInfo], [DeviceInfo] (names and numbers of the
// identity, the
// standard bit rates, simple boot-up slave), [MandatoryObjects], [OptionalObjects],
// [ManufacturerObjects], then one section per object ([1018] a RECORD with [1018sub0]...).
// Lines end in "\n"; deterministic (no date).
[[nodiscard]] std::string generate_eds(const ObjectDictionary& od, const DeviceIdentity& identity);

// The abort code for a write to 0x1010 / 0x1011 sub 1 with the wrong signature (CiA 301:
// kSdoAbortStore, "data cannot be transferred or stored"), 0 for any other write or the right
// signature.
inline constexpr std::uint32_t kOdAbortStore = 0x08000020;
[[nodiscard]] std::uint32_t check_store_signature(std::uint16_t index, std::uint8_t subindex,
                                                  std::uint32_t value);

}  // namespace gyrogate::protocol
