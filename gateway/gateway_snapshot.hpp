// The latest values and counters of the running gateway, as one trivially copyable value:
// Gateway::snapshot() merges what the serial thread publishes after each serial read and what
// the control thread publishes after each of its passes (a Seqlock each, one writer each) with
// the shared atomic counters; readers (the Modbus face, the final statistics) take copies.
// Each part is consistent in itself; the parts may be a pass apart. Units in the names.
#pragma once

#include <array>
#include <cstdint>

#include "protocol/can_layout.hpp"
#include "protocol/frame_decoder.hpp"

namespace gyrogate::gateway {

struct GatewaySnapshot {
  // The latest good sample (valid when has_sample).
  bool has_sample = false;
  double raw_x_dps = 0.0;
  double raw_y_dps = 0.0;
  double raw_z_dps = 0.0;  // valid when has_z
  double corrected_x_dps = 0.0;
  double corrected_y_dps = 0.0;
  double corrected_z_dps = 0.0;               // valid when has_z
  bool has_z = false;                         // the gyro's frame layout has a z rate
  std::uint8_t rate_axes = 0;                 // rate fields of the frame layout, 1 to 3
  std::uint8_t compensated_axes = 0;          // bit 0 x, bit 1 y, bit 2 z: a model's output
  bool out_of_envelope = false;               // the latest sample was outside the trained envelope
  std::uint64_t out_of_envelope_samples = 0;  // DataPathState::out_of_envelope_samples
  bool has_temp = false;                      // the gyro's frame carries a temperature
  double temp_degC = 0.0;                     // valid when has_temp
  std::uint32_t gyro_counter = 0;
  std::uint16_t gyro_status = 0;

  std::uint8_t status_bits = 0;    // protocol kCanStatus* bits as the next rate frame has them
  std::uint16_t fault_code = 0;    // protocol::CanFaultCode of the last error frame
  std::uint32_t fault_events = 0;  // faults raised since start
  protocol::FrameDecoderCounters decoder;  // serial frame counters (cumulative)
  std::uint64_t samples = 0;               // good samples compensated
  std::uint64_t rate_frames = 0;           // rate frames published (sent or dropped)
  std::uint64_t can_frames_sent = 0;       // every kind of frame
  std::uint64_t can_frames_dropped = 0;    // queue full, interface down, no socket, errors
  std::uint64_t serial_opens = 0;          // successful opens of the serial device
  std::uint64_t serial_losses = 0;         // hangups / read errors that closed it
  std::uint64_t sync_frames = 0;           // SYNC frames received
  std::uint64_t recorded_rows = 0;
  std::uint64_t recording_dropped = 0;  // samples not recorded: the writer fell behind
  std::uint32_t model_generation = 0;   // +1 per successful model load
  std::uint32_t model_rejections = 0;   // reloads refused
  std::uint32_t uptime_s = 0;
  bool serial_open = false;
  bool can_open = false;
  std::array<char, 48> model_identity{};                     // NUL-terminated, truncated
  std::uint8_t nmt_state = protocol::kCanNmtPreOperational;  // CANopen NMT state of the node
  bool can_down = false;  // the CAN interface is missing or down (status bit, fault)
  // The last bias capture (gateway/bias_capture.hpp; NaN: none).
  bool bias_capture_running = false;
  std::uint8_t bias_capture_result = 0;  // BiasCaptureResult
  std::array<double, 3> bias_capture_dps{};
  std::array<double, 3> bias_capture_u_dps{};
  double bias_capture_s = 0.0;
  // Settings the gateway changed itself (a bias capture's trims, SDO writes of the heartbeat
  // time or the transmission type): +1 per change, and the values, for the Modbus server's copy.
  std::uint32_t config_generation = 0;
  double bias_trim_x_dps = 0.0;
  double bias_trim_y_dps = 0.0;
  double bias_trim_z_dps = 0.0;
  std::uint32_t heartbeat_period_ms = 1000;
  bool sync_mode = false;
  // Further settings an SDO write may change (the Modbus server adopts them with the above).
  std::uint32_t sync_every = 1;
  std::uint32_t inhibit_time_100us = 0;
  std::uint32_t aux_period_ms = 100;
  std::uint32_t bias_capture_duration_s = 5;  // model.bias_capture_s
  std::uint32_t sync_id = 0x080;              // can.sync_id (0x1005)
  std::uint32_t error_id = 0x081;             // can.error_id (0x1014)
  // The CAN bus budget of the settings in force (config/can_bus_budget.hpp).
  std::uint16_t can_bus_load_permille = 0;  // 0: bit rate unknown
  double can_frames_per_s = 0.0;
  std::uint32_t can_bitrate_bps = 0;       // 0: unknown
  std::uint64_t can_queue_full_drops = 0;  // ENOBUFS / EAGAIN drops (in can_frames_dropped too)
};

}  // namespace gyrogate::gateway
