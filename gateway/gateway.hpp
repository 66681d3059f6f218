// The gateway daemon: a serial gyro's samples to CANopen frames (and Modbus), on two threads
// that share no lock (plus a recording writer; the Modbus server runs a thread of its own,
// gateway/modbus_server.hpp, and talks to this class through snapshot() and a ControlMailbox).
//
//   serial thread (SerialThread, gateway/serial_thread.hpp; owns the data path: DataPath,
//   decoder, compensators, the serial port, and its NMT / SYNC socket):
//     poll() over the serial port and the NMT / SYNC socket:
//       NMT / SYNC socket (kernel filters: id 0x000, and the SYNC id in mode "sync"): an NMT
//         command to this node is obeyed for the PDOs at once (a stop: no rate frame of a later
//         read) and forwarded to the control thread; a SYNC is answered here with the frame set
//         of the latest sample (every can.sync_every-th, in operational only)
//       serial port: read() -> DataPath -> rate frames (sent at once) -> its Seqlock
//         (GatewaySerialState: latest sample, status bits, decoder, serial and SYNC counters)
//   control thread (the caller of run(), waiting on epoll; owns the settings, the model store,
//   the fault list, the CanopenNode (the one owner of the NMT state), the CAN sockets' lifetime
//   and every log line about the data path):
//     NMT queue (checked every pass; the wake fd wakes it): the commands the serial thread
//                             obeyed, in order, through the CanopenNode (state, heartbeat byte,
//                             resets and their boot-up, EMCY held while stopped, the log line)
//     CAN fd    --EPOLLIN-->  this node's SDO requests (answered by the CanopenNode; a
//                             download applied to the settings), bus-off error frames
//     signalfd  --EPOLLIN-->  SIGHUP: reload the model file; SIGTERM / SIGINT: stop
//     mailbox   --EPOLLIN-->  settings and commands from the Modbus thread
//     wake fd   --EPOLLIN-->  the serial thread saw something for the fault list (new frame
//                             errors, gyro status, a dropped CAN frame, port opened or lost,
//                             an NMT command)
//     timerfd   --EPOLLIN-->  aux and heartbeat frames, gyro timeout, fault hold, CAN retries,
//                             the end of a bias capture, the systemd watchdog, the rate-limited
//                             reports (CAN send errors, recording drops)
//   recording writer (RecordWriter, record mode only): formats and writes the CSV, flushes.
//
// Where each part lives (one concept a file):
//   gateway.cpp                 create(), run()'s loop, settings applied while running,
//                               counters reset, model reload, snapshot()
//   serial_thread.*             the serial thread
//   thread_links.hpp            everything the two threads share (lock-free), who writes what
//   path_handover.*             data-path changes control -> serial and the replaced objects back
//   can_output.*                the counted CAN sends of both threads on one socket
//   gateway_can.cpp             the CAN interface: its two sockets, retries, bus budget, bus-off
//   gateway_canopen.cpp         the CanopenNode's wiring: NMT taken, SDO checked and applied,
//                               resets and a pending node id, the PDO value objects
//   sdo_settings.*              which SDO object changes which setting (pure)
//   gateway_faults.cpp          the fault list, EMCY frames, what the serial thread saw
//   gateway_timers.cpp          deadlines, aux and heartbeat frames, READY=1 / WATCHDOG=1
//   gateway_bias_capture.cpp    the bias capture's start, end and evaluation
//   settings_adapters.*         settings -> serial port, data path, CANopen node options (pure)
//   model_loading.*             a loaded store's models and what is logged about them (pure)
//
// What is handed over how (nothing the serial thread does can wait for another thread;
// gateway/thread_links.hpp lists each link with its writer and readers):
// - control -> serial: a PathCommand (new DataPathOptions, new models, the "model rejected"
//   bit, a counter reset, new CAN sockets, the NMT / SYNC listening, a bias capture's start or
//   stop) prepared completely on the control thread (the model file read, parsed and validated,
//   the options checked, the sockets opened), handed over lock-free (gateway/path_handover.hpp,
//   kCommandSlots in flight at most; a newer change waits merged meanwhile) and applied by the
//   serial thread between two reads with swaps only (no allocation, no free); the replaced
//   objects come back and are destroyed on the control thread (an old model file is freed
//   there). While the serial port is closed the serial thread waits in poll() on its wake-up
//   eventfd (a push and the stop request signal it) and its NMT / SYNC socket, until the next
//   reopen attempt.
// - serial -> control: counters and the latest state through the serial Seqlock; CAN counters,
//   "CAN down" and the last send error through atomics (gateway/can_output.hpp); a wake-up
//   through an eventfd, written only when none is pending (at most once per control pass, never
//   per frame while the control thread is behind).
// - control -> serial, immediate: "any fault active" (OR-ed into the status bits before each
//   read's processing) and "gyro timeout active" (the first sample after a timeout wakes the
//   control thread, which clears the fault).
// - serial -> recording writer: each raw sample through RecordWriter::push (bounded queue;
//   full: dropped and counted, never waited for).
// - CAN frames: both threads send on one socket (the kernel serialises them; CanSocket holds no
//   user-space state). Rate frames (every mode) and SYNC answers come from the serial thread;
//   aux (outside mode sync), heartbeat, SDO answers, boot-up and EMCY frames from the control
//   thread, encoded from the latest GatewaySerialState. The numbering of rate frames is one
//   RateFrameSequence (atomics). The serial thread receives on a socket of its own (NMT and
//   SYNC only; opened by the control thread with the sending socket, handed over in the same
//   PathCommand, destroyed on the control thread), so that NMT and SYNC wake the real-time
//   thread directly (issue 24: handed over through the control thread, a loaded box obeyed them
//   late); the control thread's socket receives neither.
// - NMT, serial -> control: each NMT command to this node goes through a lock-free queue
//   (kNmtForwardSlots; full: dropped, counted, logged) with a wake-up; the control thread's
//   CanopenNode applies it. control -> serial: one atomic word (commands taken, PDOs allowed);
//   the serial thread follows it once the control thread has taken every command it forwarded,
//   and meanwhile what its last command allows (only "start" lets PDOs out at once; after a
//   reset they wait for the control thread's boot-up). So a stop stops the rate frames at the
//   serial thread's next wake-up, whatever the control thread is doing.
// - Faults: the control thread keeps the FaultMonitor and sends every EMCY frame; the serial
//   thread sets the fault bit itself for what it sees (DataPathOptions::fault_bit_from_path: the
//   frame after a gap, a bad gyro status), so a rate frame never waits for the control thread.
//   The EMCY frame of a new fault follows within the control thread's wake-up.
// - snapshot() merges the two Seqlocks (each has one writer: the serial part the serial thread,
//   the control part the control thread; after run() joined the serial thread, the control thread
//   writes both) and the atomics.
//
// Cost per gyro frame (docs/performance.md): one poll(), one read() and the sends, nothing else:
// the thread waits in poll() (at most 100 ms, so that it looks at the stop request) until bytes
// or an NMT / SYNC frame arrive; per read one empty-queue check, the Seqlock store, and the clock
// only when asked for the processing time (GatewayOptions), for a recording (the arrival time
// of each read) or for an inhibit time. The poll() is what obeying NMT and SYNC on this thread
// costs (one system call per read more than bench/minimal_relay, the reference of the latency
// benchmark; the system calls of bench/minimal_node, the reference of the NMT / SYNC benchmark).
//
// Devices that fail are retried, never fatal:
// - The serial device missing or gone (unplugged adapter): logged once per loss (by the serial
//   thread, which then has no frame to process), fault kGyroDeviceLost (error frame), reopened
//   with ReconnectBackoff (50 ms doubling to 1 s), and the stream resumes by itself.
// - The CAN interface missing at start, or going down after it was open (a send or receive
//   reports ENETDOWN): retried every second (missing) or used again as soon as a send succeeds
//   (down); frames meanwhile are dropped and counted; the fault kCanRecoveredBusOff (0x8140) is
//   active at once (Modbus fault_code and status bits "fault" and "CAN down"), and its EMCY goes
//   out when the interface is back, followed by its clearing. A full queue (ENOBUFS / EAGAIN),
//   an interface that is down, or a bus-off drop the frame and count it (fault kCanOverrun,
//   held for a second after the last drop); the serial path never waits for
//   CAN. Send errors are logged by the control thread, at most kCanErrorLogsPerSecond lines a
//   second (LogThrottle), with the number suppressed.
// - A model file that fails to load at start or on SIGHUP: logged with the reason, status bit
//   "model rejected" and fault kModelRejected; the previous model (or bypass) stays in use.
//   A reload that is slow (a file on a slow or stuck file system) holds up the control thread
//   only: the serial thread goes on with the previous model.
// - No valid gyro frame while the port is open: kGyroTimeout, raised 200 to 250 ms after the
//   last good sample (the control thread looks at the sample count every 50 ms).
//
// CANopen (the control thread's CanopenNode, gateway/canopen_node.hpp; NMT commands as the
// serial thread forwards them; docs/configuration.md, "CANopen NMT and SDO"):
// - SDO writes change the settings and apply at once (not saved; gateway/sdo_settings.hpp):
//   0x1017, 0x1800 / 0x1802 sub 2 (1-240: mode sync, can.sync_every; 0xFE / 0xFF: the other
//   modes) and sub 3 (inhibit time), 0x1801 sub 5 (aux period), 0x1005 (can.sync_id), 0x1014
//   (can.error_id), 0x2100 (bias capture). 0x1010 "save" writes the running settings (with a
//   pending node id) to the settings file with config::save_settings_file (atomic, as the Modbus
//   save), before the answer, so that a failure is the abort 0x08000020. 0x1011 "load" sets what
//   SDO may change back to the defaults, at once (a later "save" stores them).
// - Every EMCY sent goes into 0x1003. SYNCs are answered (by the serial thread) every
//   can.sync_every-th while operational (the count restarts when the settings change).
// - A new can.node_id (Modbus holding register 32) is pending until an NMT reset node / reset
//   communication or the Modbus restart command; then the node, the ids at their defaults and
//   the CAN socket's filters move to it (and the boot-up goes out with the new heartbeat id).
// - At start, one warning per [identity] value still at its "not set" default.
//
// Bias capture (Modbus command or SDO 0x2100; gateway/bias_capture.hpp): the control thread
// starts it with a command, the serial thread's DataPath sums the published rates, the control
// thread ends it after model.bias_capture_s, evaluates the sums, applies the trims (and saves
// them when asked).
//
// Threads: run() runs the control thread on the calling thread and starts and joins the serial
// thread and the recording writer (GatewayOptions::realtime_priority applies to the serial
// thread, realtime_priority - 1 to the control thread). snapshot() may be read from any thread at
// any time; everything else belongs to the run() threads as the members below say. Ownership: the
// Gateway owns every handle it opens (move-only RAII members; the CAN socket is shared by the two
// threads through shared_ptr and closed on the control thread; the serial thread's NMT / SYNC
// socket is its alone while in use, a unique_ptr that a replacing command carries back to the
// control thread to be closed there); it is neither copyable nor movable
// (readers hold references to its snapshot), hence created on the heap.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <thread>

