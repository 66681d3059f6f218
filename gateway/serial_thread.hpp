// The gateway's serial thread: the gyro's serial port and the data path, the real-time half of
// the gateway (gateway/gateway.hpp has the whole picture).
//
//   poll() over the serial port and the NMT / SYNC socket (a wait of at most 100 ms, so that it
//   sees a stop request):
//     NMT / SYNC socket (kernel filters: id 0x000, and the SYNC id in mode "sync"; at most
//       kListenFramesPerWake frames a wake-up, non-blocking): an NMT command to this node is
//       obeyed for the PDOs at once (a stop: no rate frame of a later read) and forwarded to the
//       control thread; a SYNC is answered here with the frame set of the latest sample (every
//       can.sync_every-th, in operational only)
//     serial port: read() -> DataPath -> rate frames (sent at once) -> links.serial_state
//   port closed: poll() over serial_wake and the NMT / SYNC socket until the next reopen attempt
//   (ReconnectBackoff: 50 ms doubling to 1 s), logged once per loss.
//
// Contract:
// - Owns the data path (DataPath, decoder, compensators), the serial port, its NMT / SYNC socket
//   (a unique_ptr that a replacing command carries back to the control thread to be closed
//   there) and its reference to the sending socket (shared with the control thread).
// - Talks to the control thread only through ThreadLinks (which must outlive it): it never waits
//   for it, allocates nothing and frees nothing on the data path (commands are applied with
//   swaps; what they replaced goes back).
// - start() runs the loop on a thread of its own; join() asks it to stop (what the gyro already
//   sent is processed, for at most kShutdownDrainLimit) and joins it (the destructor too).
//   Before start() and after join() the calling thread (the control thread) may call the
//   members marked so, and nothing else runs them.
// - Its log lines: the port opened, lost, failing to open (once per loss), the real-time
//   priority.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <thread>

#include "gateway/can_socket.hpp"
#include "gateway/data_path.hpp"
#include "gateway/latency_histogram.hpp"
#include "gateway/path_handover.hpp"
#include "gateway/reconnect.hpp"
#include "gateway/record_writer.hpp"
#include "gateway/serial_port.hpp"
#include "gateway/thread_links.hpp"
#include "protocol/frame_preset_detector.hpp"

namespace gyrogate::gateway {

struct SerialThreadOptions {
  SerialOptions port;  // its read_timeout_ds is also the longest wait in poll()
  // Record the processing time of every read (see Gateway::processing_time()).
  bool measure_processing_time = false;
  // > 0: SCHED_FIFO at this priority when the thread starts (refused: a warning, normal policy).
  int realtime_priority = 0;
};

class SerialThread final : private DataPathOutput {
 public:
  using Clock = std::chrono::steady_clock;

  // At SIGTERM / SIGINT the bytes already received are processed for at most this long.
  static constexpr std::chrono::milliseconds kShutdownDrainLimit{500};
  // Frames taken from the NMT / SYNC socket per wake-up at most (bounded work between two reads
  // of the gyro; the rest waits for the next turn).
  static constexpr int kListenFramesPerWake = 16;
  // A read of more bytes than this (a backlog) is processed in slices of this size, with a look
  // at the NMT / SYNC socket between two (about 14 STIM300 frames, 1-2 ms of sends in UML).
  static constexpr std::size_t kListenCheckBytes = 256;

  SerialThread(SerialThreadOptions options, DataPath path, ReconnectBackoff backoff,
               ThreadLinks& links);
  SerialThread(const SerialThread&) = delete;
  SerialThread& operator=(const SerialThread&) = delete;
  ~SerialThread() override;

  // Before start(): each raw sample goes to `recorder` (null: none; it must outlive the thread).
  void set_recorder(RecordWriter* recorder) { recorder_ = recorder; }
  // Starts the thread; the port is opened at once.
  void start();
  // Stop request and join (nothing when not running).
  void join();

  // --- before start() / after join() only (the calling thread) ---
  // Applies the commands that arrived.
  void apply_commands();
  void apply_command(PathCommand& c);
  void publish_state();
  [[nodiscard]] const DataPath& path() const { return path_; }
  [[nodiscard]] std::uint64_t samples() const { return samples_; }
  [[nodiscard]] const LatencyHistogram& processing_time() const { return processing_; }

 private:
  // DataPathOutput of the DataPath (no call into the DataPath).
  void send_frame(const protocol::CanFrameBytes& frame) override;
  // A rate frame and its z frame: one sendmmsg() (CanOutput::send_batch).
  void send_frames(std::span<const protocol::CanFrameBytes> frames) override;
  void on_sample(const CompensatedSample& sample) override;

  void loop();
  void apply_realtime_priority() const;
  void try_open_serial();
  void close_serial(const std::string& why);
  // Feeds one read's bytes to the data path; `read_done` is the clock after the read (epoch
  // when neither the processing time nor a recording needs it).
  // `end_of_read`: the last (or only) slice of the read (the processing time is recorded then,
  // for the samples since read_samples_before_).
  void process_bytes(std::span<const std::uint8_t> bytes, Clock::time_point read_done,
                     bool end_of_read = true);
  // Up to kListenFramesPerWake frames of the NMT / SYNC socket (non-blocking): NMT commands to
  // this node obeyed for the PDOs at once and forwarded to the control thread, SYNC answered.
  // True when a frame was taken.
  bool read_listen();
  void on_nmt_frame(std::span<const std::uint8_t> payload);
  void on_sync_frame();
  // Whether PDOs may go out now: what the control thread published (links.nmt_published) once it
  // took every command this thread forwarded, and meanwhile what the last of them allows (only
  // "start" lets PDOs out at once; after a reset they wait for the control thread's boot-up).
  [[nodiscard]] bool pdo_gate() const;
  // Waits until the next reopen attempt is due, a command arrives or a stop is requested, and
  // meanwhile obeys NMT and SYNC (read_listen); false: stop.
  [[nodiscard]] bool wait_for_serial_retry();
  void notify_control() { links_.notify_control(); }

  const SerialThreadOptions options_;
  ThreadLinks& links_;
  RecordWriter* recorder_ = nullptr;  // push() only
  std::thread thread_;
  DataPath path_;
  protocol::FramePresetDetector preset_detector_;  // fed the reads that gave no sample
  std::shared_ptr<CanSocket> can_;
  std::unique_ptr<CanSocket> listen_can_;  // NMT and SYNC only (kernel filters)
  ListenConfig listen_;
  std::uint64_t nmt_forwarded_ = 0;  // NMT commands pushed to links_.nmt_to_control
  bool nmt_fast_pdo_ = false;        // nmt_command_allows_pdo of the last of them
  std::uint64_t sync_frames_ = 0;
  std::uint32_t syncs_since_answer_ = 0;  // SYNCs counted towards can.sync_every
  std::optional<SerialPort> serial_;
  ReconnectBackoff backoff_;
  Clock::time_point serial_retry_at_{};
  Clock::time_point pass_time_{};  // the current read's read_done, for on_sample
  bool serial_failure_logged_ = false;
  bool serial_open_ = false;
  std::uint64_t samples_ = 0;
  std::uint64_t read_samples_before_ = 0;  // samples_ when the current read returned
  std::uint64_t serial_opens_ = 0;
  std::uint64_t serial_losses_ = 0;
  std::uint64_t serial_open_failures_ = 0;
  std::uint64_t errors_notified_ = 0;
  bool gyro_ok_notified_ = true;
  LatencyHistogram processing_;
};

}  // namespace gyrogate::gateway
