// The gateway daemon's loop, on two threads that share the data path under one mutex:
//
//   serial thread:   blocking read() of the serial port -> DataPath -> CAN frames (sent at once)
//   control thread (the caller of run(), waiting on epoll):
//     CAN fd    --EPOLLIN-->  SYNC frames (mode "sync"), bus-off error frames
//     signalfd  --EPOLLIN-->  SIGHUP: reload the model file; SIGTERM / SIGINT: stop
//     mailbox   --EPOLLIN-->  settings and commands from the Modbus thread
//     timerfd   --EPOLLIN-->  aux and heartbeat frames, gyro timeout, fault hold, CAN retries,
//                             recorder flush (every second)
//
// Cost per gyro frame (README, "Gateway end to end"): one read() and the sends, nothing else:
// the serial port blocks in read() until the first byte of a frame arrives (VMIN 0, VTIME 1,
// so that the thread looks at the stop request every 100 ms), the mutex is uncontended (the
// control thread wakes about 20 times a second), and the clock is read only when asked for the
// processing time (GatewayOptions) or for a recording (the arrival time of each read). This is
// the system-call sequence of bench/minimal_relay, the reference of the latency benchmark.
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
// - No valid gyro frame while the port is open: kGyroTimeout, raised 200 to 250 ms after the
//   last good sample (the control thread looks at the sample count every 50 ms).
//
// Threads: run() runs the control thread on the calling thread and starts and joins the serial
// thread (GatewayOptions::realtime_priority applies to the serial thread only). snapshot()
// may be read from any thread at any time (Seqlock, written by both threads under the mutex);
// everything else belongs to the run() threads as the members below say.
// Ownership: the Gateway owns every handle it opens (move-only RAII members); it is neither
// copyable nor movable (readers hold references to its snapshot), hence created on the heap.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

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
#include "base/expected.hpp"

namespace gyrogate::gateway {

struct GatewayOptions {
  // Record processing_time() for every serial read: two clock reads per read (on a real kernel a
  // vDSO call of some 20 ns each; inside User-Mode Linux a system call of some 65 us each).
  bool measure_processing_time = false;
  // > 0: the serial thread asks for SCHED_FIFO at this priority (1..99) when it starts; refused
  // (no CAP_SYS_NICE / RLIMIT_RTPRIO) it logs a warning and runs with the normal policy. The
  // control thread and the Modbus thread keep the normal policy, so that neither can delay the
  // serial-to-CAN path.
  int realtime_priority = 0;
};

class Gateway final : private DataPathOutput {
 public:
  using Clock = std::chrono::steady_clock;

  // No valid gyro frame for this long while the port is open raises kGyroTimeout.
  static constexpr std::chrono::milliseconds kGyroTimeout{200};
  static constexpr std::chrono::milliseconds kCanRetryPeriod{1000};
  static constexpr std::chrono::milliseconds kRecorderFlushPeriod{1000};
  // How often the control thread looks whether samples still arrive (for kGyroTimeout).
  static constexpr std::chrono::milliseconds kProgressCheckPeriod{50};
  // The serial thread's longest wait in read(): how soon it sees a stop request.
  static constexpr std::uint8_t kSerialReadTimeout_ds = 1;
  // At SIGTERM / SIGINT the bytes already received are processed for at most this long.
  static constexpr std::chrono::milliseconds kShutdownDrainLimit{500};

  // Validates the settings, builds the data path, loads the model (a model that fails to load
  // is not fatal: see above), opens the recorder (fatal when it cannot be created: the user
  // asked for a recording). The devices are opened by run(). `signals` must watch SIGTERM,
  // SIGINT and SIGHUP.
  [[nodiscard]] static Expected<std::unique_ptr<Gateway>> create(const config::Settings& settings,
                                                                 SignalFd signals,
                                                                 GatewayOptions options = {});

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
  // the recorder is flushed first) or until epoll itself fails (the Error). Call once.
  [[nodiscard]] Status run();

  // The gateway's own processing time per serial read that produced samples: from read()
  // returning to the last CAN send of those samples returning (steady clock). Empty unless
  // GatewayOptions::measure_processing_time. Belongs to the serial thread: read it after run()
  // returned.
  [[nodiscard]] const LatencyHistogram& processing_time() const { return processing_; }

  // Latest values and counters; safe from any thread.
  [[nodiscard]] GatewaySnapshot snapshot() const { return snapshot_.load(); }

