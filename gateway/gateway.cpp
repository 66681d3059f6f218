#include "gateway/gateway.hpp"

#include <linux/can/error.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <utility>

#include <spdlog/spdlog.h>

#include "gateway/can_frame_bytes.hpp"

namespace gyrogate::gateway {

namespace {

using protocol::CanFaultCode;

constexpr std::uint64_t kTagCan = 2;
constexpr std::uint64_t kTagSignals = 3;
constexpr std::uint64_t kTagControl = 4;
constexpr std::uint64_t kTagTimer = 5;

std::uint32_t saturate_u32(std::uint64_t v) {
  return v > 0xFFFFFFFFULL ? 0xFFFFFFFFU : static_cast<std::uint32_t>(v);
}

SerialOptions serial_options(const config::SerialSettings& s) {
  SerialOptions o;
  o.read_timeout_ds = Gateway::kSerialReadTimeout_ds;
  o.path = s.device;
  o.baud = s.baud;
  o.parity = s.parity;
  o.stop_bits = s.stop_bits == 2 ? StopBits::kTwo : StopBits::kOne;
  // Bytes that waited in the driver while nobody read are a stale burst: keep them (they are
  // real samples, and the decoder handles what is damaged).
  o.discard_pending_input = false;
  return o;
}

DataPathOptions data_path_options(const config::Settings& settings) {
  DataPathOptions options;
  options.frame = config::resolved_frame_layout(settings.frame);
  options.can = config::can_layout(settings.can);
  options.mode = settings.can.mode;
  options.decimation = settings.can.decimation;
  options.compensation = settings.model.compensation;
  options.bias_trim_x_dps = settings.model.bias_trim_x_dps;
  options.bias_trim_y_dps = settings.model.bias_trim_y_dps;
  return options;
}

}  // namespace

Expected<std::unique_ptr<Gateway>> Gateway::create(const config::Settings& settings,
                                                   SignalFd signals, GatewayOptions options) {
  if (Status s = config::validate_settings(settings); !s) return s.error();
  auto path = DataPath::create(data_path_options(settings));
  if (!path) return path.error();
  auto epoll = Epoll::create();
  if (!epoll) return epoll.error();
  auto timer = TimerFd::create();
  if (!timer) return timer.error();
  auto backoff = ReconnectBackoff::create();
  if (!backoff) return backoff.error();
  std::unique_ptr<Gateway> g(new Gateway(settings, options, std::move(path).value(),
                                         std::move(signals), std::move(epoll).value(),
                                         std::move(timer).value(), backoff.value()));
  if (Status s = g->epoll_.add(g->signals_.fd(), EPOLLIN, kTagSignals); !s) return s.error();
  if (Status s = g->epoll_.add(g->timer_.fd(), EPOLLIN, kTagTimer); !s) return s.error();
  const Lock lock(g->mutex_);  // no other thread yet; the members' rule holds from the start
  if (!settings.record.path.empty()) {
    auto rec = Recorder::open(settings.record.path);
    if (!rec) return rec.error();
    g->recorder_.emplace(std::move(rec).value());
    spdlog::info("recording raw samples to {}", settings.record.path);
  }
  g->load_model(/*at_start=*/true);
  return g;
}

Gateway::Gateway(const config::Settings& settings, GatewayOptions options, DataPath path,
                 SignalFd signals, Epoll epoll, TimerFd timer, ReconnectBackoff backoff)
    : options_(options),
      serial_options_(serial_options(settings.serial)),
      started_(Clock::now()),
      settings_(settings),
      path_(std::move(path)),
      backoff_(backoff),
      signals_(std::move(signals)),
      epoll_(std::move(epoll)),
      timer_(std::move(timer)) {}

Gateway::~Gateway() { join_serial_thread(); }

Status Gateway::attach_control(ControlMailbox& mailbox) {
  if (Status s = epoll_.add(mailbox.fd(), EPOLLIN, kTagControl); !s) return s;
  control_ = &mailbox;
  return Done{};
}

// ---------------------------------------------------------------------------------------------
// Serial thread

void Gateway::apply_realtime_priority() const {
  const int priority = options_.realtime_priority;
  if (priority <= 0) return;
  sched_param param{};
  param.sched_priority = priority;
  if (const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); e != 0) {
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

void Gateway::serial_loop() {
  apply_realtime_priority();
  std::array<std::uint8_t, 4096> buffer;
  // The clock is read after a read only when something needs the time of the data.
  const bool stamp = options_.measure_processing_time || recorder_.has_value();
  const auto read_time = [stamp] { return stamp ? Clock::now() : Clock::time_point{}; };
  while (!stopping_.load(std::memory_order_acquire)) {
    if (!serial_) {
      if (!wait_for_serial_retry()) break;
      try_open_serial();
      continue;
    }
    const ReadResult r = serial_->read(buffer);
    if (r.status == ReadStatus::kWouldBlock) continue;  // 100 ms without a byte
    if (r.status != ReadStatus::kData) {
      close_serial(r.message());
      continue;
    }
    process_bytes(std::span(buffer.data(), r.bytes), read_time());
  }
  // Shutdown: what the gyro already sent is processed. Read while bytes are there at once
  // (poll() without waiting, which on a tty also moves what the driver still holds in its flip
  // buffer), for at most kShutdownDrainLimit: a gyro that keeps sending must not hold the stop
  // (it sends again within a frame period, so a blocking read would never time out).
  const Clock::time_point drain_end = Clock::now() + kShutdownDrainLimit;
  while (serial_ && Clock::now() < drain_end) {
    pollfd p{serial_->fd(), POLLIN, 0};
    if (::poll(&p, 1, 0) <= 0 || (p.revents & POLLIN) == 0) break;
    const ReadResult r = serial_->read(buffer);
    if (r.status != ReadStatus::kData) break;
    process_bytes(std::span(buffer.data(), r.bytes), read_time());
  }
}

void Gateway::process_bytes(std::span<const std::uint8_t> bytes, Clock::time_point read_done) {
  const Lock lock(mutex_);
  pass_time_ = read_done;
  const std::uint64_t before = samples_;
  path_.on_bytes(bytes, *this);
  if (options_.measure_processing_time && samples_ != before) {
    processing_.record(static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - read_done).count()));
  }
  note_frame_errors();
  publish_snapshot();
}

