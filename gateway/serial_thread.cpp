#include "gateway/serial_thread.hpp"

#include <linux/can.h>

#include <algorithm>
#include <cstring>
#include <utility>

#include <spdlog/spdlog.h>

#include "posix/ready_wait.hpp"
#include "posix/realtime_priority.hpp"
#include "protocol/canopen_nmt.hpp"

namespace gyrogate::gateway {

SerialThread::SerialThread(SerialThreadOptions options, DataPath path, ReconnectBackoff backoff,
                           ThreadLinks& links)
    : options_(std::move(options)),
      links_(links),
      path_(std::move(path)),
      preset_detector_(path_.options().frame),
      backoff_(backoff) {}

SerialThread::~SerialThread() { join(); }

void SerialThread::start() {
  thread_ = std::thread([this] { loop(); });
}

void SerialThread::join() {
  if (!thread_.joinable()) return;
  links_.stop_serial();
  thread_.join();
}

void SerialThread::apply_realtime_priority() const {
  const int priority = options_.realtime_priority;
  if (priority <= 0) return;
  if (const int e = posix::request_fifo_priority(priority); e != 0) {
    // Not fatal: the data path works with the normal policy, only its latency under load is
    // worse; stopping would take the gyro's rates off the bus for a deployment detail.
    spdlog::warn(
        "--realtime-priority {}: SCHED_FIFO refused ({}); running with the normal policy. "
        "It needs CAP_SYS_NICE or RLIMIT_RTPRIO >= {} (systemd: LimitRTPRIO={} and "
        "RestrictRealtime=no)",
        priority, std::strerror(e), priority, priority);
  } else {
    spdlog::info("serial-to-CAN thread runs with SCHED_FIFO priority {}", priority);
  }
}

void SerialThread::loop() {
  apply_realtime_priority();
  std::array<std::uint8_t, 4096> buffer;
  // The clock is read after a read only when something needs the time of the data.
  const bool stamp = options_.measure_processing_time || recorder_ != nullptr;
  // The inhibit time (a setting that may change while running) needs it too.
  const auto read_time = [this, stamp] {
    return stamp || path_.options().inhibit_time_us.count() > 0 ? Clock::now()
                                                                : Clock::time_point{};
  };
  while (!links_.serial_stop_requested()) {
    // One writer: a plain increment, no read-modify-write on the bus.
    links_.serial_progress.store(links_.serial_progress.load(std::memory_order_relaxed) + 1,
                                 std::memory_order_relaxed);
    apply_commands();
    if (!serial_) {
      if (!wait_for_serial_retry()) break;
      apply_commands();
      if (Clock::now() >= serial_retry_at_) try_open_serial();
      continue;
    }
    // One wait on the gyro's port and the NMT / SYNC socket (up to the read timeout, so that
    // a stop request is seen); NMT and SYNC first, so that a stop that came with a gyro frame
    // is obeyed before that frame, and SYNC is answered without waiting for the gyro.
    const int wait_ms = options_.port.read_timeout_ds * 100;
    const posix::Readiness ready =
        posix::wait_readable(serial_->fd(), listen_can_ ? listen_can_->fd() : -1, wait_ms);
    if (ready.second) {
      apply_commands();  // a new node id or socket first
      if (read_listen()) publish_state();
    }
    if (!ready.first) {                       // 100 ms without a byte, or only NMT / SYNC
      if (ready.ready == 0) publish_state();  // the commands applied meanwhile
      continue;
    }
    const ReadResult r = serial_->read(buffer);
    if (r.status == ReadStatus::kWouldBlock) {
      publish_state();
      continue;
    }
    if (r.status != ReadStatus::kData) {
      close_serial(r.message());
      continue;
    }
    // A backlog (the gyro's frames piled up while this thread could not run) is processed in
    // slices, with a look at the NMT / SYNC socket between them: a stop that arrives meanwhile
    // stops the rate frames of the rest of the read (one receive call per slice, only when a
    // read brought more than one slice).
    std::span<const std::uint8_t> rest(buffer.data(), r.bytes);
    const Clock::time_point read_done = read_time();
    read_samples_before_ = samples_;
    while (rest.size() > kListenCheckBytes && listen_can_) {
      process_bytes(rest.first(kListenCheckBytes), read_done, /*end_of_read=*/false);
      rest = rest.subspan(kListenCheckBytes);
      if (read_listen()) publish_state();
    }
    process_bytes(rest, read_done);
  }
  // Shutdown: what the gyro already sent is processed. Read while bytes are there at once
  // (poll() without waiting, which on a tty also moves what the driver still holds in its flip
  // buffer), for at most kShutdownDrainLimit: a gyro that keeps sending must not hold the stop
  // (it sends again within a frame period, so a blocking read would never time out).
  const Clock::time_point drain_end = Clock::now() + kShutdownDrainLimit;
  while (serial_ && Clock::now() < drain_end) {
    if (!posix::readable_now(serial_->fd())) break;
    const ReadResult r = serial_->read(buffer);
    if (r.status != ReadStatus::kData) break;
    read_samples_before_ = samples_;
    process_bytes(std::span(buffer.data(), r.bytes), read_time());
  }
}

void SerialThread::process_bytes(std::span<const std::uint8_t> bytes, Clock::time_point read_done,
                                 bool end_of_read) {
  // Changes that arrived while this thread waited in read() apply before these bytes.
  apply_commands();
  path_.set_fault_active(links_.fault_active.load(std::memory_order_relaxed));
  path_.set_pdo_enabled(pdo_gate());
  pass_time_ = read_done;
  path_.set_time(read_done);
  const std::uint64_t before = samples_;
  path_.on_bytes(bytes, *this);
  // Bytes that gave no sample may be another preset's frames (a STIM300 sending 0x93 read as
  // 0x90): the control thread names that preset (Gateway::check_gyro_progress).
  if (samples_ == before) {
    preset_detector_.feed(bytes);
  } else {
    preset_detector_.reset();
  }
  // Per read (all its slices): from the read's return to the last send of its samples.
  if (options_.measure_processing_time && end_of_read && samples_ != read_samples_before_) {
    processing_.record(static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - read_done).count()));
  }
  // What the control thread's fault list needs to hear of (at most one wake-up per pass).
  const protocol::FrameDecoderCounters& c = path_.decoder_counters();
  const std::uint64_t errors = c.lost_frames + c.damaged_frames();
  const bool gyro_ok = path_.latest().gyro_status_ok;
  if (errors != errors_notified_ || gyro_ok != gyro_ok_notified_ ||
      (samples_ != before && links_.gyro_timeout_active.load(std::memory_order_relaxed))) {
    errors_notified_ = errors;
    gyro_ok_notified_ = gyro_ok;
    publish_state();
    notify_control();
    return;
  }
  publish_state();
}