#include "base/expected.hpp"
#include "config/can_bus_budget.hpp"
#include "config/settings.hpp"
#include "gateway/can_socket.hpp"
#include "gateway/canopen_node.hpp"
#include "gateway/control_mailbox.hpp"
#include "gateway/data_path.hpp"
#include "gateway/fault_monitor.hpp"
#include "gateway/gateway_snapshot.hpp"
#include "gateway/latency_histogram.hpp"
#include "gateway/log_throttle.hpp"
#include "gateway/model_store.hpp"
#include "gateway/path_handover.hpp"
#include "gateway/reconnect.hpp"
#include "gateway/record_writer.hpp"
#include "gateway/recorder.hpp"
#include "gateway/seqlock.hpp"
#include "gateway/serial_port.hpp"
#include "gateway/serial_thread.hpp"
#include "gateway/spsc_queue.hpp"
#include "gateway/thread_links.hpp"
#include "gateway/watchdog_feed.hpp"
#include "posix/epoll.hpp"
#include "posix/signal_fd.hpp"
#include "posix/systemd_notify.hpp"
#include "posix/timer_fd.hpp"
#include "protocol/frame_preset_detector.hpp"

namespace gyrogate::gateway {

struct GatewayOptions {
  // The settings file a bias capture with "save" writes (empty: saving fails, result 7).
  std::string config_path;
  // Record processing_time() for every serial read: two clock reads per read (on a real kernel a
  // vDSO call of some 20 ns each; inside User-Mode Linux a system call of some 65 us each).
  bool measure_processing_time = false;
  // > 0: the serial thread asks for SCHED_FIFO at this priority (1..99) when it starts; refused
  // (no CAP_SYS_NICE / RLIMIT_RTPRIO) it logs a warning and runs with the normal policy. NMT
  // commands (for the PDOs) and SYNC frames are obeyed by that thread, within its wake-up however
  // loaded the box is (issue 24). With a priority of 2 or more the control thread (run()'s
  // caller) asks for SCHED_FIFO one below, once it has started the serial thread and the
  // recording writer (which keep their own policies): SDO answers, the heartbeat and the NMT
  // state's other effects then come on time too, and the serial thread still preempts it. The
  // Modbus thread and the recording writer keep the normal policy. The control thread's slow work
  // (a model reload, a settings save) then runs at that priority too; it is bounded, and the
  // kernel's real-time throttling (sched_rt_runtime_us) leaves the rest of the box 5 % of each
  // second.
  int realtime_priority = 0;
  // When the program started (main's first line); the boot-up's log line says how long after it
  // the boot-up message went out. Default: when the Gateway is created.
  std::optional<std::chrono::steady_clock::time_point> program_start;
  // The service manager's notification socket (posix/systemd_notify.hpp; owned by the caller,
  // outlives run(); null or disabled: nothing is sent). run() sends READY=1 once the serial
  // thread runs and the CAN interface was tried, STOPPING=1 at shutdown, and with a watchdog
  // WATCHDOG=1 every half WatchdogSec= while the serial thread's loop turns (WatchdogFeed).
  const posix::SystemdNotifier* notifier = nullptr;
};

// The control thread's part of the snapshot.
struct GatewayControlState {
  std::uint16_t fault_code = 0;
  std::uint32_t fault_events = 0;
  bool fault_active = false;
  std::uint32_t model_generation = 0;
  std::uint32_t model_rejections = 0;
  std::uint32_t uptime_s = 0;
  bool can_open = false;
  std::array<char, 48> model_identity{};
  std::uint8_t nmt_state = protocol::kCanNmtPreOperational;
  bool can_down = false;
  bool bias_running = false;
  BiasEstimate bias;
  std::uint32_t config_generation = 0;
  double bias_trim_x_dps = 0.0, bias_trim_y_dps = 0.0, bias_trim_z_dps = 0.0;
  std::uint32_t heartbeat_period_ms = 1000;
  bool sync_mode = false;
  std::uint32_t sync_every = 1;
  std::uint32_t inhibit_time_100us = 0;
  std::uint32_t aux_period_ms = 100;
  std::uint32_t bias_capture_duration_s = 5;
  std::uint32_t sync_id = 0x080;
  std::uint32_t error_id = 0x081;
  std::uint16_t can_bus_load_permille = 0;
  double can_frames_per_s = 0.0;
  std::uint32_t can_bitrate_bps = 0;
};

class Gateway final {
 public:
  using Clock = std::chrono::steady_clock;