bool Gateway::wait_for_serial_retry() {
  std::unique_lock<std::mutex> lock(stop_mutex_);
  return !stop_cv_.wait_until(lock, serial_retry_at_,
                              [&] { return stopping_.load(std::memory_order_acquire); });
}

void Gateway::request_serial_stop() {
  {
    const std::lock_guard<std::mutex> lock(stop_mutex_);
    stopping_.store(true, std::memory_order_release);
  }
  stop_cv_.notify_all();
}

void Gateway::join_serial_thread() {
  if (!serial_thread_.joinable()) return;
  request_serial_stop();
  serial_thread_.join();
}

void Gateway::try_open_serial() {
  auto port = SerialPort::open(serial_options_);
  const auto now = Clock::now();
  if (!port) {
    const auto delay = backoff_.on_failure(now);
    serial_retry_at_ = now + delay;
    if (!serial_failure_logged_) {
      spdlog::warn("{}; retrying (every {} ms at most)", port.error().message(), 1000);
      serial_failure_logged_ = true;
    } else {
      spdlog::debug("{}; next attempt in {} ms", port.error().message(),
                    std::chrono::duration_cast<std::chrono::milliseconds>(delay).count());
    }
    const Lock lock(mutex_);
    emit_fault(faults_.raise(CanFaultCode::kGyroDeviceLost, saturate_u32(serial_losses_), now));
    return;
  }
  serial_.emplace(std::move(port).value());
  backoff_.on_success();
  serial_failure_logged_ = false;
  spdlog::info("serial device {} open ({} bit/s{})", serial_->path(), serial_->applied().baud,
               serial_->is_pseudo_terminal() ? ", pseudo-terminal" : "");
  const Lock lock(mutex_);
  serial_open_ = true;
  ++serial_opens_;
  path_.reset_stream();
  emit_fault(faults_.clear(CanFaultCode::kGyroDeviceLost));
  publish_snapshot();
}

