// Conversions between the protocol's CanFrameBytes (plain id, kind, payload) and the kernel's
// SocketCAN structs (id with CAN_EFF_FLAG, can_frame / canfd_frame). Pure functions.
#pragma once

#include <linux/can.h>

#include "protocol/can_layout.hpp"

namespace gyrogate::gateway {

// A classic frame: dlc is clamped to 8 (a longer CanFrameBytes does not fit; send FD instead).
[[nodiscard]] can_frame to_can_frame(const protocol::CanFrameBytes& bytes);
// A CAN FD frame (flags 0; the kernel sets none of BRS/ESI unless asked).
[[nodiscard]] canfd_frame to_canfd_frame(const protocol::CanFrameBytes& bytes);
// Back from the kernel's structs (error and remote frames keep only their id bits and payload).
[[nodiscard]] protocol::CanFrameBytes from_can_frame(const can_frame& frame);
[[nodiscard]] protocol::CanFrameBytes from_canfd_frame(const canfd_frame& frame);

}  // namespace gyrogate::gateway
