#include "config/canopen_objects.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

#include "config/identity.hpp"

namespace gyrogate::config {

protocol::GatewayObjectParams canopen_object_params(const Settings& settings) {
  const CanSettings& can = settings.can;
  protocol::GatewayObjectParams p;
  p.node_id = can.node_id;
  p.identity = device_identity(settings.identity);
  p.sync_id = can.sync_id;
  p.emcy_id = can.error_id;
  p.aux_period_ms = static_cast<std::uint16_t>(std::min<std::uint32_t>(can.aux_period_ms, 0xFFFF));
  p.rate_inhibit_time_100us = static_cast<std::uint16_t>(can.inhibit_time_100us);
  p.heartbeat_ms =
      static_cast<std::uint16_t>(std::min<std::uint32_t>(can.heartbeat_period_ms, 0xFFFF));
  p.extended_ids = can.extended_ids;
  p.rate_id = can.rate_id;
  p.aux_id = can.aux_id;
  // TPDO3 (gyro_rate_z) exists when the gyro's frame has z and the z frame is on.
  if (can.z_frame &&
      resolved_frame_layout(settings.frame).field_for(protocol::FrameFieldRole::kRateZ) !=
          nullptr) {
    p.rate_z_id = can.rate_z_id;
  }
  if (can.aux_period_ms == 0) p.aux_id.reset();
  p.diagnostic_id = can.diagnostic_id;
  if (can.heartbeat_period_ms == 0) p.diagnostic_id.reset();
  p.rate_transmission = can.mode == CanTxMode::kSync ? static_cast<std::uint8_t>(can.sync_every)
                                                     : protocol::kTransmissionEventProfile;
  p.bias_capture_duration_s = static_cast<std::uint16_t>(settings.model.bias_capture_s);
  p.can_layout = can_layout(settings.can);
  return p;
}

void set_node_id(Settings& settings, std::uint8_t node_id) {
  CanSettings& c = settings.can;
  if (!c.extended_ids) {
    const protocol::CanLayoutIds before = protocol::canopen_ids(c.node_id);
    const protocol::CanLayoutIds after = protocol::canopen_ids(node_id);
    const auto follow = [](std::uint32_t& id, std::uint32_t old_default,
                           std::uint32_t new_default) {
      if (id == old_default) id = new_default;
    };
    follow(c.rate_id, before.rate, after.rate);
    follow(c.rate_z_id, before.rate_z, after.rate_z);
    follow(c.aux_id, before.aux, after.aux);
    follow(c.heartbeat_id, before.heartbeat, after.heartbeat);
    follow(c.error_id, before.error, after.error);
    follow(c.diagnostic_id, before.diagnostic, after.diagnostic);
  }
  c.node_id = node_id;
}

Expected<Settings> settings_with_cob_id(const Settings& settings, std::uint16_t index,
                                        std::uint32_t value) {
  Settings next = settings;
  char text[16];
  std::snprintf(text, sizeof text, "0x%08X", value);
  if (index == protocol::kOdSyncCobId) {
    if ((value & 0xE0000000U) != 0) {
      return Error{"can.sync_id", std::string(text) +
                                      ": only an 11-bit SYNC id that the gateway consumes (bits "
                                      "29-31 clear)"};
    }
    next.can.sync_id = value;
  } else if (index == protocol::kOdEmcyCobId) {
    if ((value & (protocol::kCobIdNotValid | 0x40000000U)) != 0) {
      return Error{"can.error_id",
                   std::string(text) + ": bits 30-31 must be clear (the EMCY is always sent)"};
    }
    const bool extended = (value & protocol::kCobIdExtended) != 0;
    if (extended != settings.can.extended_ids) {
      return Error{"can.error_id", std::string(text) + ": bit 29 must be " +
                                       (settings.can.extended_ids ? "set" : "clear") +
                                       " (can.extended_ids)"};
    }
    next.can.error_id = value & ~protocol::kCobIdExtended;
  } else {
    return Error{"canopen", "object 0x" + std::to_string(index) + " is not a COB-ID object"};
  }
  if (Status s = validate_settings(next); !s) return s.error();
  return next;
}

}  // namespace gyrogate::config