  // No valid gyro frame for this long while the port is open raises kGyroTimeout.
  static constexpr std::chrono::milliseconds kGyroTimeout{200};
  static constexpr std::chrono::milliseconds kCanRetryPeriod{1000};
  // How often the control thread looks whether samples still arrive (for kGyroTimeout).
  static constexpr std::chrono::milliseconds kProgressCheckPeriod{50};
  // While no valid frame arrives and the skipped bytes hold another preset's frames, the hint
  // naming that preset is logged at once and then at most this often.
  static constexpr std::chrono::seconds kPresetHintPeriod{30};
  // The serial thread's longest wait in poll() / read(): how soon it sees a stop request.
  static constexpr std::uint8_t kSerialReadTimeout_ds = 1;
  // At SIGTERM / SIGINT the bytes already received are processed for at most this long.
  static constexpr std::chrono::milliseconds kShutdownDrainLimit =
      SerialThread::kShutdownDrainLimit;
  // Prepared data-path changes in flight to the serial thread at most.
  static constexpr std::size_t kCommandSlots = 8;
  // NMT commands the serial thread obeyed and the control thread has not taken yet, at most
  // (more are dropped whole, counted and logged: a master would have to send this many within
  // one wake-up of the control thread).
  static constexpr std::size_t kNmtForwardSlots = 64;
  // Frames the serial thread takes from its NMT / SYNC socket per wake-up at most (bounded work
  // between two reads of the gyro; the rest waits for the next turn).
  static constexpr int kListenFramesPerWake = SerialThread::kListenFramesPerWake;
  // A read of more bytes than this (a backlog) is processed in slices of this size, with a look
  // at the NMT / SYNC socket between two (about 14 STIM300 frames, 1-2 ms of sends in UML).
  static constexpr std::size_t kListenCheckBytes = SerialThread::kListenCheckBytes;
  // Rate-limited reports: lines a second (and burst).
  static constexpr double kCanErrorLogsPerSecond = 2.0;
  static constexpr double kRecordDropLogsPerSecond = 1.0;
  static constexpr double kQueueFullLogsPerSecond = 1.0;

