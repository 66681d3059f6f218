#include "protocol/canopen_object_dictionary.hpp"

#include "protocol/canopen_pdo_mapping.hpp"

#include <algorithm>
#include <cstdio>
#include <string>
#include <tuple>
#include <utility>

namespace gyrogate::protocol {

std::size_t od_type_size(OdType type) {
  switch (type) {
    case OdType::kBoolean:
    case OdType::kInteger8:
    case OdType::kUnsigned8:
      return 1;
    case OdType::kInteger16:
    case OdType::kUnsigned16:
      return 2;
    case OdType::kInteger24:
    case OdType::kUnsigned24:
      return 3;
    case OdType::kInteger32:
    case OdType::kUnsigned32:
      return 4;
    case OdType::kVisibleString:
      return 0;
  }
  return 0;
}

std::string_view od_access_name(OdAccess access) {
  switch (access) {
    case OdAccess::kConst:
      return "const";
    case OdAccess::kReadOnly:
      return "ro";
    case OdAccess::kReadWrite:
      return "rw";
  }
  return "ro";
}

ObjectDictionary::ObjectDictionary(std::vector<OdEntry> entries, std::vector<OdRecord> records)
    : entries_(std::move(entries)), records_(std::move(records)) {}

const OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t subindex) const {
  const auto it =
      std::lower_bound(entries_.begin(), entries_.end(), std::pair{index, subindex},
                       [](const OdEntry& e, const std::pair<std::uint16_t, std::uint8_t>& k) {
                         return std::pair{e.index, e.subindex} < k;
                       });
  if (it == entries_.end() || it->index != index || it->subindex != subindex) return nullptr;
  return &*it;
}

bool ObjectDictionary::has_index(std::uint16_t index) const {
  return std::any_of(entries_.begin(), entries_.end(),
                     [index](const OdEntry& e) { return e.index == index; });
}

const OdRecord* ObjectDictionary::record(std::uint16_t index) const {
  for (const OdRecord& r : records_) {
    if (r.index == index) return &r;
  }
  return nullptr;
}

bool ObjectDictionary::set_value(std::uint16_t index, std::uint8_t subindex, std::uint32_t value) {
  auto* e = const_cast<OdEntry*>(find(index, subindex));
  if (e == nullptr) return false;
  e->value = value;
  return true;
}

namespace {

OdEntry u8(std::uint16_t index, std::uint8_t sub, std::string name, OdAccess access,
           std::uint32_t value) {
  OdEntry e;
  e.index = index;
  e.subindex = sub;
  e.name = std::move(name);
  e.type = OdType::kUnsigned8;
  e.access = access;
  e.value = value;
  e.max = 0xFF;
  return e;
}

OdEntry u16(std::uint16_t index, std::uint8_t sub, std::string name, OdAccess access,
            std::uint32_t value) {
  OdEntry e = u8(index, sub, std::move(name), access, value);
  e.type = OdType::kUnsigned16;
  e.max = 0xFFFF;
  return e;
}

OdEntry u32(std::uint16_t index, std::uint8_t sub, std::string name, OdAccess access,
            std::uint32_t value) {
  OdEntry e = u8(index, sub, std::move(name), access, value);
  e.type = OdType::kUnsigned32;
  e.max = 0xFFFFFFFF;
  return e;
}

OdEntry text(std::uint16_t index, std::string name, std::string value) {
  OdEntry e;
  e.index = index;
  e.name = std::move(name);
  e.type = OdType::kVisibleString;
  e.access = OdAccess::kConst;
  e.text = std::move(value);
  return e;
}

// The transmission types a rate TPDO accepts: 1..240 (synchronous, every n-th SYNC), 0xFE, 0xFF.
std::vector<std::uint32_t> rate_transmission_types() {
  std::vector<std::uint32_t> t;
  for (std::uint32_t n = kTransmissionSync; n <= kTransmissionSyncMax; ++n) t.push_back(n);
  t.push_back(kTransmissionEventVendor);
  t.push_back(kTransmissionEventProfile);
  return t;
}

// TPDO communication parameter record `index`: sub 0, COB-ID, transmission type, inhibit time,
// event timer. `rate`: TPDO1 / TPDO3 (transmission type and inhibit time writable).
struct TpdoTiming {
  bool rate = false;
  std::uint16_t inhibit_100us = 0;
  std::uint16_t event_timer_ms = 0;
  bool event_timer_writable = false;
};

void add_tpdo(std::vector<OdEntry>& out, std::uint16_t index, std::uint32_t base,
              std::optional<std::uint32_t> id, const GatewayObjectParams& p,
              std::uint8_t transmission, const TpdoTiming& timing) {
  const bool transmission_writable = timing.rate;
  out.push_back(u8(index, 0, "Highest sub-index supported", OdAccess::kConst, kOdTpdoEventTimer));
  std::uint32_t cob = id.value_or(base + p.node_id);
  const bool relative = !p.extended_ids && cob == base + p.node_id;
  if (p.extended_ids) cob |= kCobIdExtended;
  if (!id) cob |= kCobIdNotValid;
  OdEntry c = u32(index, 1, "COB-ID used by TPDO", OdAccess::kReadOnly, cob);
  c.node_relative = relative;
  out.push_back(std::move(c));
  OdEntry t = u8(index, 2, "Transmission type",
                 transmission_writable ? OdAccess::kReadWrite : OdAccess::kReadOnly, transmission);
  if (transmission_writable) t.allowed = rate_transmission_types();
  out.push_back(std::move(t));
  out.push_back(u16(index, kOdTpdoInhibitTime, "Inhibit time",
                    timing.rate ? OdAccess::kReadWrite : OdAccess::kReadOnly,
                    timing.inhibit_100us));
  out.push_back(u16(index, kOdTpdoEventTimer, "Event timer",
                    timing.event_timer_writable ? OdAccess::kReadWrite : OdAccess::kReadOnly,
                    timing.event_timer_ms));
}

}  // namespace

