// The CANopen object dictionary's parameters from the settings: node id, identity ([identity]),
// the TPDO COB-IDs, transmission type, inhibit time and event timers, the SYNC and EMCY ids, the
// heartbeat time (protocol/canopen_object_dictionary.hpp). The gateway's
// SDO server and `gyrogate --print-eds` both start from it, so the EDS describes what the
// daemon serves. Pure.
#pragma once

#include "config/settings.hpp"
#include "protocol/canopen_object_dictionary.hpp"

namespace gyrogate::config {

// Precondition: validate_settings(settings) is Done.
[[nodiscard]] protocol::GatewayObjectParams canopen_object_params(const Settings& settings);

// Sets can.node_id; each of the six CAN output ids (rate, rate z, aux, heartbeat, error,
// diagnostic) that is the CANopen default of the previous node id (for example the rate id
// 0x181 of node 1) becomes the new node's default (0x185 for node 5), the others keep their
// values; with extended_ids no id moves. The caller validates the result.
void set_node_id(Settings& settings, std::uint8_t node_id);

// `settings` with the COB-ID an SDO write gives to 0x1005 (SYNC: can.sync_id) or 0x1014 (EMCY:
// can.error_id), validated. Errors (where: the settings key): 0x1005 with bit 29, 30 (generate
// SYNC) or 31 set; 0x1014 with bit 31 (EMCY not valid: the gateway always sends it) or 30 set,
// or bit 29 other than can.extended_ids; an id validate_settings() refuses; another index.
[[nodiscard]] Expected<Settings> settings_with_cob_id(const Settings& settings, std::uint16_t index,
                                                      std::uint32_t value);

}  // namespace gyrogate::config
