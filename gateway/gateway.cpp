// The Gateway's control thread: create() (settings checked, the data path built, the model
// loaded, the recording opened), run() (the serial thread and the recording writer started and
// joined; the epoll loop over the CAN socket, the signalfd, the control mailbox, the serial
// thread's wake-up and the timerfd), the settings applied while running, the counters reset, the
// model reloaded, snapshot(). The rest of the control thread's work lives beside it, one concept
// a file: gateway_can.cpp (the CAN interface), gateway_canopen.cpp (the CANopen node's wiring),
// gateway_faults.cpp (faults and what the serial thread saw), gateway_timers.cpp (deadlines,
// systemd), gateway_bias_capture.cpp; the serial thread is gateway/serial_thread.hpp.
#include "gateway/gateway.hpp"

#include <signal.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <utility>

#include <spdlog/spdlog.h>

#include "config/canopen_objects.hpp"
#include "config/identity.hpp"
#include "gateway/log_level.hpp"
#include "gateway/model_loading.hpp"
#include "gateway/settings_adapters.hpp"
#include "posix/realtime_priority.hpp"

namespace gyrogate::gateway {

using protocol::CanFaultCode;

Expected<std::unique_ptr<Gateway>> Gateway::create(const config::Settings& settings,
                                                   posix::SignalFd signals,
                                                   GatewayOptions options) {
  if (Status s = config::validate_settings(settings); !s) return s.error();
  for (const std::string& w : config::identity_warnings(settings.identity)) {
    spdlog::warn("{} (set it in [identity] of the settings file)", w);
  }
  auto path = DataPath::create(data_path_options(settings));
  if (!path) return path.error();
  auto epoll = posix::Epoll::create();
  if (!epoll) return epoll.error();
  auto timer = posix::TimerFd::create();
  if (!timer) return timer.error();
  auto backoff = ReconnectBackoff::create();
  if (!backoff) return backoff.error();
  auto wake = posix::EventFd::create();
  if (!wake) return wake.error();
  auto serial_wake = posix::EventFd::create();
  if (!serial_wake) return serial_wake.error();
  std::unique_ptr<Gateway> g(new Gateway(settings, options, std::move(path).value(),
                                         std::move(signals), std::move(epoll).value(),
                                         std::move(timer).value(), backoff.value(),
                                         std::move(wake).value(), std::move(serial_wake).value()));
  g->budget_ = g->evaluate_budget(settings, /*query=*/true);
  if (g->budget_.verdict == config::BusBudgetVerdict::kRefused) {
    return Error{"can", g->budget_.summary};
  }
  if (Status s = g->epoll_.add(g->signals_.fd(), EPOLLIN, kTagSignals); !s) return s.error();
  if (Status s = g->epoll_.add(g->timer_.fd(), EPOLLIN, kTagTimer); !s) return s.error();
  if (Status s = g->epoll_.add(g->links_.control_wake.fd(), EPOLLIN, kTagWake); !s)
    return s.error();
  if (!settings.record.path.empty()) {
    const protocol::FrameLayout layout = config::resolved_frame_layout(settings.frame);
    std::optional<SampleClock> clock = record_sample_clock(settings, layout);
    if (!clock && settings.record.sample_rate_hz > 0.0) {
      spdlog::warn(
          "record.sample_rate_hz is set but the frame has no counter: the recording's time_s is "
          "the arrival time");
    }
    auto rec = Recorder::open(settings.record.path, g->serial_.path().has_z(), clock,
                              layout.field_for(protocol::FrameFieldRole::kAccX) != nullptr);
    if (!rec) return rec.error();
    g->recorder_ = std::make_unique<RecordWriter>(std::move(rec).value());
    g->serial_.set_recorder(g->recorder_.get());
    spdlog::info("recording raw samples to {}", settings.record.path);
  }
  g->set_nmt_state_effects();
  g->load_model(/*at_start=*/true);
  // No thread yet: the control thread's first commands apply at once.
  g->serial_.apply_commands();
  g->links_.commands.collect();
  g->serial_.publish_state();
  g->publish_control_state();
  return g;
}

Gateway::Gateway(const config::Settings& settings, GatewayOptions options, DataPath path,
                 posix::SignalFd signals, posix::Epoll epoll, posix::TimerFd timer,
                 ReconnectBackoff backoff, posix::EventFd wake, posix::EventFd serial_wake)
    : options_(options),
      started_(Clock::now()),
      sequence_(path.rate_sequence()),
      links_(kCommandSlots, kNmtForwardSlots, std::move(wake), std::move(serial_wake)),
      serial_({serial_options(settings.serial, kSerialReadTimeout_ds),
               options.measure_processing_time, options.realtime_priority},
              std::move(path), backoff, links_),
      settings_(settings),
      path_options_(data_path_options(settings)),
      canopen_(canopen_options(settings)),
      signals_(std::move(signals)),
      epoll_(std::move(epoll)),
      timer_(std::move(timer)) {}

Gateway::~Gateway() {
  serial_.join();
  if (recorder_) recorder_->stop();
}

Status Gateway::attach_control(ControlMailbox& mailbox) {
  if (Status s = epoll_.add(mailbox.fd(), EPOLLIN, kTagControl); !s) return s;
  control_ = &mailbox;
  return Done{};
}

GatewaySnapshot Gateway::snapshot() const {
  const SerialState sp = links_.serial_state.load();
  const ControlState cp = control_state_.load();
  GatewaySnapshot s;
  const CompensatedSample& latest = sp.path.latest;
  s.has_sample = sp.path.has_sample;
  s.raw_x_dps = latest.raw.rate_x_dps;
  s.raw_y_dps = latest.raw.rate_y_dps;
  s.raw_z_dps = latest.raw.rate_z_dps;
  s.corrected_x_dps = latest.corrected_x_dps;
  s.corrected_y_dps = latest.corrected_y_dps;
  s.corrected_z_dps = latest.corrected_z_dps;
  s.has_z = sp.path.has_z;
  s.rate_axes = sp.path.rate_axes;
  s.compensated_axes = sp.path.compensated_axes;
  s.out_of_envelope = latest.out_of_envelope;
  s.out_of_envelope_samples = sp.path.out_of_envelope_samples;
  s.has_temp = latest.raw.has_temp;
  s.temp_degC = latest.raw.temp_degC;
  s.gyro_counter = latest.raw.counter;
  s.gyro_status = latest.raw.status;
  s.status_bits = static_cast<std::uint8_t>((sp.path.status_bits & ~protocol::kCanStatusFault) |
                                            (cp.fault_active ? protocol::kCanStatusFault : 0));
  s.fault_code = cp.fault_code;
  s.fault_events = cp.fault_events;
  s.decoder = sp.decoder;
  s.samples = sp.samples;
  s.rate_frames = sp.rate_frames;
  s.can_frames_sent = links_.can.sent();
  s.can_frames_dropped = links_.can.dropped();
  s.serial_opens = sp.serial_opens;
  s.serial_losses = sp.serial_losses;
  s.sync_frames = sp.sync_frames;
  s.recorded_rows = recorder_ ? recorder_->rows() : 0;
  s.recording_dropped = recorder_ ? recorder_->dropped() : 0;
  s.model_generation = cp.model_generation;
  s.model_rejections = cp.model_rejections;
  s.uptime_s = cp.uptime_s;
  s.serial_open = sp.serial_open;
  s.can_open = cp.can_open;
  s.model_identity = cp.model_identity;
  s.nmt_state = cp.nmt_state;
  s.can_down = cp.can_down;
  s.bias_capture_running = cp.bias_running;
  s.bias_capture_result = static_cast<std::uint8_t>(cp.bias.result);
  s.bias_capture_dps = cp.bias.bias_dps;
  s.bias_capture_u_dps = cp.bias.u_dps;
  s.bias_capture_s = cp.bias.seconds;
  s.config_generation = cp.config_generation;
  s.bias_trim_x_dps = cp.bias_trim_x_dps;
  s.bias_trim_y_dps = cp.bias_trim_y_dps;
  s.bias_trim_z_dps = cp.bias_trim_z_dps;
  s.heartbeat_period_ms = cp.heartbeat_period_ms;
  s.sync_mode = cp.sync_mode;
  s.sync_every = cp.sync_every;
  s.inhibit_time_100us = cp.inhibit_time_100us;
  s.aux_period_ms = cp.aux_period_ms;
  s.bias_capture_duration_s = cp.bias_capture_duration_s;
  s.sync_id = cp.sync_id;
  s.error_id = cp.error_id;
  s.can_bus_load_permille = cp.can_bus_load_permille;
  s.can_frames_per_s = cp.can_frames_per_s;
  s.can_bitrate_bps = cp.can_bitrate_bps;
  s.can_queue_full_drops = links_.can.queue_full();
  return s;
}

// ---------------------------------------------------------------------------------------------
// Control thread

void Gateway::apply_control_priority() const {
  const int priority = options_.realtime_priority - 1;
  if (priority <= 0) return;
  if (const int e = posix::request_fifo_priority(priority); e != 0) {
    spdlog::warn(
        "control thread: SCHED_FIFO priority {} refused ({}); SDO and the heartbeat are handled "
        "at the normal policy (late on a loaded box)",
        priority, std::strerror(e));
  } else {
    spdlog::info(
        "control thread (SDO, heartbeat, NMT bookkeeping, timers) runs with SCHED_FIFO "
        "priority {}",
        priority);
  }
}

void Gateway::ControlFrames::send_frame(const protocol::CanFrameBytes& frame) {
  (void)g_.links_.can.send(g_.can_.get(), frame);
}

void Gateway::push_pending() {
  if (links_.commands.push()) links_.wake_serial();
}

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
  if (r.capture_bias) (void)start_bias_capture(*r.capture_bias, now);
  if (r.restart_node) {
    spdlog::info("Modbus command: restart of the CANopen node (as NMT reset node)");
    const CanopenEvent e = canopen_.restart();
    for (const protocol::CanFrameBytes& frame : e.frames) control_frames_.send_frame(frame);
    on_canopen_reset(e, now);
  }
}

