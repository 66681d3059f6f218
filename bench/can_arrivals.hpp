// The far end of gateway_bench's latency path: a CAN reader socket of its own on a dedicated
// thread, which stamps each frame of one id and keeps the frame's counter (data byte 6:
// gyrogate's rate-frame counter, or the gyro counter minimal_relay echoes there).
// match_arrivals() pairs those with the feeder's write stamps. Two ways to stamp:
// - ArrivalStamp::kUser: blocking recvmsg() per frame, monotonic_ns() right after it returned
//   (the reader's own wake-up is part of the latency; two system calls per frame).
// - ArrivalStamp::kKernel: the kernel's receive time of each frame (SO_TIMESTAMPNS,
//   CLOCK_REALTIME, taken when the frame is queued to this socket, before any reader runs); the
//   thread wakes every 10 ms and drains the socket with recvmmsg() in batches, so the reader
//   costs almost nothing per frame. For User-Mode Linux, where each system call costs ~65 us of
//   the single CPU that the path under test needs too.
//
// Ownership / threads: CanArrivals owns the socket and the thread; the thread stops at stop() or
// in the destructor (within 50 ms). arrivals() and reader_drops() after stop() only.
// Errors: start() fails when the socket cannot be opened (no such interface, no CAN in this
// kernel), naming the interface.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "base/expected.hpp"
#include "gateway/can_socket.hpp"

namespace gyrogate::bench {

struct Arrival {
  std::int64_t at_ns = 0;  // monotonic_ns() (kUser) or realtime_ns() clock (kKernel)
  std::uint8_t counter = 0;
};

enum class ArrivalStamp { kUser, kKernel };

class CanArrivals {
 public:
  // Receives the classic 11-bit frames of `can_id` on `ifname` (receive buffer 8 MiB, so that a
  // descheduled reader loses nothing); keeps at most `capacity` arrivals (counts the others).
  [[nodiscard]] static Expected<std::unique_ptr<CanArrivals>> start(const std::string& ifname,
                                                                    std::uint32_t can_id,
                                                                    std::size_t capacity,
                                                                    ArrivalStamp stamp);
  CanArrivals(const CanArrivals&) = delete;
  CanArrivals& operator=(const CanArrivals&) = delete;
  ~CanArrivals();

  // Frames received so far (any thread).
  [[nodiscard]] std::uint64_t received() const noexcept { return received_.load(); }
  void stop();
  [[nodiscard]] const std::vector<Arrival>& arrivals() const noexcept { return arrivals_; }
  // Frames the kernel dropped at this socket's full receive buffer (SO_RXQ_OVFL).
  [[nodiscard]] std::uint32_t reader_drops() const noexcept { return drops_; }

 private:
  CanArrivals(gateway::CanSocket socket, std::size_t capacity);
  void loop_user();
  void loop_kernel();
  void keep(std::int64_t at_ns, std::uint8_t counter);

  gateway::CanSocket socket_;
  std::vector<Arrival> arrivals_;
  std::size_t capacity_;
  std::atomic<std::uint64_t> received_{0};
  std::atomic<bool> stop_{false};
  std::uint32_t drops_ = 0;
  std::thread thread_;
};

struct LatencyMatch {
  std::vector<std::int64_t> latencies_ns;  // arrival - write, per matched frame, in frame order
  std::uint64_t matched = 0;
  std::uint64_t missing = 0;     // frames written that never arrived
  std::uint64_t unexpected = 0;  // arrivals that match no frame written
  std::uint64_t negative = 0;    // arrival stamped before the write's stamp (docs/performance.md)
};

// Frame i was written at written_ns[i] with counter i mod 256. Arrivals come in order; each is
// frame j, the first frame at or after the one expected next whose counter mod 256 is the
// arrival's (so up to 255 frames in a row may be lost without losing the match).
[[nodiscard]] LatencyMatch match_arrivals(std::span<const std::int64_t> written_ns,
                                          std::span<const Arrival> arrivals);

}  // namespace gyrogate::bench