void Gateway::close_serial(const std::string& why) {
  spdlog::warn("serial device {} lost ({}); reopening with backoff", serial_->path(), why);
  serial_.reset();
  const auto now = Clock::now();
  serial_retry_at_ = now + backoff_.on_failure(now);
  const Lock lock(mutex_);
  serial_open_ = false;
  ++serial_losses_;
  emit_fault(faults_.raise(CanFaultCode::kGyroDeviceLost, saturate_u32(serial_losses_), now));
  publish_snapshot();
}

// ---------------------------------------------------------------------------------------------
// Either thread, mutex_ held

void Gateway::on_sample(const CompensatedSample& sample) {
  ++samples_;
  // Before the sample's rate frame goes out, so that the frame after a gap carries the fault.
  note_frame_errors();
  if (recorder_) {
    const double t = std::chrono::duration<double>(pass_time_.time_since_epoch()).count();
    recorder_->add(t, sample.raw.rate_x_dps, sample.raw.rate_y_dps, sample.raw.temp_degC);
  }
  const bool gyro_fault = faults_.active(CanFaultCode::kGyroStatus);
  if (!sample.gyro_status_ok && !gyro_fault) {
    emit_fault(faults_.raise(CanFaultCode::kGyroStatus, sample.raw.status, Clock::now()));
  } else if (sample.gyro_status_ok && gyro_fault) {
    emit_fault(faults_.clear(CanFaultCode::kGyroStatus));
  }
  if (faults_.active(CanFaultCode::kGyroTimeout)) {
    emit_fault(faults_.clear(CanFaultCode::kGyroTimeout));
  }
}

void Gateway::note_frame_errors() {
  const protocol::FrameDecoderCounters& c = path_.decoder_counters();
  const std::uint64_t errors = c.lost_frames + c.damaged_frames();
  if (errors != damaged_seen_) {
    damaged_seen_ = errors;
    emit_fault(
        faults_.raise_event(CanFaultCode::kGyroFrameErrors, saturate_u32(errors), Clock::now()));
  }
}

void Gateway::send_frame(const protocol::CanFrameBytes& frame) {
  if (!can_) {
    ++can_dropped_;
    return;
  }
  const SendResult r =
      can_->can_fd() ? can_->send(to_canfd_frame(frame)) : can_->send(to_can_frame(frame));
  if (r.ok()) {
    ++can_sent_;
    if (can_down_) {
      can_down_ = false;
      spdlog::info("CAN output on {} resumed", can_->interface_name());
    }
    return;
  }
  ++can_dropped_;
  if (r.status == SendStatus::kInterfaceDown) {
    if (!can_down_)
      spdlog::warn("CAN interface {} is down: dropping frames", can_->interface_name());
    can_down_ = true;
  } else if (r.status == SendStatus::kError) {
    spdlog::error("CAN send on {} failed: {}", can_->interface_name(), r.message());
  }
  emit_fault(
      faults_.raise_event(CanFaultCode::kCanOverrun, saturate_u32(can_dropped_), Clock::now()));
}

void Gateway::reset_counters() {
  path_.reset_counters();
  damaged_seen_ = 0;
  samples_ = 0;
  can_sent_ = 0;
  can_dropped_ = 0;
  sync_frames_ = 0;
}

void Gateway::emit_fault(const std::optional<protocol::CanErrorValues>& values) {
  path_.set_fault_active(faults_.any_active());
  if (!values) return;
  if (values->fault_code == CanFaultCode::kNone) {
    spdlog::info("faults cleared");
  }
  path_.send_error(*values, *this);
}

