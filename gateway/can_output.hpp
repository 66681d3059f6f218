// The gateway's CAN output: frames from either thread onto one socket, each counted as sent or
// dropped, and why dropped (a full queue, an interface that is down, another error).
//
// Contract:
// - send() and send_batch() are called by the serial thread (rate frames, SYNC answers) and by
//   the control thread (aux, heartbeat, SDO, boot-up, EMCY) on the same socket: the kernel
//   serialises the frames, CanSocket holds no user-space state, and the counters are atomics
//   (relaxed; send_errors() is a release / acquire pair with last_errno()). They never block.
// - A null socket (the interface is not open) drops the frame and counts it.
// - Their result says whether the control thread should look at the counters now (a frame
//   dropped, or the interface usable again after "down"); the serial thread then wakes it.
// - The control thread alone calls set_down(true) (a receive saw ENETDOWN) and reset().
// Ownership: owns no socket (the caller passes the one it holds); not movable (both threads
// hold references to it).
#pragma once

#include <atomic>
#include <cstdint>
#include <span>

#include "gateway/can_socket.hpp"
#include "protocol/can_layout.hpp"

namespace gyrogate::gateway {

class CanOutput {
 public:
  CanOutput() = default;
  CanOutput(const CanOutput&) = delete;
  CanOutput& operator=(const CanOutput&) = delete;

  // Sends `frame` on `socket` (null: dropped). True when the control thread should look.
  [[nodiscard]] bool send(CanSocket* socket, const protocol::CanFrameBytes& frame);
  // Sends `frames` in this order: up to two (a rate frame and its z frame) with one sendmmsg()
  // (CanSocket::send_many), what that did not send (and any longer list) one by one, so that
  // each failure is classified and counted. True when the control thread should look.
  [[nodiscard]] bool send_batch(CanSocket* socket, std::span<const protocol::CanFrameBytes> frames);

  [[nodiscard]] std::uint64_t sent() const { return sent_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  // Frames dropped for a full queue (ENOBUFS / EAGAIN), since start or reset().
  [[nodiscard]] std::uint64_t queue_full() const {
    return queue_full_.load(std::memory_order_relaxed);
  }
  // Sends that failed with another error (kError), and the errno of the latest.
  [[nodiscard]] std::uint64_t send_errors() const {
    return send_errors_.load(std::memory_order_acquire);
  }
  [[nodiscard]] int last_errno() const { return last_errno_.load(std::memory_order_relaxed); }
  // The interface reported ENETDOWN, and no send succeeded since.
  [[nodiscard]] bool down() const { return down_.load(std::memory_order_relaxed); }
  void set_down() { down_.store(true, std::memory_order_relaxed); }
  // Zeroes sent, dropped and queue-full counts (the Modbus counter reset).
  void reset();

 private:
  // A success: counted; true when it ends "down".
  bool on_sent(std::uint64_t frames);

  std::atomic<std::uint64_t> sent_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> send_errors_{0};
  std::atomic<std::uint64_t> queue_full_{0};
  std::atomic<int> last_errno_{0};
  std::atomic<bool> down_{false};
};

}  // namespace gyrogate::gateway
