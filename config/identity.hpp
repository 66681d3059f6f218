// The unit's identity from the settings' [identity] table (config/settings.hpp): what the
// CANopen objects 0x1008, 0x1009, 0x100A, 0x1018, the EDS and the Modbus device identification
// say. The software version (0x100A, Modbus MajorMinorRevision) is always the build's. Pure.
#pragma once

#include <string>
#include <vector>

#include "config/settings.hpp"
#include "protocol/device_identity.hpp"

namespace gyrogate::config {

// protocol::gyrogate_identity() (the build's version) with the settings' names and numbers.
[[nodiscard]] protocol::DeviceIdentity device_identity(const IdentitySettings& identity);

// One line per identity setting still at its "not set" default that a deployment must set:
// identity.vendor_id 0, identity.serial_number 0, identity.vendor_url the placeholder. Empty
// when all are set. The gateway logs each as a warning at start.
[[nodiscard]] std::vector<std::string> identity_warnings(const IdentitySettings& identity);

}  // namespace gyrogate::config