void Gateway::publish_snapshot() {
  GatewaySnapshot s;
  const CompensatedSample& latest = path_.latest();
  s.has_sample = path_.has_sample();
  s.raw_x_dps = latest.raw.rate_x_dps;
  s.raw_y_dps = latest.raw.rate_y_dps;
  s.corrected_x_dps = latest.corrected_x_dps;
  s.corrected_y_dps = latest.corrected_y_dps;
  s.has_temp = latest.raw.has_temp;
  s.temp_degC = latest.raw.temp_degC;
  s.gyro_counter = latest.raw.counter;
  s.gyro_status = latest.raw.status;
  s.status_bits = path_.status_bits();
  s.fault_code = static_cast<std::uint16_t>(faults_.last().fault_code);
  s.fault_events = faults_.events();
  s.decoder = path_.decoder_counters();
  s.samples = samples_;
  s.rate_frames = path_.rate_frames_published();
  s.can_frames_sent = can_sent_;
  s.can_frames_dropped = can_dropped_;
  s.serial_opens = serial_opens_;
  s.serial_losses = serial_losses_;
  s.sync_frames = sync_frames_;
  s.recorded_rows = recorder_ ? recorder_->rows() : 0;
  s.model_generation = models_.generation();
  s.model_rejections = model_rejections_;
  s.uptime_s = uptime_s_;
  s.serial_open = serial_open_;
  s.can_open = can_.has_value();
  const std::string& id = models_.identity();
  std::memcpy(s.model_identity.data(), id.data(), std::min(id.size(), s.model_identity.size() - 1));
  snapshot_.store(s);
}

// ---------------------------------------------------------------------------------------------
// Control thread, mutex_ held

void Gateway::apply_control(Clock::time_point now) {
  ControlRequest r = control_->take();
  if (r.settings) apply_settings(*r.settings, now);
  if (r.reload_model) {
    spdlog::info("Modbus command: reloading the model file");
    load_model(/*at_start=*/false);
  }
  if (r.reset_counters) {
    spdlog::info("Modbus command: counters reset");
    reset_counters();
  }
}

void Gateway::apply_settings(const config::Settings& next, Clock::time_point now) {
  if (next.serial != settings_.serial || next.frame != settings_.frame ||
      next.record != settings_.record) {
    spdlog::warn(
        "new settings change the serial line, frame format or recording: these apply "
        "after a restart; the rest applies now");
  }
  config::Settings applied = settings_;
  applied.model = next.model;
  applied.can = next.can;
  applied.modbus = next.modbus;
  applied.log = next.log;
  if (Status s = path_.reconfigure(data_path_options(applied)); !s) {
    spdlog::error("new settings refused: {}", s.error().message());
    return;
  }
  const bool reopen_can = applied.can.interface != settings_.can.interface ||
                          applied.can.fd != settings_.can.fd ||
                          applied.can.sync_id != settings_.can.sync_id ||
                          (applied.can.mode == config::CanTxMode::kSync) !=
                              (settings_.can.mode == config::CanTxMode::kSync);
  const bool reload = applied.model.path != settings_.model.path;
  settings_ = applied;
  spdlog::info("settings applied: mode {}, decimation {}, compensation {}, rate id 0x{:X}",
               config::to_string(settings_.can.mode), settings_.can.decimation,
               settings_.model.compensation ? "on" : "off", settings_.can.rate_id);
  if (reload) load_model(/*at_start=*/false);
  if (reopen_can && can_) {
    epoll_.remove(can_->fd());
    can_.reset();
    try_open_can(now);
  }
}

void Gateway::load_model(bool at_start) {
  const std::string& file = settings_.model.path;
  if (file.empty()) {
    path_.set_models({}, {}, false);
    if (at_start) spdlog::info("no model file configured: rates pass through uncompensated");
    return;
  }
  if (Status s = models_.load(file); !s) {
    ++model_rejections_;
    spdlog::error("model file refused, {}: {}",
                  models_.loaded() ? "previous model kept" : "rates pass through",
                  s.error().message());
    path_.set_model_rejected(true);
    emit_fault(faults_.raise(CanFaultCode::kModelRejected, model_rejections_, Clock::now()));
    return;
  }
  path_.set_models(models_.compensator("x"), models_.compensator("y"), true);
  path_.set_model_rejected(false);
  emit_fault(faults_.clear(CanFaultCode::kModelRejected));
  spdlog::info("model loaded: {} (generation {}){}", models_.identity(), models_.generation(),
               settings_.model.compensation ? "" : "; compensation is off");
}

