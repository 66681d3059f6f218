// The gateway daemon's real-time loop: one thread that owns the serial port, the CAN socket,
// the model store, the recorder and the data path, and waits for all of them at once on epoll.
//
//   serial fd  --EPOLLIN-->  read all available bytes -> DataPath -> CAN frames (sent at once)
//   CAN fd     --EPOLLIN-->  SYNC frames (mode "sync"), bus-off error frames
//   signalfd   --EPOLLIN-->  SIGHUP: reload the model file; SIGTERM / SIGINT: stop
//   timerfd    --EPOLLIN-->  aux and heartbeat frames, gyro timeout, fault hold, reconnects,
//                            recorder flush (every second)
//
// Cost per gyro frame (README, "Gateway end to end"): one epoll_wait, one read, two clock reads
// (after the read, after the last send), the sends. The serial descriptor is edge-triggered and
// read until a short read, so that epoll does not poll the tty again before sleeping; the
// deadline is a timerfd that stays armed across waits, so that epoll_wait arms no timer of its
// own each time.
//
// Devices that fail are retried, never fatal:
// - The serial device missing or gone (unplugged adapter): logged once per loss, fault
//   kGyroDeviceLost (error frame), reopened with ReconnectBackoff (50 ms doubling to 1 s), and
//   the stream resumes by itself when the device is back.
// - The CAN interface missing at start: retried every second; frames meanwhile are dropped and
//   counted. A full queue (ENOBUFS / EAGAIN), an interface that is down, or a bus-off drop the
//   frame and count it (fault kCanOverrun, held for a second after the last drop); the serial
//   path never waits for CAN.
// - A model file that fails to load at start or on SIGHUP: logged with the reason, status bit
//   "model rejected" and fault kModelRejected; the previous model (or bypass) stays in use.
//
// Threads: run() runs on the calling thread. snapshot() may be read from any thread at any
// time (Seqlock); everything else belongs to the thread that calls run().
// Ownership: the Gateway owns every handle it opens (move-only RAII members); it is neither
// copyable nor movable (readers hold references to its snapshot), hence created on the heap.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "config/settings.hpp"
#include "gateway/can_socket.hpp"
#include "gateway/control_mailbox.hpp"
#include "gateway/data_path.hpp"
#include "gateway/epoll.hpp"
#include "gateway/fault_monitor.hpp"
#include "gateway/gateway_snapshot.hpp"
#include "gateway/latency_histogram.hpp"
#include "gateway/model_store.hpp"
#include "gateway/reconnect.hpp"
#include "gateway/recorder.hpp"
#include "gateway/seqlock.hpp"
#include "gateway/serial_port.hpp"
#include "gateway/signal_fd.hpp"
#include "gateway/timer_fd.hpp"
#include "model/expected.hpp"

namespace gyrogate::gateway {

class Gateway final : private DataPathOutput {
 public:
  using Clock = std::chrono::steady_clock;

  // No valid gyro frame for this long while the port is open raises kGyroTimeout.
  static constexpr std::chrono::milliseconds kGyroTimeout{200};
  static constexpr std::chrono::milliseconds kCanRetryPeriod{1000};
  static constexpr std::chrono::milliseconds kRecorderFlushPeriod{1000};

  // Validates the settings, builds the data path, loads the model (a model that fails to load
  // is not fatal: see above), opens the recorder (fatal when it cannot be created: the user
  // asked for a recording). The devices are opened by run(). `signals` must watch SIGTERM,
  // SIGINT and SIGHUP.
  [[nodiscard]] static Expected<std::unique_ptr<Gateway>> create(const config::Settings& settings,
                                                                 SignalFd signals);

  Gateway(const Gateway&) = delete;
  Gateway& operator=(const Gateway&) = delete;
  ~Gateway() override;

  // Requests from the Modbus thread arrive here (call before run(); the mailbox must outlive
  // run()). New settings are applied between two serial reads: the data path is reconfigured
  // (mode, decimation, compensation, bias trims, CAN ids), the aux and heartbeat periods change,
  // and the CAN socket is reopened when its filter or kind changes (mode sync, sync id, FD,
  // interface). Settings that need a restart (serial line, frame format) are logged and kept
  // as they were.
  [[nodiscard]] Status attach_control(ControlMailbox& mailbox);