void SerialThread::on_sample(const CompensatedSample& sample) {
  ++samples_;
  if (recorder_) {
    const double t = std::chrono::duration<double>(pass_time_.time_since_epoch()).count();
    (void)recorder_->push({t,
                           sample.raw.rate_x_dps,
                           sample.raw.rate_y_dps,
                           sample.raw.temp_degC,
                           sample.raw.rate_z_dps,
                           sample.raw.counter,
                           {sample.raw.acc_x_g, sample.raw.acc_y_g, sample.raw.acc_z_g}});
  }
}

void SerialThread::send_frame(const protocol::CanFrameBytes& frame) {
  if (links_.can.send(can_.get(), frame)) notify_control();
}

void SerialThread::send_frames(std::span<const protocol::CanFrameBytes> frames) {
  if (links_.can.send_batch(can_.get(), frames)) notify_control();
}

void SerialThread::apply_commands() {
  links_.commands.apply_arrived([this](PathCommand& c) { apply_command(c); });
}

void SerialThread::apply_command(PathCommand& c) {
  if (c.options) (void)path_.reconfigure_swap(*c.options);  // checked by the control thread
  if (c.set_models) path_.swap_models(c.models, c.model_loaded);
  if (c.model_rejected) path_.set_model_rejected(*c.model_rejected);
  if (c.reset_counters) {
    path_.reset_counters();
    samples_ = 0;
    errors_notified_ = 0;
    sync_frames_ = 0;
  }
  if (c.set_can) {
    std::swap(can_, c.can);
    std::swap(listen_can_, c.listen);
  }
  if (c.listen_config) {
    listen_ = *c.listen_config;
    syncs_since_answer_ = 0;
  }
  if (c.bias_start) path_.start_bias_capture(*c.bias_start);
  if (c.bias_stop) path_.stop_bias_capture();
}

void SerialThread::publish_state() {
  GatewaySerialState s;
  s.path = path_.state();
  s.decoder = path_.decoder_counters();
  s.samples = samples_;
  s.rate_frames = path_.rate_frames_published();
  s.serial_opens = serial_opens_;
  s.serial_losses = serial_losses_;
  s.serial_open_failures = serial_open_failures_;
  s.sync_frames = sync_frames_;
  s.serial_open = serial_open_;
  s.recognised_preset = preset_detector_.recognised();
  links_.serial_state.store(s);
}

