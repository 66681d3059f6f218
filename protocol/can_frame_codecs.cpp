// The frame codecs: each of the six frames' values into CanFrameBytes and back, through the
// signal handles the layout resolved (protocol/can_layout.hpp).
#include <cstdint>
#include <optional>
#include <span>

#include "protocol/can_layout.hpp"

namespace gyrogate::protocol {
namespace {

CanFrameBytes empty_frame(const CanFrameLayout& f) {
  CanFrameBytes b;
  b.id = f.id;
  b.extended = f.extended;
  b.dlc = f.dlc;
  return b;
}

bool matches(const CanFrameLayout& f, const CanFrameBytes& b) {
  return b.id == f.id && b.extended == f.extended && b.dlc >= f.dlc;
}

std::span<std::uint8_t> payload_of(CanFrameBytes& b) { return {b.data.data(), b.dlc}; }

template <typename T>
T read_uint(const CanSignalHandle& h, const CanFrameBytes& b) {
  return static_cast<T>(h.read_raw(b.payload()));
}

}  // namespace

namespace {

// gyro_rate and gyro_rate_z, which have the same shape (two rates, the counter, the status), by
// one piece of code: the z frame's encoding runs the instructions the rate frame's just ran.
[[gnu::noinline]] void encode_two_rates(const CanFrameLayout& f, const CanSignalHandle& first,
                                        const CanSignalHandle& second,
                                        const CanSignalHandle& counter_signal,
                                        const CanSignalHandle& status_signal, double first_dps,
                                        double second_dps, std::uint8_t counter,
                                        std::uint8_t status, CanFrameBytes& b) {
  // Field by field (not from a temporary frame, whose copy stalls on store forwarding).
  b.id = f.id;
  b.extended = f.extended;
  b.dlc = f.dlc;
  b.data.fill(0);
  const std::span<std::uint8_t> data = payload_of(b);
  bool saturated = first.write(first_dps, data);
  saturated = second.write(second_dps, data) || saturated;
  if (saturated) status = static_cast<std::uint8_t>(status | kCanStatusSaturated);
  (void)counter_signal.write_raw(counter, data);
  (void)status_signal.write_raw(status, data);
}

}  // namespace

CanFrameBytes encode_rate_frame(const CanLayout& layout, double corrected_x_dps,
                                double corrected_y_dps, std::uint8_t counter, std::uint8_t status) {
  const CanRateHandles& h = layout.handles().rate;
  CanFrameBytes b;
  encode_two_rates(layout.rate, h.rate_x, h.rate_y, h.counter, h.status, corrected_x_dps,
                   corrected_y_dps, counter, status, b);
  return b;
}

CanFrameBytes encode_rate_z_frame(const CanLayout& layout, double corrected_z_dps, double raw_z_dps,
                                  std::uint8_t counter, std::uint8_t status) {
  const CanRateZHandles& h = layout.handles().rate_z;
  CanFrameBytes b;
  encode_two_rates(layout.rate_z, h.rate_z, h.raw_rate_z, h.counter, h.status, corrected_z_dps,
                   raw_z_dps, counter, status, b);
  return b;
}

std::size_t encode_rate_frames(const CanLayout& layout, const CanRateFramesValues& v,
                               std::span<CanFrameBytes, 2> frames) {
  const CanLayoutHandles& h = layout.handles();
  encode_two_rates(layout.rate, h.rate.rate_x, h.rate.rate_y, h.rate.counter, h.rate.status,
                   v.rate_x_dps, v.rate_y_dps, v.counter, v.status, frames[0]);
  if (!v.with_z) return 1;
  encode_two_rates(layout.rate_z, h.rate_z.rate_z, h.rate_z.raw_rate_z, h.rate_z.counter,
                   h.rate_z.status, v.rate_z_dps, v.raw_rate_z_dps, v.counter, v.z_status,
                   frames[1]);
  return 2;
}

CanFrameBytes encode_aux_frame(const CanLayout& layout, double temp_degC, double raw_x_dps,
                               double raw_y_dps) {
  const CanAuxHandles& h = layout.handles().aux;
  CanFrameBytes b = empty_frame(layout.aux);
  const std::span<std::uint8_t> data = payload_of(b);
  (void)h.temperature.write(temp_degC, data);
  (void)h.raw_rate_x.write(raw_x_dps, data);
  (void)h.raw_rate_y.write(raw_y_dps, data);
  return b;
}

CanFrameBytes encode_heartbeat_frame(const CanLayout& layout, const CanHeartbeatValues& v) {
  const CanHeartbeatHandles& h = layout.handles().heartbeat;
  CanFrameBytes b = empty_frame(layout.heartbeat);
  const std::span<std::uint8_t> data = payload_of(b);
  (void)h.state.write_raw(v.state, data);
  return b;
}

CanFrameBytes encode_diagnostic_frame(const CanLayout& layout, const CanHeartbeatValues& v) {
  const CanDiagnosticHandles& h = layout.handles().diagnostic;
  CanFrameBytes b = empty_frame(layout.diagnostic);
  const std::span<std::uint8_t> data = payload_of(b);
  (void)h.device_status.write_raw(v.device_status, data);
  (void)h.uptime.write_raw(v.uptime_s, data);
  (void)h.can_dropped.write_raw(v.can_dropped, data);
  return b;
}

CanFrameBytes encode_error_frame(const CanLayout& layout, const CanErrorValues& v) {
  const CanErrorHandles& h = layout.handles().error;
  CanFrameBytes b = empty_frame(layout.error);
  const std::span<std::uint8_t> data = payload_of(b);
  (void)h.fault_code.write_raw(static_cast<std::uint16_t>(v.fault_code), data);
  (void)h.error_register.write_raw(v.error_register, data);
  (void)h.fault_events.write_raw(v.fault_events, data);
  (void)h.fault_detail.write_raw(v.fault_detail, data);
  return b;
}

std::optional<CanRateValues> decode_rate_frame(const CanLayout& layout,
                                               const CanFrameBytes& frame) {
  if (!matches(layout.rate, frame)) return std::nullopt;
  const CanRateHandles& h = layout.handles().rate;
  CanRateValues v;
  v.rate_x_dps = h.rate_x.read(frame.payload());
  v.rate_y_dps = h.rate_y.read(frame.payload());
  v.counter = read_uint<std::uint8_t>(h.counter, frame);
  v.status = read_uint<std::uint8_t>(h.status, frame);
  return v;
}

std::optional<CanRateZValues> decode_rate_z_frame(const CanLayout& layout,
                                                  const CanFrameBytes& frame) {
  if (!matches(layout.rate_z, frame)) return std::nullopt;
  const CanRateZHandles& h = layout.handles().rate_z;
  CanRateZValues v;
  v.rate_z_dps = h.rate_z.read(frame.payload());
  v.raw_rate_z_dps = h.raw_rate_z.read(frame.payload());
  v.counter = read_uint<std::uint8_t>(h.counter, frame);
  v.status = read_uint<std::uint8_t>(h.status, frame);
  return v;
}

std::optional<CanAuxValues> decode_aux_frame(const CanLayout& layout, const CanFrameBytes& frame) {
  if (!matches(layout.aux, frame)) return std::nullopt;
  const CanAuxHandles& h = layout.handles().aux;
  CanAuxValues v;
  v.temp_degC = h.temperature.read(frame.payload());
  v.raw_rate_x_dps = h.raw_rate_x.read(frame.payload());
  v.raw_rate_y_dps = h.raw_rate_y.read(frame.payload());
  return v;
}

std::optional<CanHeartbeatValues> decode_heartbeat_frame(const CanLayout& layout,
                                                         const CanFrameBytes& frame) {
  if (!matches(layout.heartbeat, frame)) return std::nullopt;
  const CanHeartbeatHandles& h = layout.handles().heartbeat;
  CanHeartbeatValues v;
  v.state = read_uint<std::uint8_t>(h.state, frame);
  return v;
}

std::optional<CanHeartbeatValues> decode_diagnostic_frame(const CanLayout& layout,
                                                          const CanFrameBytes& frame) {
  if (!matches(layout.diagnostic, frame)) return std::nullopt;
  const CanDiagnosticHandles& h = layout.handles().diagnostic;
  CanHeartbeatValues v;
  v.device_status = read_uint<std::uint8_t>(h.device_status, frame);
  v.uptime_s = read_uint<std::uint32_t>(h.uptime, frame);
  v.can_dropped = read_uint<std::uint16_t>(h.can_dropped, frame);
  return v;
}

std::optional<CanErrorValues> decode_error_frame(const CanLayout& layout,
                                                 const CanFrameBytes& frame) {
  if (!matches(layout.error, frame)) return std::nullopt;
  const CanErrorHandles& h = layout.handles().error;
  CanErrorValues v;
  v.fault_code = static_cast<CanFaultCode>(read_uint<std::uint16_t>(h.fault_code, frame));
  v.error_register = read_uint<std::uint8_t>(h.error_register, frame);
  v.fault_events = read_uint<std::uint16_t>(h.fault_events, frame);
  v.fault_detail = read_uint<std::uint32_t>(h.fault_detail, frame);
  return v;
}

}  // namespace gyrogate::protocol
