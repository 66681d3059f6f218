// The Gateway's fault list and what the serial thread saw, on the control thread: check_serial()
// turns what the serial thread published (ThreadLinks: its state, the CAN counters, the NMT
// commands it dropped) into faults raised or cleared (gateway/fault_monitor.hpp) and into the log
// lines it leaves to this thread (rate-limited: gateway/log_throttle.hpp); emit_fault() sends each
// change's EMCY frame (held while the node is NMT stopped) and publishes "any fault active" to the
// serial thread (ThreadLinks::fault_active); the gyro timeout and the wrong-preset hint.
#include <string>

#include <spdlog/spdlog.h>

#include "gateway/gateway.hpp"
#include "posix/errno_text.hpp"
#include "protocol/frame_presets.hpp"

namespace gyrogate::gateway {

using protocol::CanFaultCode;

namespace {

std::uint32_t saturate_u32(std::uint64_t v) {
  return v > 0xFFFFFFFFULL ? 0xFFFFFFFFU : static_cast<std::uint32_t>(v);
}

}  // namespace

void Gateway::emit_fault(const std::optional<protocol::CanErrorValues>& values) {
  links_.fault_active.store(faults_.any_active(), std::memory_order_relaxed);
  if (!values) return;
  if (values->fault_code == CanFaultCode::kNone) {
    spdlog::info("faults cleared");
  }
  if (canopen_.state() == protocol::NmtState::kStopped) {
    // CiA 301: a stopped node sends NMT error control (heartbeat) only; the latest EMCY goes
    // out when the node leaves the stopped state (set_nmt_state_effects).
    emcy_held_ = true;
    return;
  }
  control_frames_.send_frame(protocol::encode_error_frame(path_options_.can, *values));
  canopen_.record_emcy(static_cast<std::uint16_t>(values->fault_code));
}

void Gateway::check_serial(Clock::time_point now) {
  const SerialState s = links_.serial_state.load();
  // The serial device.
  if (s.serial_open) {
    emit_fault(faults_.clear(CanFaultCode::kGyroDeviceLost));
  } else if (s.serial_losses + s.serial_open_failures > 0) {
    emit_fault(faults_.raise(CanFaultCode::kGyroDeviceLost, saturate_u32(s.serial_losses), now));
  }
  // Frames lost or damaged (an event, held kEventHold after the last).
  if (s.path.frame_errors > errors_seen_) {
    emit_fault(faults_.raise_event(CanFaultCode::kGyroFrameErrors,
                                   saturate_u32(s.path.frame_errors), now));
  }
  errors_seen_ = s.path.frame_errors;
  // NMT commands the serial thread could not forward (the queue was full): neither obeyed nor
  // taken by the node.
  if (const std::uint64_t n = links_.nmt_forward_dropped.load(std::memory_order_relaxed);
      n != nmt_dropped_reported_) {
    spdlog::warn("CANopen NMT: {} command(s) dropped, {} queued for this thread already",
                 n - nmt_dropped_reported_, kNmtForwardSlots);
    nmt_dropped_reported_ = n;
  }
  // The gyro's own status.
  const bool gyro_fault = faults_.active(CanFaultCode::kGyroStatus);
  if (s.path.has_sample && !s.path.latest.gyro_status_ok && !gyro_fault) {
    emit_fault(faults_.raise(CanFaultCode::kGyroStatus, s.path.latest.raw.status, now));
  } else if (s.path.latest.gyro_status_ok && gyro_fault) {
    emit_fault(faults_.clear(CanFaultCode::kGyroStatus));
  }
  // CAN frames dropped (by either thread). While the interface is missing or down, that fault
  // (0x8140) explains the drops: they are counted, not raised as an overrun as well.
  const bool down = links_.can.down();
  const std::uint64_t dropped = links_.can.dropped();
  if (dropped > dropped_seen_ && can_ && !down) {
    emit_fault(faults_.raise_event(CanFaultCode::kCanOverrun, saturate_u32(dropped), now));
  }
  dropped_seen_ = dropped;
  // The log lines the serial thread leaves to this thread.
  if (can_ && down != can_down_logged_) {
    if (down) {
      // The fault at once (Modbus fault_code 0x8140, status bits "fault" and "CAN down"); its
      // EMCY cannot go out on a down interface and is sent when it is back.
      spdlog::warn("CAN interface {} is down: dropping frames", can_->interface_name());
      emit_fault(faults_.raise(CanFaultCode::kCanRecoveredBusOff, 0, now));
    } else {
      spdlog::info("CAN output on {} resumed", can_->interface_name());
      report_can_back();
    }
    can_down_logged_ = down;
  }
  const std::uint64_t send_errors = links_.can.send_errors();
  if (send_errors > send_errors_seen_) {
    const std::uint64_t n = send_errors - send_errors_seen_;
    send_errors_seen_ = send_errors;
    if (const auto d = can_error_log_.allow(now); d.log) {
      const std::uint64_t since = n + d.suppressed;
      spdlog::error("CAN send on {} failed: {}{}", can_ ? can_->interface_name() : "(closed)",
                    posix::describe_errno(links_.can.last_errno()),
                    since > 1 ? fmt::format(" ({} failed sends since the last report)", since)
                              : std::string());
    }
  }
  const std::uint64_t queue_full = links_.can.queue_full();
  if (queue_full > queue_full_reported_) {
    if (const auto d = queue_full_log_.allow(now); d.log) {
      spdlog::warn(
          "CAN transmit queue of {} full: {} frames dropped since the last report, {} in all "
          "(the bus or the queue cannot carry the output: {} frames/s configured, worst case "
          "{:.1f} % of the bus; see can.mode, can.decimation, txqueuelen)",
          can_ ? can_->interface_name() : settings_.can.interface,
          queue_full - queue_full_reported_, queue_full, budget_.load.frames_per_s,
          100.0 * budget_.load.load);
      queue_full_reported_ = queue_full;
    }
  }
  if (recorder_) {
    const std::uint64_t dropped_rows = recorder_->dropped();
    if (dropped_rows > record_dropped_seen_) {
      if (const auto d = record_drop_log_.allow(now); d.log) {
        spdlog::warn("recording {}: {} samples dropped so far (the writer fell behind)",
                     recorder_->path(), dropped_rows);
        record_dropped_seen_ = dropped_rows;
      }
    }
  }
  check_gyro_progress(now, s);
}

void Gateway::check_gyro_progress(Clock::time_point now, const SerialState& s) {
  // A new sample or a new opening of the port restarts the timeout.
  const std::uint64_t progress = s.samples + s.serial_opens;
  if (progress != progress_seen_) {
    progress_seen_ = progress;
    last_progress_ = now;
  }
  // A sample clears the timeout.
  if (s.samples != samples_seen_) {
    samples_seen_ = s.samples;
    if (faults_.active(CanFaultCode::kGyroTimeout)) {
      links_.gyro_timeout_active.store(false, std::memory_order_relaxed);
      emit_fault(faults_.clear(CanFaultCode::kGyroTimeout));
    }
  }
  if (now < next_progress_check_) return;
  next_progress_check_ = now + kProgressCheckPeriod;
  if (s.serial_open && now - last_progress_ >= kGyroTimeout &&
      !faults_.active(CanFaultCode::kGyroTimeout)) {
    spdlog::warn("no valid gyro frame for {} ms", kGyroTimeout.count());
    links_.gyro_timeout_active.store(true, std::memory_order_relaxed);
    emit_fault(faults_.raise(CanFaultCode::kGyroTimeout, 0, now));
  }
  if (s.serial_open && now - last_progress_ >= kGyroTimeout && !s.recognised_preset.empty() &&
      (s.recognised_preset != preset_hinted_ || now >= next_preset_hint_)) {
    const std::string_view p = s.recognised_preset;
    spdlog::warn(
        "gyro frames look like {}, not the configured frame format '{}': set frame.preset = "
        "\"{}\" (command line: --frame-preset {})",
        protocol::frame_preset_title(p), path_options_.frame.name, p, p);
    preset_hinted_ = p;
    next_preset_hint_ = now + kPresetHintPeriod;
  }
}

std::uint8_t Gateway::status_bits(const SerialState& s) const {
  return static_cast<std::uint8_t>((s.path.status_bits & ~protocol::kCanStatusFault) |
                                   (faults_.any_active() ? protocol::kCanStatusFault : 0));
}

}  // namespace gyrogate::gateway
