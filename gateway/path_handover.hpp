// The hand-over of data-path changes from the control thread to the serial thread, and of the
// objects they replaced back, without the serial thread ever waiting, allocating or freeing.
//
// Contract:
// - The control thread prepares a PathCommand completely (pending(): the model file read,
//   parsed and validated, the options checked, the sockets opened) and push()es it through a
//   lock-free SPSC queue (at most `slots` commands in flight; a newer change meanwhile waits,
//   merged, in the one pending command).
// - The serial thread takes what arrived (apply_arrived(), between two reads): each command is
//   applied with swaps only, so that afterwards it holds what it replaced, and travels back
//   through a second queue; the control thread destroys it (collect(); push() collects first).
//   Because at most `slots` are in flight, the return queue never fills.
// - After the serial thread was joined (or before it started) the control thread plays both
//   roles: apply_arrived() and take_pending() (the command never pushed).
// Ownership: the handover owns the commands it holds (pending and queued); not movable (both
// threads hold references to it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>

#include "gateway/can_socket.hpp"
#include "gateway/data_path.hpp"
#include "gateway/spsc_queue.hpp"

namespace gyrogate::gateway {

// What the serial thread needs to obey NMT commands and SYNC on its own socket.
struct ListenConfig {
  std::uint8_t node_id = 1;  // NMT commands to this node or to all
  bool sync = false;         // mode sync: SYNC frames are answered
  std::uint32_t sync_id = 0x080;
  std::uint32_t sync_every = 1;  // can.sync_every (transmission type 1-240)
};

// One prepared change of the serial thread's data path. Each member is applied when set;
// afterwards it holds what it replaced, and travels back to be destroyed.
struct PathCommand {
  std::optional<DataPathOptions> options;
  bool set_models = false;
  PathModels models;  // x, y, z, or the gyro model
  bool model_loaded = false;
  std::optional<bool> model_rejected;
  bool reset_counters = false;
  bool set_can = false;
  std::shared_ptr<CanSocket> can;     // the sending socket (shared with the control thread)
  std::unique_ptr<CanSocket> listen;  // NMT and SYNC, the serial thread's only (with set_can)
  std::optional<ListenConfig> listen_config;  // also restarts the can.sync_every count
  std::optional<std::uint32_t> bias_start;    // start capture of this id
  bool bias_stop = false;
};

class PathHandover {
 public:
  using CommandPtr = std::unique_ptr<PathCommand>;

  // At most `slots` (>= 1) commands in flight to the serial thread.
  explicit PathHandover(std::size_t slots);
  PathHandover(const PathHandover&) = delete;
  PathHandover& operator=(const PathHandover&) = delete;

  // --- control thread ---
  // The command being prepared (created empty when there is none).
  [[nodiscard]] PathCommand& pending();
  // Collects what came back, then sends the pending command when a slot is free. True when one
  // was sent (the caller wakes the serial thread if it waits with its port closed).
  [[nodiscard]] bool push();
  // Destroys the commands that came back (the replaced options, compensators (maybe a whole
  // model file), sockets).
  void collect();
  // A command not sent yet, or one not back yet.
  [[nodiscard]] bool busy() const { return pending_ != nullptr || in_flight_ > 0; }
  // The command never sent (null if none); with the serial thread joined, for the caller to
  // apply itself.
  [[nodiscard]] CommandPtr take_pending() { return std::move(pending_); }

  // --- serial thread (or the control thread with the serial thread joined) ---
  // Calls apply(PathCommand&) for each command that arrived, in order, and sends it back.
  template <typename Apply>
  void apply_arrived(Apply&& apply) {
    CommandPtr c;
    while (to_serial_.try_pop(c)) {
      apply(*c);
      (void)from_serial_.try_push(c);  // never full: at most `slots` in flight
    }
  }

 private:
  const std::size_t slots_;
  SpscQueue<CommandPtr> to_serial_;    // control -> serial
  SpscQueue<CommandPtr> from_serial_;  // serial -> control (to destroy)
  // Control thread only.
  CommandPtr pending_;
  std::size_t in_flight_ = 0;  // pushed, not returned yet
};

}  // namespace gyrogate::gateway