  // Runs until SIGTERM or SIGINT (Done; the bytes already in the serial buffer are processed and
  // the recorder is flushed first) or until epoll itself fails (the Error).
  [[nodiscard]] Status run();

  // The gateway's own processing time per serial read that produced samples: from read()
  // returning to the last CAN send of those samples returning (steady clock). Belongs to the
  // run() thread: read it after run() returned.
  [[nodiscard]] const LatencyHistogram& processing_time() const { return processing_; }

  // Latest values and counters; safe from any thread.
  [[nodiscard]] GatewaySnapshot snapshot() const { return snapshot_.load(); }

 private:
  Gateway(const config::Settings& settings, DataPath path, SignalFd signals, Epoll epoll,
          TimerFd timer, ReconnectBackoff backoff);

  // DataPathOutput
  void send_frame(const protocol::CanFrameBytes& frame) override;
  void on_sample(const CompensatedSample& sample) override;

  void load_model(bool at_start);
  void try_open_serial(Clock::time_point now);
  void close_serial(Clock::time_point now, const std::string& why);
  // Reads until a short read (at most kMaxReadsPerWake reads; serial_pending_ says that more
  // may be there) and processes the bytes; sets now_ to its latest clock reading.
  void read_serial();
  // Raises kGyroFrameErrors when the decoder counted new lost or damaged frames.
  void note_frame_errors(Clock::time_point now);
  void try_open_can(Clock::time_point now);
  void read_can(Clock::time_point now);
  void handle_signals(Clock::time_point now);
  void on_timers(Clock::time_point now);
  [[nodiscard]] Clock::time_point next_deadline(Clock::time_point now) const;
  void apply_control(Clock::time_point now);
  void apply_settings(const config::Settings& settings, Clock::time_point now);
  void reset_counters();
  void emit_fault(const std::optional<protocol::CanErrorValues>& values);
  void publish_snapshot(Clock::time_point now);
  // Arms the timerfd for the next deadline unless it already fires no later; the epoll timeout
  // (0: do not wait, -1: no timeout of epoll's own).
  [[nodiscard]] std::chrono::nanoseconds arm_deadline();

  config::Settings settings_;
  DataPath path_;
  SignalFd signals_;
  Epoll epoll_;
  TimerFd timer_;
  std::optional<Clock::time_point> timer_at_;  // when the armed timerfd fires (none: disarmed)
  ReconnectBackoff backoff_;
  ModelStore models_;
  FaultMonitor faults_;
  std::optional<Recorder> recorder_;
  std::optional<SerialPort> serial_;
  std::optional<CanSocket> can_;
  ControlMailbox* control_ = nullptr;
  Seqlock<GatewaySnapshot> snapshot_;
  LatencyHistogram processing_;

  Clock::time_point started_;
  Clock::time_point serial_retry_at_{};
  Clock::time_point can_retry_at_{};
  Clock::time_point last_good_sample_{};
  Clock::time_point next_aux_{};
  Clock::time_point next_heartbeat_{};
  Clock::time_point next_flush_{};
  // The latest clock reading of the loop (taken after each wait, after each serial read and
  // after the sends of its samples): the time of the current pass (for on_sample, the timers).
  Clock::time_point now_{};

  bool stop_ = false;
  bool serial_pending_ = false;  // the serial port may hold unread bytes (edge-triggered epoll)
  bool serial_failure_logged_ = false;
  bool can_failure_logged_ = false;
  bool can_down_ = false;
  std::uint64_t damaged_seen_ = 0;  // lost + damaged frames already reported as a fault
  std::uint64_t samples_ = 0;
  std::uint64_t can_sent_ = 0;
  std::uint64_t can_dropped_ = 0;
  std::uint64_t serial_opens_ = 0;
  std::uint64_t serial_losses_ = 0;
  std::uint64_t sync_frames_ = 0;
  std::uint32_t model_rejections_ = 0;
};

}  // namespace gyrogate::gateway
