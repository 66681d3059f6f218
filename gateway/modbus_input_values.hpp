// What the Modbus input registers publish, from the gateway's snapshot and the Modbus server's
// own counters:
//   rate_x/y_dps        corrected_x/y_dps (the published rates; the raw ones when compensation
//                       is off, as the data path publishes them)
//   raw_rate_x/y_dps    raw_x/y_dps
//   temp_degC           temp_degC (NaN when the gyro's frame has none)
//                       all five NaN while !has_sample
//   status              status_bits (kCanStatus*, bits 0-7) | kModbusStatusConfigUnlocked when
//                       `config_unlocked`
//   fault_code          fault_code (the code of the last CAN error frame: kNone once cleared)
//   model_generation    model_generation modulo 65536
//   published_samples   samples (every good sample updates the registers; the rate frames may
//                       be fewer: decimated, averaged, sync modes)
//   good_frames, bad_checksums, bytes_skipped, lost_frames
//                       decoder.<same name>
//   can_frames_sent, can_frames_dropped, uptime_s
//                       <same name>
//   modbus_requests, modbus_exceptions
//                       counters.requests, counters.exceptions
//   model_identity      model_identity up to its first NUL, through set_model_identity()
//
// Pure; callable from any thread.
#pragma once

#include "gateway/gateway_snapshot.hpp"
#include "gateway/modbus_server_counters.hpp"
#include "protocol/modbus_register_map.hpp"

namespace gyrogate::gateway {

[[nodiscard]] protocol::ModbusInputValues modbus_input_values(const GatewaySnapshot& snapshot,
                                                              const ModbusServerCounters& counters,
                                                              bool config_unlocked);

}  // namespace gyrogate::gateway