  // Validates the settings, evaluates the CAN bus budget (config/can_bus_budget.hpp: the
  // interface's bit rate asked of the kernel, logged; above 90 % an Error unless
  // can.allow_bus_load_over_90_percent), builds the data path, loads the model (a model that fails
  // to load is not fatal: see above), opens the recorder (fatal when it cannot be created: the user
  // asked for a recording). The devices are opened by run(). `signals` must watch SIGTERM,
  // SIGINT and SIGHUP.
  [[nodiscard]] static Expected<std::unique_ptr<Gateway>> create(const config::Settings& settings,
                                                                 posix::SignalFd signals,
                                                                 GatewayOptions options = {});

  Gateway(const Gateway&) = delete;
  Gateway& operator=(const Gateway&) = delete;
  ~Gateway();

  // Requests from the Modbus thread arrive here (call before run(); the mailbox must outlive
  // run()). New settings are applied between two serial reads: the data path is reconfigured
  // (mode, decimation, compensation, bias trims, CAN ids), the aux and heartbeat periods change,
  // and the CAN socket is reopened when its filter or kind changes (mode sync, sync id, FD,
  // interface); new settings whose bus budget is above 90 % are refused as a whole (logged), and
  // the budget of accepted ones is logged. Settings that need a restart (serial line, frame format)
  // are logged and kept as they were.
  [[nodiscard]] Status attach_control(ControlMailbox& mailbox);