ObjectDictionary make_gateway_object_dictionary(const GatewayObjectParams& p) {
  std::vector<OdEntry> e;
  e.push_back(u32(kOdDeviceType, 0, "Device type", OdAccess::kReadOnly, 0));
  e.push_back(u8(kOdErrorRegister, 0, "Error register", OdAccess::kReadOnly, 0));
  OdEntry errors = u8(kOdErrorHistory, 0, "Number of errors", OdAccess::kReadWrite, 0);
  errors.allowed = {0};  // writing 0 clears the list; nothing else may be written
  e.push_back(std::move(errors));
  for (std::uint8_t n = 1; n <= kOdErrorHistoryLength; ++n) {
    e.push_back(u32(kOdErrorHistory, n, "Standard error field " + std::to_string(n),
                    OdAccess::kReadOnly, 0));
  }
  e.push_back(u32(kOdSyncCobId, 0, "COB-ID SYNC", OdAccess::kReadWrite, p.sync_id));
  e.push_back(text(kOdDeviceName, "Manufacturer device name", p.identity.product_name));
  e.push_back(
      text(kOdHardwareVersion, "Manufacturer hardware version", p.identity.hardware_version));
  e.push_back(text(kOdSoftwareVersion, "Manufacturer software version", p.identity.version()));
  for (const auto& [index, name, signature] :
       {std::tuple{kOdStoreParameters, "Save all parameters", kOdStoreSignature},
        std::tuple{kOdRestoreDefaults, "Restore all default parameters", kOdRestoreSignature}}) {
    e.push_back(u8(index, 0, "Highest sub-index supported", OdAccess::kConst, kOdStoreAll));
    OdEntry all = u32(index, kOdStoreAll, name, OdAccess::kReadWrite, kOdStoreOnCommand);
    (void)signature;  // checked by check_store_signature (its own abort code)
    e.push_back(std::move(all));
  }
  {
    std::uint32_t emcy = p.emcy_id;
    OdEntry c = u32(kOdEmcyCobId, 0, "COB-ID EMCY", OdAccess::kReadWrite, 0);
    c.node_relative = !p.extended_ids && emcy == 0x080U + p.node_id;
    if (p.extended_ids) emcy |= kCobIdExtended;
    c.value = emcy;
    e.push_back(std::move(c));
  }
  e.push_back(
      u16(kOdHeartbeatTime, 0, "Producer heartbeat time", OdAccess::kReadWrite, p.heartbeat_ms));
  e.push_back(u8(kOdIdentity, 0, "Highest sub-index supported", OdAccess::kConst, 4));
  e.push_back(u32(kOdIdentity, 1, "Vendor-ID", OdAccess::kReadOnly, p.identity.vendor_id));
  e.push_back(u32(kOdIdentity, 2, "Product code", OdAccess::kReadOnly, p.identity.product_number));
  e.push_back(
      u32(kOdIdentity, 3, "Revision number", OdAccess::kReadOnly, p.identity.revision_number()));
  e.push_back(u32(kOdIdentity, 4, "Serial number", OdAccess::kReadOnly, p.identity.serial));
  const TpdoTiming rate{true, p.rate_inhibit_time_100us, 0, false};
  add_tpdo(e, kOdTpdo1Comm, 0x180, p.rate_id, p, p.rate_transmission, rate);
  add_tpdo(e, kOdTpdo2Comm, 0x280, p.aux_id, p, kTransmissionEventVendor,
           {false, 0, static_cast<std::uint16_t>(p.aux_id ? p.aux_period_ms : 0), true});
  add_tpdo(e, kOdTpdo3Comm, 0x380, p.rate_z_id, p, p.rate_transmission, rate);
  add_tpdo(e, kOdTpdo4Comm, 0x480, p.diagnostic_id, p, kTransmissionEventVendor,
           {false, 0, p.heartbeat_ms, false});
  std::vector<OdRecord> records = {
      {kOdErrorHistory, "Pre-defined error field", true},
      {kOdStoreParameters, "Store parameters"},
      {kOdRestoreDefaults, "Restore default parameters"},
      {kOdIdentity, "Identity object"},
      {kOdTpdo1Comm, "TPDO1 communication parameter (gyro_rate)"},
      {kOdTpdo2Comm, "TPDO2 communication parameter (gyro_aux)"},
      {kOdTpdo3Comm, "TPDO3 communication parameter (gyro_rate_z)"},
      {kOdTpdo4Comm, "TPDO4 communication parameter (gyro_diagnostic)"},
  };
  const CanLayout& can = p.can_layout;
  add_pdo_mapping(e, records, 1, can.rate);
  add_pdo_mapping(e, records, 2, can.aux);
  add_pdo_mapping(e, records, 3, can.rate_z);
  add_pdo_mapping(e, records, 4, can.diagnostic);
  e.push_back(u8(kOdBiasCapture, 0, "Highest sub-index supported", OdAccess::kConst, 3));
  OdEntry cmd =
      u8(kOdBiasCapture, kOdBiasCaptureCommand, "Bias capture command", OdAccess::kReadWrite, 0);
  cmd.allowed = {1, 2};
  e.push_back(std::move(cmd));
  OdEntry dur = u16(kOdBiasCapture, kOdBiasCaptureDuration, "Bias capture duration s",
                    OdAccess::kReadWrite, p.bias_capture_duration_s);
  dur.min = kOdBiasCaptureMinDuration_s;
  dur.max = kOdBiasCaptureMaxDuration_s;
  e.push_back(std::move(dur));
  e.push_back(
      u8(kOdBiasCapture, kOdBiasCaptureResult, "Bias capture result", OdAccess::kReadOnly, 0));
  records.push_back({kOdBiasCapture, "Bias capture"});
  // Sorted by (index, sub-index), as the dictionary requires (the mappings sit between).
  std::sort(e.begin(), e.end(), [](const OdEntry& a, const OdEntry& b) {
    return std::pair{a.index, a.subindex} < std::pair{b.index, b.subindex};
  });
  return ObjectDictionary(std::move(e), std::move(records));
}