void Gateway::try_open_can(Clock::time_point now) {
  CanSocketOptions o;
  o.can_fd = settings_.can.fd;
  if (settings_.can.mode == config::CanTxMode::kSync) {
    o.filters =
        std::vector<CanFilter>{{settings_.can.sync_id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG}};
  } else {
    o.filters = std::vector<CanFilter>{};  // send only: the receive buffer never fills
  }
  o.error_mask = CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;
  auto socket = CanSocket::open(settings_.can.interface, o);
  if (!socket) {
    can_retry_at_ = now + kCanRetryPeriod;
    if (!can_failure_logged_) {
      spdlog::warn("{}; retrying every {} ms, frames are dropped meanwhile",
                   socket.error().message(), kCanRetryPeriod.count());
      can_failure_logged_ = true;
    }
    return;
  }
  can_.emplace(std::move(socket).value());
  if (Status s = epoll_.add(can_->fd(), EPOLLIN, kTagCan); !s) {
    spdlog::error("{}", s.error().message());
    can_.reset();
    can_retry_at_ = now + kCanRetryPeriod;
    return;
  }
  can_failure_logged_ = false;
  spdlog::info("CAN interface {} open ({}, mode {})", can_->interface_name(),
               can_->can_fd() ? "CAN FD" : "classic frames", config::to_string(settings_.can.mode));
}

void Gateway::read_can(Clock::time_point now) {
  for (int i = 0; i < 64 && can_; ++i) {
    canfd_frame f{};
    const ReceiveResult r = can_->receive(f);
    if (r.status == ReceiveStatus::kWouldBlock) return;
    if (r.status == ReceiveStatus::kInterfaceDown) {
      if (!can_down_) spdlog::warn("CAN interface {} is down", can_->interface_name());
      can_down_ = true;
      continue;
    }
    if (r.status == ReceiveStatus::kError) {
      spdlog::error("CAN receive on {} failed: {}", can_->interface_name(), r.message());
      return;
    }
    if ((f.can_id & CAN_ERR_FLAG) != 0) {
      if ((f.can_id & CAN_ERR_BUSOFF) != 0) {
        spdlog::warn("CAN controller of {} is bus-off", can_->interface_name());
        emit_fault(faults_.raise(CanFaultCode::kCanRecoveredBusOff, 0, now));
      } else if ((f.can_id & CAN_ERR_RESTARTED) != 0) {
        spdlog::info("CAN controller of {} restarted", can_->interface_name());
        emit_fault(faults_.clear(CanFaultCode::kCanRecoveredBusOff));
      }
      continue;
    }
    if ((f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) == 0 &&
        (f.can_id & CAN_SFF_MASK) == settings_.can.sync_id) {
      ++sync_frames_;
      path_.on_sync(*this);
    }
  }
}

void Gateway::handle_signals() {
  while (const auto signal = signals_.next()) {
    if (*signal == SIGHUP) {
      spdlog::info("SIGHUP: reloading the model file");
      load_model(/*at_start=*/false);
    } else if (*signal == SIGTERM || *signal == SIGINT) {
      spdlog::info("{}: shutting down", *signal == SIGTERM ? "SIGTERM" : "SIGINT");
      stop_ = true;
    }
  }
}

void Gateway::check_gyro_progress(Clock::time_point now) {
  if (now < next_progress_check_) return;
  next_progress_check_ = now + kProgressCheckPeriod;
  // A new sample or a new opening of the port restarts the timeout.
  const std::uint64_t progress = samples_ + serial_opens_;
  if (progress != progress_seen_) {
    progress_seen_ = progress;
    last_progress_ = now;
  }
  if (serial_open_ && now - last_progress_ >= kGyroTimeout &&
      !faults_.active(CanFaultCode::kGyroTimeout)) {
    spdlog::warn("no valid gyro frame for {} ms", kGyroTimeout.count());
    emit_fault(faults_.raise(CanFaultCode::kGyroTimeout, 0, now));
  }
}

