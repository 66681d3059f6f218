#include "config/identity.hpp"

namespace gyrogate::config {

protocol::DeviceIdentity device_identity(const IdentitySettings& s) {
  protocol::DeviceIdentity id = protocol::gyrogate_identity();
  id.vendor_name = s.vendor_name;
  id.vendor_url = s.vendor_url;
  id.vendor_id = s.vendor_id;
  id.product_name = s.product_name;
  id.model_name = s.model_name;
  id.product_code = s.product_code;
  id.product_number = s.product_number;
  id.revision = s.revision_number;
  id.serial = s.serial_number;
  id.hardware_version = s.hardware_version;
  return id;
}

std::vector<std::string> identity_warnings(const IdentitySettings& s) {
  std::vector<std::string> out;
  if (s.vendor_id == 0) {
    out.emplace_back(
        "identity.vendor_id is 0 (not set): CANopen 0x1018 sub 1 should be your CiA vendor id");
  }
  if (s.serial_number == 0) {
    out.emplace_back(
        "identity.serial_number is 0 (not set): CANopen 0x1018 sub 4 should differ on every unit");
  }
  if (s.vendor_url == kIdentityNotSetUrl) {
    out.emplace_back("identity.vendor_url is not set: the Modbus VendorUrl says '" + s.vendor_url +
                     "'");
  }
  return out;
}

}  // namespace gyrogate::config
