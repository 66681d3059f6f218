#include "gateway/settings_adapters.hpp"

#include <chrono>

#include "config/canopen_objects.hpp"

namespace gyrogate::gateway {

SerialOptions serial_options(const config::SerialLineSettings& serial,
                             std::uint8_t read_timeout_ds) {
  SerialOptions o;
  o.read_timeout_ds = read_timeout_ds;
  o.path = serial.device;
  o.baud = serial.baud;
  o.parity = serial.parity;
  o.stop_bits = serial.stop_bits == 2 ? StopBits::kTwo : StopBits::kOne;
  o.discard_pending_input = false;
  return o;
}

DataPathOptions data_path_options(const config::Settings& settings) {
  DataPathOptions options;
  options.frame = config::resolved_frame_layout(settings.frame);
  options.can = config::can_layout(settings.can);
  options.mode = settings.can.mode;
  options.decimation = settings.can.decimation;
  options.compensation = settings.model.compensation;
  options.bias_trim_x_dps = settings.model.bias_trim_x_dps;
  options.bias_trim_y_dps = settings.model.bias_trim_y_dps;
  options.bias_trim_z_dps = settings.model.bias_trim_z_dps;
  options.z_frame = settings.can.z_frame;
  options.fault_bit_from_path = true;
  options.inhibit_time_us = std::chrono::microseconds(100 * settings.can.inhibit_time_100us);
  return options;
}

CanopenNodeOptions canopen_options(const config::Settings& settings) {
  CanopenNodeOptions o;
  o.objects = config::canopen_object_params(settings);
  o.heartbeat_id = settings.can.heartbeat_id;
  o.extended_ids = settings.can.extended_ids;
  o.start_operational = settings.can.start_operational;
  return o;
}

std::optional<SampleClock> record_sample_clock(const config::Settings& settings,
                                               const protocol::FrameLayout& frame) {
  if (settings.record.sample_rate_hz <= 0.0) return std::nullopt;
  for (const protocol::FrameField& f : frame.fields) {
    if (f.role != protocol::FrameFieldRole::kCounter) continue;
    const std::uint64_t full = std::uint64_t{1} << (8 * protocol::field_size_bytes(f.type));
    return SampleClock(1.0 / settings.record.sample_rate_hz,
                       f.counter_modulus == 0 ? full : f.counter_modulus, f.counter_step);
  }
  return std::nullopt;
}

}  // namespace gyrogate::gateway
