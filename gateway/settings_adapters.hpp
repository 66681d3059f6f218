// The option adapters: the gateway's settings (config/settings.hpp) turned into the options of
// the components it builds from them (the serial port, the data path, the CANopen node, the
// recording's sample clock). Pure functions: no I/O, no log line, no clock; any thread (the
// gateway calls them on the control thread, and in create()). What a value means is documented
// at the component's options; these functions only say which setting feeds which option.
#pragma once

#include <cstdint>
#include <optional>

#include "config/settings.hpp"
#include "gateway/canopen_node.hpp"
#include "gateway/data_path.hpp"
#include "gateway/sample_clock.hpp"
#include "gateway/serial_port.hpp"
#include "protocol/frame_layout.hpp"

namespace gyrogate::gateway {

// The gyro's serial port: device, baud, parity, stop bits of `serial`; read() waits at most
// `read_timeout_ds` tenths of a second; bytes that waited in the driver while nobody read are
// kept (a stale burst of real samples: the decoder handles what is damaged).
[[nodiscard]] SerialOptions serial_options(const config::SerialLineSettings& serial,
                                           std::uint8_t read_timeout_ds);

// The data path of `settings`: frame and CAN layouts, mode, decimation, compensation, bias trims,
// z frame, inhibit time; the fault bit also from what the path sees itself (the gateway's rule:
// gateway/gateway.hpp, "Faults").
[[nodiscard]] DataPathOptions data_path_options(const config::Settings& settings);

// The CANopen node of `settings`: its object dictionary's values, heartbeat id, extended ids,
// whether it starts operational.
[[nodiscard]] CanopenNodeOptions canopen_options(const config::Settings& settings);

// Record mode's sample clock: the frame counter times 1 / record.sample_rate_hz, when that is set
// and `frame` has a counter field; nullopt otherwise (the recording's time_s is then the arrival
// time; the caller warns when the rate is set for a frame without a counter).
[[nodiscard]] std::optional<SampleClock> record_sample_clock(const config::Settings& settings,
                                                             const protocol::FrameLayout& frame);

}  // namespace gyrogate::gateway
