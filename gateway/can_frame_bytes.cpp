#include "gateway/can_frame_bytes.hpp"

#include <algorithm>
#include <cstring>

namespace gyrogate::gateway {

namespace {

canid_t kernel_id(const protocol::CanFrameBytes& bytes) {
  return bytes.extended ? (bytes.id & CAN_EFF_MASK) | CAN_EFF_FLAG : bytes.id & CAN_SFF_MASK;
}

protocol::CanFrameBytes from_kernel(canid_t id, const std::uint8_t* data, std::size_t len) {
  protocol::CanFrameBytes b;
  b.extended = (id & CAN_EFF_FLAG) != 0;
  b.id = b.extended ? id & CAN_EFF_MASK : id & CAN_SFF_MASK;
  b.dlc = static_cast<std::uint8_t>(std::min<std::size_t>(len, b.data.size()));
  std::memcpy(b.data.data(), data, b.dlc);
  return b;
}

}  // namespace

can_frame to_can_frame(const protocol::CanFrameBytes& bytes) {
  can_frame f{};
  f.can_id = kernel_id(bytes);
  f.len = std::min<std::uint8_t>(bytes.dlc, CAN_MAX_DLEN);
  std::memcpy(f.data, bytes.data.data(), f.len);
  return f;
}

canfd_frame to_canfd_frame(const protocol::CanFrameBytes& bytes) {
  canfd_frame f{};
  f.can_id = kernel_id(bytes);
  f.len = std::min<std::uint8_t>(bytes.dlc, CANFD_MAX_DLEN);
  std::memcpy(f.data, bytes.data.data(), f.len);
  return f;
}

protocol::CanFrameBytes from_can_frame(const can_frame& frame) {
  return from_kernel(frame.can_id, frame.data, std::min<std::size_t>(frame.len, CAN_MAX_DLEN));
}

protocol::CanFrameBytes from_canfd_frame(const canfd_frame& frame) {
  return from_kernel(frame.can_id, frame.data, std::min<std::size_t>(frame.len, CANFD_MAX_DLEN));
}

}  // namespace gyrogate::gateway