  // Runs until SIGTERM or SIGINT (Done; the bytes already in the serial buffer are processed,
  // the recording queue is drained and the file flushed first) or until epoll itself fails (the
  // Error). Call once.
  [[nodiscard]] Status run();

  // The gateway's own processing time per serial read that produced samples: from read()
  // returning to the last CAN send of those samples returning (steady clock). Empty unless
  // GatewayOptions::measure_processing_time. Belongs to the serial thread: read it after run()
  // returned.
  [[nodiscard]] const LatencyHistogram& processing_time() const {
    return serial_.processing_time();
  }

  // Latest values and counters; safe from any thread.
  [[nodiscard]] GatewaySnapshot snapshot() const;

 private:
  using SerialState = GatewaySerialState;
  using ControlState = GatewayControlState;

  // The control thread's epoll tags (epoll_event::data.u64).
  static constexpr std::uint64_t kTagCan = 2;
  static constexpr std::uint64_t kTagSignals = 3;
  static constexpr std::uint64_t kTagControl = 4;
  static constexpr std::uint64_t kTagTimer = 5;
  static constexpr std::uint64_t kTagWake = 6;

  // The control thread's frames (aux, heartbeat, SDO answers, boot-up, EMCY) to the CAN socket.
  class ControlFrames final : public DataPathOutput {
   public:
    explicit ControlFrames(Gateway& g) : g_(g) {}
    void send_frame(const protocol::CanFrameBytes& frame) override;
    void on_sample(const CompensatedSample&) override {}

   private:
    Gateway& g_;
  };

  Gateway(const config::Settings& settings, GatewayOptions options, DataPath path,
          posix::SignalFd signals, posix::Epoll epoll, posix::TimerFd timer,
          ReconnectBackoff backoff, posix::EventFd wake, posix::EventFd serial_wake);