 private:
  using Lock = std::lock_guard<std::mutex>;

  Gateway(const config::Settings& settings, GatewayOptions options, DataPath path, SignalFd signals,
          Epoll epoll, TimerFd timer, ReconnectBackoff backoff);

  // DataPathOutput (called with mutex_ held, from either thread)
  void send_frame(const protocol::CanFrameBytes& frame) override;
  void on_sample(const CompensatedSample& sample) override;

  // --- serial thread ---
  void serial_loop();
  void apply_realtime_priority() const;
  void try_open_serial();
  void close_serial(const std::string& why);
  // Feeds one read's bytes to the data path; `read_done` is the clock after the read (epoch
  // when neither the processing time nor a recording needs it).
  void process_bytes(std::span<const std::uint8_t> bytes, Clock::time_point read_done);
  // Waits until the next reopen attempt is due or a stop is requested; false: stop.
  [[nodiscard]] bool wait_for_serial_retry();
  void request_serial_stop();
  void join_serial_thread();

  // --- control thread (mutex_ held unless said otherwise) ---
  void load_model(bool at_start);
  void try_open_can(Clock::time_point now);
  void read_can(Clock::time_point now);
  void handle_signals();
  void on_timers(Clock::time_point now);
  void check_gyro_progress(Clock::time_point now);
  [[nodiscard]] Clock::time_point next_deadline(Clock::time_point now) const;
  void apply_control(Clock::time_point now);
  void apply_settings(const config::Settings& settings, Clock::time_point now);
  // Arms the timerfd for the next deadline unless it already fires no later; the epoll timeout
  // (0: do not wait, -1: no timeout of epoll's own).
  [[nodiscard]] std::chrono::nanoseconds arm_deadline(Clock::time_point now);

  // --- either thread, mutex_ held ---
  void reset_counters();
  // Raises kGyroFrameErrors when the decoder counted new lost or damaged frames.
  void note_frame_errors();
  void emit_fault(const std::optional<protocol::CanErrorValues>& values);
  void publish_snapshot();

  // Constant after create().
  const GatewayOptions options_;
  const SerialOptions serial_options_;
  const Clock::time_point started_;

  // Shared, guarded by mutex_.
  std::mutex mutex_;
  config::Settings settings_;
  DataPath path_;
  ModelStore models_;
  FaultMonitor faults_;
  std::optional<Recorder> recorder_;  // set by create() only
  std::optional<CanSocket> can_;
  Seqlock<GatewaySnapshot> snapshot_;
  Clock::time_point pass_time_{};  // the serial thread's read_done, for on_sample
  bool serial_open_ = false;
  bool can_down_ = false;
  std::uint32_t uptime_s_ = 0;      // updated by the control thread
  std::uint64_t damaged_seen_ = 0;  // lost + damaged frames already reported as a fault
  std::uint64_t samples_ = 0;
  std::uint64_t can_sent_ = 0;
  std::uint64_t can_dropped_ = 0;
  std::uint64_t serial_opens_ = 0;
  std::uint64_t serial_losses_ = 0;
  std::uint64_t sync_frames_ = 0;
  std::uint32_t model_rejections_ = 0;

  // Serial thread only.
  std::thread serial_thread_;
  std::optional<SerialPort> serial_;
  ReconnectBackoff backoff_;
  Clock::time_point serial_retry_at_{};
  bool serial_failure_logged_ = false;
  LatencyHistogram processing_;

  // The stop request to the serial thread (its backoff wait sleeps on the condition variable).
  std::mutex stop_mutex_;
  std::condition_variable stop_cv_;
  std::atomic<bool> stopping_{false};

  // Control thread only.
  SignalFd signals_;
  Epoll epoll_;
  TimerFd timer_;
  std::optional<Clock::time_point> timer_at_;  // when the armed timerfd fires (none: disarmed)
  ControlMailbox* control_ = nullptr;
  Clock::time_point can_retry_at_{};
  Clock::time_point next_aux_{};
  Clock::time_point next_heartbeat_{};
  Clock::time_point next_flush_{};
  Clock::time_point next_progress_check_{};
  Clock::time_point last_progress_{};  // when the sample or open count was last seen to move
  std::uint64_t progress_seen_ = 0;    // samples_ + serial_opens_ at that time
  bool stop_ = false;
  bool can_failure_logged_ = false;
};

}  // namespace gyrogate::gateway
