// The Gateway's timers, on the control thread: one timerfd armed for the earliest deadline
// (aux and heartbeat frames, the gyro-timeout check, the CAN retry, the end of a bias capture,
// the systemd watchdog, a quick look while a change waits for a slot or a fault is held); what
// falls due when it fires (missed periods are skipped, not sent in a burst:
// gateway/period_schedule.hpp); READY=1 and WATCHDOG=1 (posix/systemd_notify.hpp, only while
// the serial thread's loop turns: gateway/watchdog_feed.hpp).
#include <algorithm>

#include <spdlog/spdlog.h>

#include "gateway/gateway.hpp"
#include "gateway/period_schedule.hpp"

namespace gyrogate::gateway {

using protocol::CanFaultCode;

void Gateway::on_timers(Clock::time_point now) {
  uptime_s_ = static_cast<std::uint32_t>(
      std::chrono::duration_cast<std::chrono::seconds>(now - started_).count());
  const auto& can = settings_.can;
  // Missed periods (a suspended process, a loaded host) are skipped, not sent in a burst.
  const auto every = [&](Clock::time_point& next, std::uint32_t period_ms) {
    return take_due(next, std::chrono::milliseconds(period_ms), now);
  };
  const bool aux_due = every(next_aux_, can.aux_period_ms);
  const bool heartbeat_due = every(next_heartbeat_, can.heartbeat_period_ms);
  if (aux_due || heartbeat_due) {
    const SerialState s = links_.serial_state.load();
    // The aux frame of the latest sample (none before the first, none in sync mode, where it
    // follows the SYNC answer).
    if (aux_due && canopen_.pdo_allowed() && path_options_.mode != config::CanTxMode::kSync &&
        s.path.has_sample) {
      control_frames_.send_frame(protocol::encode_aux_frame(
          path_options_.can, s.path.aux_temp_degC, s.path.aux_raw_x_dps, s.path.aux_raw_y_dps));
    }
    if (heartbeat_due && booted_) {
      // CiA 301 heartbeat (one byte, every state); the diagnostic TPDO with it when operational.
      control_frames_.send_frame(canopen_.heartbeat());
      if (canopen_.pdo_allowed()) {
        protocol::CanHeartbeatValues v;
        v.device_status = status_bits(s);
        v.uptime_s = uptime_s_;
        v.can_dropped = static_cast<std::uint16_t>(links_.can.dropped());
        control_frames_.send_frame(protocol::encode_diagnostic_frame(path_options_.can, v));
      }
    }
  }
  check_serial(now);
  check_bias_capture(now);
  while (const auto values = faults_.tick(now)) emit_fault(values);
  feed_watchdog(now);
}

void Gateway::feed_watchdog(Clock::time_point now) {
  if (!watchdog_) return;
  const std::uint64_t withheld = watchdog_->withheld();
  if (watchdog_->check(now, links_.serial_progress.load(std::memory_order_relaxed))) {
    if (Status s = options_.notifier->send("WATCHDOG=1"); !s) {
      spdlog::error("systemd watchdog: {}", s.error().message());
    }
    if (watchdog_withheld_logged_) spdlog::info("systemd watchdog: the serial thread runs again");
    watchdog_withheld_logged_ = false;
  } else if (watchdog_->withheld() != withheld && !watchdog_withheld_logged_) {
    spdlog::error(
        "systemd watchdog: the serial thread made no progress since the last WATCHDOG=1: not "
        "feeding the watchdog (systemd restarts the unit after WatchdogSec=)");
    watchdog_withheld_logged_ = true;
  }
}

Gateway::Clock::time_point Gateway::next_deadline(Clock::time_point now) const {
  Clock::time_point t = now + std::chrono::seconds(1);
  const auto& can = settings_.can;
  if (can.aux_period_ms != 0) t = std::min(t, next_aux_);
  if (can.heartbeat_period_ms != 0) t = std::min(t, next_heartbeat_);
  if (!can_) t = std::min(t, can_retry_at_);
  if (!faults_.active(CanFaultCode::kGyroTimeout)) t = std::min(t, next_progress_check_);
  if (bias_running_) t = std::min(t, bias_stopping_ ? now + kProgressCheckPeriod : bias_end_);
  if (watchdog_) t = std::min(t, watchdog_->next_check());
  // A change waiting for a free slot, a held event fault: look again soon.
  if (links_.commands.busy() || faults_.any_active()) {
    t = std::min(t, now + kProgressCheckPeriod);
  }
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

void Gateway::notify_ready(Clock::time_point now) {
  const posix::SystemdNotifier* n = options_.notifier;
  if (n == nullptr || !n->enabled()) return;
  if (Status s = n->send("READY=1"); !s) {
    spdlog::error("systemd notification: {}", s.error().message());
  }
  if (const auto interval = n->watchdog_interval()) {
    watchdog_.emplace(*interval, now);
    spdlog::info(
        "systemd watchdog: WatchdogSec {} ms, WATCHDOG=1 every {} ms while the serial "
        "thread runs",
        std::chrono::duration_cast<std::chrono::milliseconds>(*interval).count(),
        std::chrono::duration_cast<std::chrono::milliseconds>(*interval / 2).count());
  }
}

}  // namespace gyrogate::gateway
