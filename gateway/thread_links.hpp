// Everything the gateway's serial thread and control thread share: lock-free only, so that
// nothing the serial thread does can wait for the control thread (gateway/gateway.hpp has the
// whole picture; this header says who writes and who reads each link).
//
// - serial_state: the serial thread's part of the snapshot (a Seqlock, the serial thread its one
//   writer; the control thread writes it only after it joined the serial thread).
// - commands: data-path changes, control -> serial, and the replaced objects back
//   (gateway/path_handover.hpp).
// - can: the CAN output both threads send through, with its counters (gateway/can_output.hpp).
// - fault_active (control writes): the fault list's "any active", OR-ed into the status bits;
//   gyro_timeout_active (control writes): the serial thread wakes the control thread at the first
//   sample after a timeout.
// - NMT, serial -> control: nmt_to_control, each NMT command the serial thread obeyed
//   (NmtForward: command specifier, node id), in order; full: dropped and counted in
//   nmt_forward_dropped. control -> serial: nmt_published = (n << 1) | allowed, one atomic word
//   (release store, acquire load): after the control thread's CanopenNode (the one owner of the
//   NMT state) took the first n forwarded commands its state allows PDOs or not.
// - serial_progress (serial writes, +1 per turn of its loop): the watchdog's sign of life.
// - notify_control() (serial thread): wakes the control thread's epoll (control_wake), at most
//   once until the control thread calls control_woken(); never per frame while it is behind.
// - stop_serial() / wake_serial() (control thread): the stop request and the wake-up of the
//   serial thread's wait while its port is closed (serial_wake).
// Ownership: owns the two eventfds; not movable (both threads hold references to it). Created by
// the Gateway, outlives the serial thread.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "gateway/can_output.hpp"
#include "gateway/data_path.hpp"
#include "gateway/path_handover.hpp"
#include "gateway/seqlock.hpp"
#include "gateway/spsc_queue.hpp"
#include "posix/event_fd.hpp"
#include "protocol/frame_decoder.hpp"

namespace gyrogate::gateway {

// The serial thread's part of the Gateway's snapshot (its Seqlock's only writer).
struct GatewaySerialState {
  DataPathState path;
  protocol::FrameDecoderCounters decoder;
  std::uint64_t samples = 0;
  std::uint64_t rate_frames = 0;
  std::uint64_t serial_opens = 0;
  std::uint64_t serial_losses = 0;
  std::uint64_t serial_open_failures = 0;
  std::uint64_t sync_frames = 0;  // SYNC frames received (mode sync; any NMT state)
  bool serial_open = false;
  // A built-in preset whose frames the bytes the decoder skips hold (protocol::
  // FramePresetDetector; a name of static storage), or empty.
  std::string_view recognised_preset;
};

// An NMT command frame's two data bytes (command specifier, node id), as the serial thread
// received and obeyed it, for the control thread's CanopenNode.
using NmtForward = std::array<std::uint8_t, 2>;

struct ThreadLinks {
  ThreadLinks(std::size_t command_slots, std::size_t nmt_slots, posix::EventFd control_wake_fd,
              posix::EventFd serial_wake_fd)
      : commands(command_slots),
        nmt_to_control(nmt_slots),
        control_wake(std::move(control_wake_fd)),
        serial_wake(std::move(serial_wake_fd)) {}
  ThreadLinks(const ThreadLinks&) = delete;
  ThreadLinks& operator=(const ThreadLinks&) = delete;

  // Serial thread: wakes the control thread unless a wake-up is pending already.
  void notify_control() {
    if (wake_pending.exchange(true, std::memory_order_acq_rel)) return;
    control_wake.signal();
  }
  // Control thread: control_wake was readable; the next notify_control() wakes it again.
  void control_woken() {
    control_wake.drain();
    wake_pending.store(false, std::memory_order_release);
  }
  // Control thread: wakes the serial thread if it waits with its port closed (not on the data
  // path: it then waits in poll() on the port, whose read timeout bounds the wait).
  void wake_serial() const { serial_wake.signal(); }
  void stop_serial() {
    stopping.store(true, std::memory_order_release);
    wake_serial();
  }
  [[nodiscard]] bool serial_stop_requested() const {
    return stopping.load(std::memory_order_acquire);
  }

  Seqlock<GatewaySerialState> serial_state;
  PathHandover commands;
  CanOutput can;
  std::atomic<bool> fault_active{false};
  std::atomic<bool> gyro_timeout_active{false};
  SpscQueue<NmtForward> nmt_to_control;
  std::atomic<std::uint64_t> nmt_forward_dropped{0};
  std::atomic<std::uint64_t> nmt_published{0};
  std::atomic<std::uint64_t> serial_progress{0};
  posix::EventFd control_wake;  // serial -> control (in the control thread's epoll)
  posix::EventFd serial_wake;   // control -> serial (in its poll() while the port is closed)

 private:
  std::atomic<bool> wake_pending{false};
  std::atomic<bool> stopping{false};
};

}  // namespace gyrogate::gateway
