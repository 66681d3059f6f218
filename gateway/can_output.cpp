#include "gateway/can_output.hpp"

#include <array>

#include "gateway/can_frame_bytes.hpp"

namespace gyrogate::gateway {

bool CanOutput::on_sent(std::uint64_t frames) {
  sent_.fetch_add(frames, std::memory_order_relaxed);
  if (!down_.load(std::memory_order_relaxed)) return false;
  down_.store(false, std::memory_order_relaxed);
  return true;
}

bool CanOutput::send(CanSocket* socket, const protocol::CanFrameBytes& frame) {
  if (socket == nullptr) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  const SendResult r =
      socket->can_fd() ? socket->send(to_canfd_frame(frame)) : socket->send(to_can_frame(frame));
  if (r.ok()) return on_sent(1);
  dropped_.fetch_add(1, std::memory_order_relaxed);
  if (r.status == SendStatus::kQueueFull) {
    queue_full_.fetch_add(1, std::memory_order_relaxed);
  } else if (r.status == SendStatus::kInterfaceDown) {
    down_.store(true, std::memory_order_relaxed);
  } else if (r.status == SendStatus::kError) {
    last_errno_.store(r.error_number, std::memory_order_relaxed);
    send_errors_.fetch_add(1, std::memory_order_release);
  }
  return true;
}

bool CanOutput::send_batch(CanSocket* socket, std::span<const protocol::CanFrameBytes> frames) {
  constexpr std::size_t kBatch = 2;
  bool look = false;
  if (socket == nullptr || frames.size() > kBatch) {
    for (const protocol::CanFrameBytes& f : frames) look = send(socket, f) || look;
    return look;
  }
  std::size_t sent = 0;
  if (socket->can_fd()) {
    std::array<canfd_frame, kBatch> batch;
    for (std::size_t i = 0; i < frames.size(); ++i) batch[i] = to_canfd_frame(frames[i]);
    sent = socket->send_many(std::span(batch.data(), frames.size()));
  } else {
    std::array<can_frame, kBatch> batch;
    for (std::size_t i = 0; i < frames.size(); ++i) batch[i] = to_can_frame(frames[i]);
    sent = socket->send_many(std::span(batch.data(), frames.size()));
  }
  if (sent > 0) look = on_sent(sent);
  for (std::size_t i = sent; i < frames.size(); ++i) look = send(socket, frames[i]) || look;
  return look;
}

void CanOutput::reset() {
  sent_.store(0, std::memory_order_relaxed);
  dropped_.store(0, std::memory_order_relaxed);
  queue_full_.store(0, std::memory_order_relaxed);
}

}  // namespace gyrogate::gateway