void Gateway::on_timers(Clock::time_point now) {
  uptime_s_ = static_cast<std::uint32_t>(
      std::chrono::duration_cast<std::chrono::seconds>(now - started_).count());
  const auto& can = settings_.can;
  const auto every = [&](Clock::time_point& next, std::uint32_t period_ms) {
    if (period_ms == 0 || now < next) return false;
    const auto period = std::chrono::milliseconds(period_ms);
    next += period;
    if (next <= now) next = now + period;  // fell behind (e.g. suspended): no burst
    return true;
  };
  if (every(next_aux_, can.aux_period_ms)) path_.send_aux(*this);
  if (every(next_heartbeat_, can.heartbeat_period_ms)) {
    path_.send_heartbeat(uptime_s_, static_cast<std::uint16_t>(can_dropped_), *this);
  }
  check_gyro_progress(now);
  while (const auto values = faults_.tick(now)) emit_fault(values);
  if (recorder_ && now >= next_flush_) {
    next_flush_ = now + kRecorderFlushPeriod;
    if (Status s = recorder_->flush(); !s) spdlog::error("{}", s.error().message());
  }
}

Gateway::Clock::time_point Gateway::next_deadline(Clock::time_point now) const {
  Clock::time_point t = now + std::chrono::seconds(1);
  const auto& can = settings_.can;
  if (can.aux_period_ms != 0) t = std::min(t, next_aux_);
  if (can.heartbeat_period_ms != 0) t = std::min(t, next_heartbeat_);
  if (!can_) t = std::min(t, can_retry_at_);
  if (serial_open_ && !faults_.active(CanFaultCode::kGyroTimeout)) {
    t = std::min(t, next_progress_check_);
  }
  if (recorder_) t = std::min(t, next_flush_);
  return t;
}

std::chrono::nanoseconds Gateway::arm_deadline(Clock::time_point now) {
  const Clock::time_point deadline = next_deadline(now);
  if (deadline <= now) return std::chrono::nanoseconds::zero();
  // An earlier setting is kept, fires early, finds nothing due and is then set to the deadline
  // of that time.
  if (!timer_at_ || deadline < *timer_at_) {
    timer_.arm_at(deadline);
    timer_at_ = deadline;
  }
  return std::chrono::nanoseconds(-1);
}

Status Gateway::run() {
  Clock::time_point now = Clock::now();
  {
    const Lock lock(mutex_);
    next_aux_ = now + std::chrono::milliseconds(settings_.can.aux_period_ms);
    next_heartbeat_ = now;  // a heartbeat at once tells the bus the node is up
    next_flush_ = now + kRecorderFlushPeriod;
    last_progress_ = now;
    try_open_can(now);
  }
  serial_retry_at_ = now;
  serial_thread_ = std::thread([this] { serial_loop(); });
  std::array<epoll_event, 8> events;
  Status result = Done{};
  while (!stop_) {
    std::chrono::nanoseconds timeout;
    {
      const Lock lock(mutex_);
      if (!can_ && now >= can_retry_at_) try_open_can(now);
      on_timers(now);
      publish_snapshot();
      timeout = arm_deadline(now);
    }
    auto n = epoll_.wait(events, timeout);
    now = Clock::now();
    if (!n) {
      result = n.error();
      break;
    }
    const Lock lock(mutex_);
    for (std::size_t i = 0; i < n.value(); ++i) {
      switch (events[i].data.u64) {
        case kTagCan:
          read_can(now);
          break;
        case kTagSignals:
          handle_signals();
          break;
        case kTagControl:
          if (control_) apply_control(now);
          break;
        case kTagTimer:
          timer_.clear();
          timer_at_.reset();
          break;
        default:
          break;
      }
    }
  }
  // Shutdown: the serial thread processes what the gyro already sent, then the recording is
  // flushed.
  join_serial_thread();
  const Lock lock(mutex_);
  if (recorder_) {
    if (Status s = recorder_->flush(); !s) spdlog::error("{}", s.error().message());
  }
  uptime_s_ = static_cast<std::uint32_t>(
      std::chrono::duration_cast<std::chrono::seconds>(Clock::now() - started_).count());
  publish_snapshot();
  if (result) {
    spdlog::info("stopped: {} samples, {} rate frames, {} CAN frames sent, {} dropped", samples_,
                 path_.rate_frames_published(), can_sent_, can_dropped_);
  }
  return result;
}

}  // namespace gyrogate::gateway