  // The control thread's SCHED_FIFO at realtime_priority - 1 (see GatewayOptions).
  void apply_control_priority() const;

  // --- control thread ---
  // The command being prepared for the serial thread (PathHandover::pending()).
  PathCommand& pending() { return links_.commands.pending(); }
  // Sends it when a slot is free, and wakes the serial thread if it waits with its port closed.
  void push_pending();
  void load_model(bool at_start);
  void try_open_can(Clock::time_point now);
  // The bus budget of `settings` with the kernel's bit rate of its interface (asked again when
  // `query` or the interface changed), logged unless refused.
  [[nodiscard]] config::BusBudget evaluate_budget(const config::Settings& settings, bool query);
  void close_can();
  void read_can(Clock::time_point now);
  // A received frame that is not SYNC or an error frame: NMT and SDO for the CANopen node.
  void on_canopen_frame(const canfd_frame& f, Clock::time_point now);
  void apply_sdo_write(const protocol::SdoWrite& w, Clock::time_point now);
  // 0 or the abort code. A store (0x1010 "save") is done here, so that a failed save is the
  // answer's abort (kOdAbortStore).
  [[nodiscard]] std::uint32_t check_sdo_write(const protocol::SdoWrite& w);
  // The settings an SDO write of 0x1005 / 0x1014 gives, or nullopt when they are refused.
  [[nodiscard]] std::optional<config::Settings> cob_id_settings(const protocol::SdoWrite& w) const;
  // An NMT reset node / communication happened (the node sent its boot-up): a pending node id
  // now applies to the settings, the data path and the CAN socket's filters.
  void on_canopen_reset(const CanopenEvent& e, Clock::time_point now);
  // The settings as they will be after the next reset: settings_ with the pending node id (what
  // is saved, and what SDO and bias capture changes start from).
  [[nodiscard]] config::Settings intended_settings() const;
  // Publishes the NMT state's PDO permission to the serial thread (nmt_published_) and sends the
  // EMCY held while stopped.
  void set_nmt_state_effects();
  // The NMT commands the serial thread obeyed, in order, through the CanopenNode.
  void take_nmt_commands(Clock::time_point now);
  // What a CanopenEvent asks for: its frames, a reset, an NMT state's effects, an SDO write.
  void apply_canopen_event(const CanopenEvent& e, Clock::time_point now);
  // The serial thread's ListenConfig for the running settings and node.
  [[nodiscard]] ListenConfig listen_config() const;
  // The PDO value objects (0x2000-0x2003) from the latest published state, for SDO reads.
  void refresh_pdo_values();
  // Bias capture (gateway/bias_capture.hpp): started here, summed by the serial thread, ended
  // and evaluated here.
  [[nodiscard]] bool start_bias_capture(bool save, Clock::time_point now);
  void check_bias_capture(Clock::time_point now);
  void handle_signals();
  void on_timers(Clock::time_point now);
  // READY=1 and the watchdog's start (GatewayOptions::notifier); WATCHDOG=1 when due.
  void notify_ready(Clock::time_point now);
  void feed_watchdog(Clock::time_point now);
  // Looks at what the serial thread published: faults to raise or clear, lines to log.
  void check_serial(Clock::time_point now);
  void check_gyro_progress(Clock::time_point now, const SerialState& s);
  [[nodiscard]] Clock::time_point next_deadline(Clock::time_point now) const;
  void apply_control(Clock::time_point now);
  // `apply_node_id`: a new can.node_id applies now (a reset); otherwise it is kept pending (the
  // node and the ids that follow its defaults stay) until the next reset.
  void apply_settings(const config::Settings& settings, Clock::time_point now,
                      bool apply_node_id = false);
  void reset_counters();
  // Sends the EMCY of a fault change (held while NMT stopped, sent when the node leaves it).
  void emit_fault(const std::optional<protocol::CanErrorValues>& values);
  // The CAN interface is usable again: the EMCY of 0x8140 and its clearing, if it was raised.
  void report_can_back();
  [[nodiscard]] std::uint8_t status_bits(const SerialState& s) const;
  void publish_control_state();
  // Arms the timerfd for the next deadline unless it already fires no later; the epoll timeout
  // (0: do not wait, -1: no timeout of epoll's own).
  [[nodiscard]] std::chrono::nanoseconds arm_deadline(Clock::time_point now);