config::Settings Gateway::intended_settings() const {
  config::Settings s = settings_;
  if (pending_node_id_) config::set_node_id(s, *pending_node_id_);
  return s;
}

void Gateway::apply_settings(const config::Settings& next, Clock::time_point now,
                             bool apply_node_id) {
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
  applied.identity = next.identity;
  // CiA 301: a new node id applies at the next reset (NMT reset node / communication, the
  // Modbus restart command); until then the node keeps its id and the ids that follow it.
  const std::uint8_t running_node = settings_.can.node_id;
  if (!apply_node_id && applied.can.node_id != running_node) {
    if (pending_node_id_ != applied.can.node_id) {
      spdlog::info(
          "can.node_id {} (and the ids at its defaults) applies at the next NMT reset node or "
          "Modbus restart command; the node keeps node id {} until then",
          applied.can.node_id, running_node);
    }
    pending_node_id_ = applied.can.node_id;
    config::set_node_id(applied, running_node);
  } else {
    pending_node_id_.reset();
  }
  DataPathOptions options = data_path_options(applied);
  Status ok = DataPath::check_options(options);
  if (ok && options.frame != path_options_.frame) {
    ok = Error{"frame layout", "cannot change while running (restart the gateway)"};
  }
  if (!ok) {
    spdlog::error("new settings refused: {}", ok.error().message());
    return;
  }
  config::BusBudget budget = evaluate_budget(applied, /*query=*/false);
  if (budget.verdict == config::BusBudgetVerdict::kRefused) {
    spdlog::error("new settings refused: {}", budget.summary);
    return;
  }
  budget_ = std::move(budget);
  path_options_ = options;
  pending().options = std::move(options);
  const bool reopen_can = applied.can.node_id != settings_.can.node_id ||
                          applied.can.interface != settings_.can.interface ||
                          applied.can.fd != settings_.can.fd ||
                          applied.can.sync_id != settings_.can.sync_id ||
                          (applied.can.mode == config::CanTxMode::kSync) !=
                              (settings_.can.mode == config::CanTxMode::kSync);
  const bool reload = applied.model.path != settings_.model.path;
  if (applied.log.level != settings_.log.level) {
    // Applied at once (until now it was stored and took effect only after a restart).
    spdlog::set_level(spdlog_level(applied.log.level));
    spdlog::info("log level {}", config::to_string(applied.log.level));
  }
  settings_ = applied;
  canopen_.reconfigure(canopen_options(settings_));
  canopen_.set_pending(pending_node_id_ ? std::optional(canopen_options(intended_settings()))
                                        : std::nullopt);
  pending().listen_config = listen_config();  // the count towards can.sync_every restarts
  spdlog::info("settings applied: mode {}, decimation {}, compensation {}, rate id 0x{:X}",
               config::to_string(settings_.can.mode), settings_.can.decimation,
               settings_.model.compensation ? "on" : "off", settings_.can.rate_id);
  if (reload) load_model(/*at_start=*/false);
  if (reopen_can && can_) {
    close_can();
    try_open_can(now);
  }
  push_pending();
}