namespace {

std::string hex(std::uint32_t v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
  return buf;
}

std::string section_name(std::uint16_t index) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04X", index);
  return buf;
}

std::string default_value(const OdEntry& e, std::uint8_t node_id) {
  if (e.type == OdType::kVisibleString) return e.text;
  if (e.node_relative) return "$NODEID+" + hex((e.value & ~kCobIdExtended) - node_id, 3);
  return hex(e.value, static_cast<int>(od_type_size(e.type) * 2));
}

void variable(std::string& out, const OdEntry& e, std::uint8_t node_id) {
  out += "ParameterName=" + e.name + "\n";
  out += "ObjectType=0x7\n";
  out += "DataType=" + hex(static_cast<std::uint16_t>(e.type), 4) + "\n";
  out += "AccessType=" + std::string(od_access_name(e.access)) + "\n";
  out += "DefaultValue=" + default_value(e, node_id) + "\n";
  if (e.access == OdAccess::kReadWrite && e.allowed.empty() && e.type != OdType::kVisibleString &&
      (e.min != 0 ||
       e.max !=
           (od_type_size(e.type) == 4 ? 0xFFFFFFFFU : (1U << (8 * od_type_size(e.type))) - 1))) {
    out += "LowLimit=" + hex(e.min, static_cast<int>(od_type_size(e.type) * 2)) + "\n";
    out += "HighLimit=" + hex(e.max, static_cast<int>(od_type_size(e.type) * 2)) + "\n";
  }
  out += std::string("PDOMapping=") + (e.pdo_mappable ? "1" : "0") + "\n";
}

void object_list(std::string& out, const std::string& name,
                 const std::vector<std::uint16_t>& indices) {
  out += "[" + name + "]\n";
  out += "SupportedObjects=" + std::to_string(indices.size()) + "\n";
  for (std::size_t i = 0; i < indices.size(); ++i) {
    out += std::to_string(i + 1) + "=" + hex(indices[i], 4) + "\n";
  }
  out += "\n";
}

}  // namespace