  // Constant after create().
  const GatewayOptions options_;
  const Clock::time_point started_;
  std::shared_ptr<RateFrameSequence> sequence_;  // the DataPath's, shared with SYNC answers

  // Shared between the threads: lock-free only (gateway/thread_links.hpp).
  ThreadLinks links_;
  Seqlock<ControlState> control_state_;  // the control thread's part of the snapshot (its writer)
  std::unique_ptr<RecordWriter> recorder_;  // set by create() only; push() by the serial thread
  // The serial thread: the data path and the serial port (gateway/serial_thread.hpp).
  SerialThread serial_;

  // Control thread only.
  config::Settings settings_;
  DataPathOptions path_options_;  // what the serial thread's DataPath has or is about to get
  ModelStore models_;
  FaultMonitor faults_;
  std::shared_ptr<CanSocket> can_;
  ControlFrames control_frames_{*this};
  CanopenNode canopen_;
  bool booted_ = false;  // the boot-up frame went out
  std::uint32_t bias_id_ = 0;
  bool bias_running_ = false;   // started, not evaluated yet
  bool bias_stopping_ = false;  // the stop is on its way to the serial thread
  bool bias_save_ = false;
  Clock::time_point bias_started_{}, bias_end_{};
  BiasEstimate bias_last_;
  std::uint32_t config_generation_ = 0;
  posix::SignalFd signals_;
  posix::Epoll epoll_;
  posix::TimerFd timer_;
  std::optional<Clock::time_point> timer_at_;  // when the armed timerfd fires (none: disarmed)
  ControlMailbox* control_ = nullptr;
  Clock::time_point can_retry_at_{};
  Clock::time_point next_aux_{};
  Clock::time_point next_heartbeat_{};
  Clock::time_point next_progress_check_{};
  Clock::time_point last_progress_{};  // when the sample or open count was last seen to move
  std::uint64_t progress_seen_ = 0;    // samples + serial_opens at that time
  std::uint64_t samples_seen_ = 0;     // samples at the previous check
  std::uint64_t errors_seen_ = 0;      // frame errors already raised as kGyroFrameErrors
  std::uint64_t dropped_seen_ = 0;     // CAN drops already raised as kCanOverrun
  std::uint64_t send_errors_seen_ = 0;
  std::uint64_t nmt_handled_ = 0;           // forwarded NMT commands taken (see nmt_published_)
  std::uint64_t nmt_dropped_reported_ = 0;  // nmt_forward_dropped_ at the last log line
  std::uint64_t record_dropped_seen_ = 0;
  std::optional<std::uint8_t> pending_node_id_;  // applies at the next NMT reset / restart
  std::uint32_t model_rejections_ = 0;
  std::uint32_t uptime_s_ = 0;
  LogThrottle can_error_log_{kCanErrorLogsPerSecond, kCanErrorLogsPerSecond};
  LogThrottle record_drop_log_{kRecordDropLogsPerSecond, kRecordDropLogsPerSecond};
  LogThrottle queue_full_log_{kQueueFullLogsPerSecond, kQueueFullLogsPerSecond};
  std::uint64_t queue_full_reported_ = 0;  // can_queue_full_ at the last log line
  // The kernel's bit rates of budget_interface_ (none: it has none, or the query failed).
  std::optional<config::CanBitrates> kernel_bitrates_;
  std::string budget_interface_;
  config::BusBudget budget_;  // of settings_
  bool budget_query_failed_ = false;
  std::optional<WatchdogFeed> watchdog_;   // with a notifier that has a watchdog
  bool watchdog_withheld_logged_ = false;  // the kernel could not be asked (interface missing, ...)
  bool can_down_logged_ = false;
  std::string_view preset_hinted_;        // the preset the last hint named
  Clock::time_point next_preset_hint_{};  // no repeat of the same hint before this
  bool emcy_held_ = false;                // an EMCY was not sent because the node was stopped
  bool stop_ = false;
  bool can_failure_logged_ = false;
};

}  // namespace gyrogate::gateway