bool SerialThread::read_listen() {
  bool took = false;
  for (int i = 0; i < kListenFramesPerWake && listen_can_; ++i) {
    canfd_frame f{};
    // Would block, interface down, an error: nothing for this thread to do (the control
    // thread's socket reports the interface's state).
    if (!listen_can_->receive(f).ok()) break;
    took = true;
    if ((f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0) continue;
    const canid_t id = f.can_id & CAN_SFF_MASK;
    if (id == protocol::kCanNmtCommandId) {
      on_nmt_frame(std::span<const std::uint8_t>(f.data, std::min<std::size_t>(f.len, 8)));
    } else if (listen_.sync && id == listen_.sync_id) {
      on_sync_frame();
    }
  }
  return took;
}

void SerialThread::on_nmt_frame(std::span<const std::uint8_t> payload) {
  const auto command =
      protocol::parse_nmt_command(protocol::kCanNmtCommandId, false, payload, listen_.node_id);
  if (!command) return;
  NmtForward forward{payload[0], payload[1]};
  if (!links_.nmt_to_control.try_push(forward)) {
    links_.nmt_forward_dropped.fetch_add(1, std::memory_order_relaxed);  // logged by the control
  } else {
    ++nmt_forwarded_;
    nmt_fast_pdo_ = protocol::nmt_command_allows_pdo(*command);
    // Obeyed here: the next gyro frame's rate frame goes out or not by this command.
    path_.set_pdo_enabled(pdo_gate());
  }
  notify_control();
}

void SerialThread::on_sync_frame() {
  ++sync_frames_;
  if (!pdo_gate()) return;  // NMT: synchronous PDOs only in operational
  // Transmission type n (can.sync_every): every n-th SYNC.
  if (++syncs_since_answer_ < listen_.sync_every) return;
  syncs_since_answer_ = 0;
  // The frame set of the latest sample (none before the first), with the status bits as the
  // next rate frame would have them.
  path_.set_fault_active(links_.fault_active.load(std::memory_order_relaxed));
  path_.on_sync(*this);
}

bool SerialThread::pdo_gate() const {
  const std::uint64_t published = links_.nmt_published.load(std::memory_order_acquire);
  if ((published >> 1) == nmt_forwarded_) return (published & 1U) != 0;
  return nmt_fast_pdo_;
}

bool SerialThread::wait_for_serial_retry() {
  const auto left = serial_retry_at_ - Clock::now();
  const int timeout_ms = static_cast<int>(std::clamp<std::int64_t>(
      std::chrono::ceil<std::chrono::milliseconds>(left).count(), 0, 1000));
  if (!links_.serial_stop_requested()) {
    const posix::Readiness ready = posix::wait_readable(
        links_.serial_wake.fd(), listen_can_ ? listen_can_->fd() : -1, timeout_ms);
    if (ready.first) links_.serial_wake.drain();
    if (ready.second) {
      apply_commands();
      if (read_listen()) publish_state();
    }
  }
  return !links_.serial_stop_requested();
}

void SerialThread::try_open_serial() {
  auto port = SerialPort::open(options_.port);
  const auto now = Clock::now();
  if (!port) {
    const auto delay = backoff_.on_failure(now);
    serial_retry_at_ = now + delay;
    // Logged here: with the port closed this thread has no frame to process.
    if (!serial_failure_logged_) {
      spdlog::warn("{}; retrying (every {} ms at most)", port.error().message(), 1000);
      serial_failure_logged_ = true;
    } else {
      spdlog::debug("{}; next attempt in {} ms", port.error().message(),
                    std::chrono::duration_cast<std::chrono::milliseconds>(delay).count());
    }
    ++serial_open_failures_;
    publish_state();
    notify_control();
    return;
  }
  serial_.emplace(std::move(port).value());
  backoff_.on_success();
  serial_failure_logged_ = false;
  spdlog::info("serial device {} open ({} bit/s{})", serial_->path(), serial_->applied().baud,
               serial_->is_pseudo_terminal() ? ", pseudo-terminal" : "");
  serial_open_ = true;
  ++serial_opens_;
  path_.reset_stream();
  publish_state();
  notify_control();
}

void SerialThread::close_serial(const std::string& why) {
  spdlog::warn("serial device {} lost ({}); reopening with backoff", serial_->path(), why);
  serial_.reset();
  const auto now = Clock::now();
  serial_retry_at_ = now + backoff_.on_failure(now);
  serial_open_ = false;
  ++serial_losses_;
  publish_state();
  notify_control();
}

}  // namespace gyrogate::gateway