std::string generate_eds(const ObjectDictionary& od, const DeviceIdentity& identity) {
  // The node id the dictionary was made for: TPDO1's COB-ID minus 0x180 when node relative.
  std::uint8_t node_id = 1;
  if (const OdEntry* c = od.find(kOdTpdo1Comm, 1); c != nullptr && c->node_relative) {
    node_id = static_cast<std::uint8_t>(c->value - 0x180);
  }
  std::vector<std::uint16_t> indices;
  for (const OdEntry& e : od.entries()) {
    if (indices.empty() || indices.back() != e.index) indices.push_back(e.index);
  }
  std::vector<std::uint16_t> mandatory, optional, manufacturer;
  for (const std::uint16_t i : indices) {
    if (i == kOdDeviceType || i == kOdErrorRegister || i == kOdIdentity) {
      mandatory.push_back(i);
    } else if (i >= 0x2000 && i < 0x6000) {
      manufacturer.push_back(i);
    } else {
      optional.push_back(i);
    }
  }
  std::string out;
  out += "; The gateway's CANopen object dictionary (CiA 306 EDS). Generated by\n";
  out +=
      "; gyrogate --print-eds from protocol/canopen_object_dictionary.cpp; do not edit by hand.\n";
  out += "[FileInfo]\n";
  out += "FileName=gyrogate.eds\nFileVersion=1\nFileRevision=0\nEDSVersion=4.0\n";
  out += "Description=" + identity.model_name + "\n";
  out += "CreatedBy=gyrogate --print-eds\n\n";
  out += "[DeviceInfo]\n";
  out += "VendorName=" + identity.vendor_name + "\n";
  out += "VendorNumber=" + hex(identity.vendor_id, 8) + "\n";
  out += "ProductName=" + identity.product_name + "\n";
  out += "ProductNumber=" + hex(identity.product_number, 8) + "\n";
  out += "RevisionNumber=" + hex(identity.revision_number(), 8) + "\n";
  out += "OrderCode=" + identity.product_code + "\n";
  for (const char* rate : {"10", "20", "50", "125", "250", "500", "800", "1000"}) {
    out += std::string("BaudRate_") + rate + "=1\n";
  }
  out += "SimpleBootUpMaster=0\nSimpleBootUpSlave=1\nGranularity=0\n";
  out += "DynamicChannelsSupported=0\nGroupMessaging=0\nNrOfRXPDO=0\nNrOfTXPDO=4\n";
  out += "LSS_Supported=0\n\n";
  out += "[DummyUsage]\n";
  for (std::uint32_t i = 1; i <= 7; ++i) {
    // A dummy entry (index = the data type) used by a TPDO mapping.
    const bool used = std::any_of(od.entries().begin(), od.entries().end(), [i](const OdEntry& m) {
      return m.index >= kOdTpdo1Mapping && m.index < kOdTpdo1Mapping + 4 && m.subindex > 0 &&
             (m.value >> 16) == i;
    });
    out += "Dummy000" + std::to_string(i) + "=" + (used ? "1" : "0") + "\n";
  }
  out += "\n";
  object_list(out, "MandatoryObjects", mandatory);
  object_list(out, "OptionalObjects", optional);
  object_list(out, "ManufacturerObjects", manufacturer);
  for (const std::uint16_t i : indices) {
    const OdRecord* rec = od.record(i);
    if (rec == nullptr) {
      out += "[" + section_name(i) + "]\n";
      variable(out, *od.find(i, 0), node_id);
      out += "\n";
      continue;
    }
    int subs = 0;
    for (const OdEntry& e : od.entries()) subs += e.index == i ? 1 : 0;
    out += "[" + section_name(i) + "]\n";
    out += "ParameterName=" + rec->name + "\n";
    out += rec->array ? "ObjectType=0x8\n" : "ObjectType=0x9\n";
    out += "SubNumber=" + hex(static_cast<std::uint32_t>(subs), 1) + "\n\n";
    for (const OdEntry& e : od.entries()) {
      if (e.index != i) continue;
      out += "[" + section_name(i) + "sub" + hex(e.subindex, 1).substr(2) + "]\n";
      variable(out, e, node_id);
      out += "\n";
    }
  }
  return out;
}

std::uint32_t check_store_signature(std::uint16_t index, std::uint8_t subindex,
                                    std::uint32_t value) {
  if (subindex != kOdStoreAll) return 0;
  if (index == kOdStoreParameters && value != kOdStoreSignature) return kOdAbortStore;
  if (index == kOdRestoreDefaults && value != kOdRestoreSignature) return kOdAbortStore;
  return 0;
}

}  // namespace gyrogate::protocol
