#include "gateway/modbus_input_values.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string_view>

namespace gyrogate::gateway {

protocol::ModbusInputValues modbus_input_values(const GatewaySnapshot& snapshot,
                                                const ModbusServerCounters& counters,
                                                bool config_unlocked) {
  protocol::ModbusInputValues v;
  if (snapshot.has_sample) {
    v.rate_x_dps = snapshot.corrected_x_dps;
    v.rate_y_dps = snapshot.corrected_y_dps;
    v.raw_rate_x_dps = snapshot.raw_x_dps;
    v.raw_rate_y_dps = snapshot.raw_y_dps;
    if (snapshot.has_z) {
      v.rate_z_dps = snapshot.corrected_z_dps;
      v.raw_rate_z_dps = snapshot.raw_z_dps;
    }
    if (snapshot.has_temp) v.temp_degC = snapshot.temp_degC;  // else NaN: not available
  }                                                           // else the defaults: NaN
  v.status = snapshot.status_bits;
  if (config_unlocked) v.status |= protocol::kModbusStatusConfigUnlocked;
  // z published raw although x or y are a model's output: the model file has no z.
  const bool z_uncompensated = (snapshot.compensated_axes & 4U) == 0;
  if (snapshot.has_z && (snapshot.compensated_axes & 3U) != 0 && z_uncompensated) {
    v.status |= protocol::kModbusStatusZUncompensated;
  }
  if (snapshot.has_sample && snapshot.out_of_envelope) {
    v.status |= protocol::kModbusStatusOutOfEnvelope;
  }
  v.out_of_envelope_samples = snapshot.out_of_envelope_samples;
  v.rate_axes = snapshot.rate_axes;
  v.compensated_axes = snapshot.compensated_axes;
  v.fault_code = snapshot.fault_code;
  v.model_generation = static_cast<std::uint16_t>(snapshot.model_generation & 0xFFFFU);
  v.published_samples = snapshot.rate_frames;
  v.good_frames = snapshot.decoder.good_frames;
  v.bad_checksums = snapshot.decoder.bad_checksums;
  v.bytes_skipped = snapshot.decoder.bytes_skipped;
  v.lost_frames = snapshot.decoder.lost_frames;
  v.can_frames_sent = snapshot.can_frames_sent;
  v.can_frames_dropped = snapshot.can_frames_dropped;
  v.modbus_requests = counters.requests;
  v.modbus_exceptions = counters.exceptions;
  v.uptime_s = snapshot.uptime_s;
  v.nmt_state = snapshot.nmt_state;
  if (snapshot.bias_capture_running) v.status |= protocol::kModbusStatusBiasCapture;
  if (snapshot.can_down) v.status |= protocol::kModbusStatusCanDown;
  v.bias_capture_result = snapshot.bias_capture_result;
  if (snapshot.bias_capture_result >= 2) {
    v.bias_capture_dps = snapshot.bias_capture_dps;
    v.bias_capture_u_dps = snapshot.bias_capture_u_dps;
  }
  v.bias_capture_s = snapshot.bias_capture_s;
  v.can_bus_load_permille = snapshot.can_bus_load_permille;
  v.can_frames_per_s =
      static_cast<std::uint16_t>(std::min(std::round(snapshot.can_frames_per_s), 65535.0));
  v.can_bitrate_bps = snapshot.can_bitrate_bps;
  v.can_queue_full_drops = snapshot.can_queue_full_drops;
  const char* id = snapshot.model_identity.data();
  protocol::set_model_identity(v,
                               std::string_view(id, ::strnlen(id, snapshot.model_identity.size())));
  return v;
}

}  // namespace gyrogate::gateway