void Gateway::reset_counters() {
  pending().reset_counters = true;
  links_.can.reset();
  queue_full_reported_ = 0;
  dropped_seen_ = 0;
  errors_seen_ = 0;
  push_pending();
}

void Gateway::load_model(bool at_start) {
  const std::string& file = settings_.model.path;
  PathCommand& c = pending();
  if (file.empty()) {
    c.set_models = true;
    c.models = {};
    c.model_loaded = false;
    if (at_start) spdlog::info("no model file configured: rates pass through uncompensated");
    push_pending();
    return;
  }
  // The slow part (open, read, parse, validate) holds up this thread only.
  if (Status s = models_.load(file, rate_axes_of(path_options_.frame)); !s) {
    ++model_rejections_;
    spdlog::error("model file refused, {}: {}",
                  models_.loaded() ? "previous model kept" : "rates pass through",
                  s.error().message());
    pending().model_rejected = true;
    emit_fault(faults_.raise(CanFaultCode::kModelRejected, model_rejections_, Clock::now()));
    push_pending();
    return;
  }
  PathCommand& p = pending();
  p.set_models = true;
  p.models = path_models(models_);
  p.model_loaded = true;
  p.model_rejected = false;
  emit_fault(faults_.clear(CanFaultCode::kModelRejected));
  for (const ModelLogLine& line :
       model_load_report(models_, path_options_.frame, settings_.model.compensation, file)) {
    if (line.warning) {
      spdlog::warn("{}", line.text);
    } else {
      spdlog::info("{}", line.text);
    }
  }
  push_pending();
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

void Gateway::publish_control_state() {
  ControlState s;
  s.fault_code = static_cast<std::uint16_t>(faults_.last().fault_code);
  s.fault_events = faults_.events();
  s.fault_active = faults_.any_active();
  s.model_generation = models_.generation();
  s.model_rejections = model_rejections_;
  s.uptime_s = uptime_s_;
  s.can_open = can_ != nullptr;
  s.nmt_state = static_cast<std::uint8_t>(canopen_.state());
  s.can_down = can_ == nullptr || links_.can.down();
  s.bias_running = bias_running_;
  s.bias = bias_last_;
  s.config_generation = config_generation_;
  s.bias_trim_x_dps = settings_.model.bias_trim_x_dps;
  s.bias_trim_y_dps = settings_.model.bias_trim_y_dps;
  s.bias_trim_z_dps = settings_.model.bias_trim_z_dps;
  s.heartbeat_period_ms = settings_.can.heartbeat_period_ms;
  s.sync_mode = settings_.can.mode == config::CanTxMode::kSync;
  s.sync_every = settings_.can.sync_every;
  s.inhibit_time_100us = settings_.can.inhibit_time_100us;
  s.aux_period_ms = settings_.can.aux_period_ms;
  s.bias_capture_duration_s = settings_.model.bias_capture_s;
  s.sync_id = settings_.can.sync_id;
  // As it will be after the reset that applies a pending node id (what the Modbus copy holds).
  s.error_id = settings_.can.error_id;
  if (pending_node_id_ && !settings_.can.extended_ids &&
      s.error_id == 0x080U + settings_.can.node_id) {
    s.error_id = 0x080U + *pending_node_id_;
  }
  s.can_bus_load_permille = budget_.load_permille();
  s.can_frames_per_s = budget_.load.frames_per_s;
  s.can_bitrate_bps = budget_.bitrates.nominal_bps;
  const std::string& id = models_.identity();
  std::memcpy(s.model_identity.data(), id.data(), std::min(id.size(), s.model_identity.size() - 1));
  control_state_.store(s);
}

Status Gateway::run() {
  Clock::time_point now = Clock::now();
  next_aux_ = now + std::chrono::milliseconds(settings_.can.aux_period_ms);
  next_heartbeat_ = now;  // after the boot-up (try_open_can), one heartbeat period later
  last_progress_ = now;
  try_open_can(now);
  if (recorder_) recorder_->start();
  serial_.start();
  // After the threads that must not inherit it started (the Modbus thread before run()).
  apply_control_priority();
  notify_ready(now);
  std::array<epoll_event, 8> events;
  Status result = Done{};
  while (!stop_) {
    take_nmt_commands(now);
    if (!can_ && now >= can_retry_at_) try_open_can(now);
    push_pending();
    on_timers(now);
    publish_control_state();
    const std::chrono::nanoseconds timeout = arm_deadline(now);
    auto n = epoll_.wait(events, timeout);
    now = Clock::now();
    if (!n) {
      result = n.error();
      break;
    }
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
        case kTagWake:
          links_.control_woken();
          break;  // on_timers() -> check_serial() looks at what the serial thread published
        case kTagTimer:
          timer_.clear();
          timer_at_.reset();
          break;
        default:
          break;
      }
    }
  }
  // Shutdown: the serial thread processes what the gyro already sent; then this thread owns the
  // data path: the changes still queued are applied, the recording is drained and flushed.
  if (options_.notifier != nullptr) (void)options_.notifier->send("STOPPING=1");
  serial_.join();
  push_pending();
  serial_.apply_commands();
  if (const PathHandover::CommandPtr last = links_.commands.take_pending()) {
    serial_.apply_command(*last);
  }
  links_.commands.collect();
  if (recorder_) recorder_->stop();
  now = Clock::now();
  check_serial(now);
  uptime_s_ = static_cast<std::uint32_t>(
      std::chrono::duration_cast<std::chrono::seconds>(now - started_).count());
  serial_.publish_state();
  publish_control_state();
  if (result) {
    spdlog::info("stopped: {} samples, {} rate frames, {} CAN frames sent, {} dropped",
                 serial_.samples(), serial_.path().rate_frames_published(), links_.can.sent(),
                 links_.can.dropped());
  }
  return result;
}

}  // namespace gyrogate::gateway
