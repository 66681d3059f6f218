// What identifies the gateway to a field bus master: the CANopen objects 0x1008-0x100A and 0x1018
// and the Modbus device identification objects (function 0x2B / MEI 0x0E) say the same. The
// gateway takes it from the settings' [identity] table (config/identity.hpp); the defaults here
// are those of the settings: vendor id 0 and serial 0 mean "not set", and the vendor URL says
// that it must be set.
#pragma once

#include <cstdint>
#include <string>

namespace gyrogate::protocol {

struct DeviceIdentity {
  std::string vendor_name = "gyrogate project";
  std::string vendor_url = "not set: identity.vendor_url";
  std::string product_name = "gyrogate";
  std::string model_name = "gyrogate MEMS gyro gateway";
  std::string product_code = "GYROGATE";      // Modbus ProductCode
  std::uint32_t vendor_id = 0;                // CANopen 0x1018 sub 1; 0: not set
  std::uint32_t product_number = 0x47470001;  // CANopen 0x1018 sub 2 ("GG", 1)
  std::uint32_t major = 0, minor = 0, patch = 0;
  std::uint32_t serial = 0;    // CANopen 0x1018 sub 4; 0: not set
  std::uint32_t revision = 0;  // CANopen 0x1018 sub 3 when not 0 (else from the version)
  std::string hardware_version = "RS422 + SocketCAN host";

  // CANopen 0x1018 sub 3: `revision`, or major << 16 | minor when it is 0.
  [[nodiscard]] std::uint32_t revision_number() const {
    return revision != 0 ? revision : (major << 16) | (minor & 0xFFFF);
  }
  [[nodiscard]] std::string major_minor() const;  // "0.1" (Modbus MajorMinorRevision)
  [[nodiscard]] std::string version() const;      // "0.1.0" (CANopen 0x100A)
};

// The identity of this build (the project's version from CMake).
[[nodiscard]] DeviceIdentity gyrogate_identity();

}  // namespace gyrogate::protocol
