// The Gateway's CANopen wiring, on the control thread: what connects the CanopenNode (pure:
// gateway/canopen_node.hpp) to the rest of the gateway. The node is fed the SDO requests of the
// control thread's CAN socket and the NMT commands the serial thread obeyed already (in order,
// ThreadLinks::nmt_to_control); what it reports is done here: its frames sent, an NMT state's
// effects published to the serial thread (ThreadLinks::nmt_published) with the EMCY held while
// stopped, a reset's pending node id applied, an accepted SDO download turned into settings
// (gateway/sdo_settings.hpp) or a bias capture, a store (0x1010) saved before the answer.
#include <linux/can.h>

#include <algorithm>
#include <span>

#include <spdlog/spdlog.h>

#include "config/canopen_objects.hpp"
#include "config/settings_file.hpp"
#include "gateway/gateway.hpp"
#include "gateway/sdo_settings.hpp"

namespace gyrogate::gateway {

void Gateway::on_canopen_frame(const canfd_frame& f, Clock::time_point now) {
  if ((f.can_id & CAN_RTR_FLAG) != 0) return;
  const bool extended = (f.can_id & CAN_EFF_FLAG) != 0;
  const canid_t id = f.can_id & (extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  canopen_.dictionary().set_value(protocol::kOdErrorRegister, 0, faults_.error_register());
  refresh_pdo_values();
  const CanopenEvent e = canopen_.handle(
      id, extended, std::span<const std::uint8_t>(f.data, std::min<std::size_t>(f.len, 64)),
      [this](const protocol::SdoWrite& w) { return check_sdo_write(w); });
  apply_canopen_event(e, now);
}

void Gateway::take_nmt_commands(Clock::time_point now) {
  NmtForward forward{};
  while (links_.nmt_to_control.try_pop(forward)) {
    // Counted before its effects publish links_.nmt_published (set_nmt_state_effects).
    ++nmt_handled_;
    const CanopenEvent e = canopen_.handle(protocol::kCanNmtCommandId, false, forward);
    if (!e.nmt) {
      // Addressed to another node id meanwhile (a reset moved the node): the serial thread's
      // answer for it is replaced by this node's state.
      set_nmt_state_effects();
      continue;
    }
    apply_canopen_event(e, now);
  }
}

void Gateway::apply_canopen_event(const CanopenEvent& e, Clock::time_point now) {
  for (const protocol::CanFrameBytes& frame : e.frames) control_frames_.send_frame(frame);
  if (e.nmt && e.nmt->reset_communication) {
    on_canopen_reset(e, now);
  } else if (e.nmt) {
    // The serial thread obeyed the command for the PDOs already; the state's other effects
    // first, the log line after: a log line may wait for the journal.
    set_nmt_state_effects();
    spdlog::info("CANopen NMT: state {}", static_cast<int>(e.nmt->state));
  }
  if (e.write) apply_sdo_write(*e.write, now);
}

void Gateway::on_canopen_reset(const CanopenEvent& e, Clock::time_point now) {
  next_heartbeat_ = now + std::chrono::milliseconds(settings_.can.heartbeat_period_ms);
  if (pending_node_id_) {
    spdlog::info("CANopen node id {} applies now (was {})", *pending_node_id_,
                 settings_.can.node_id);
    apply_settings(intended_settings(), now, /*apply_node_id=*/true);
  }
  // Obeyed before its log line (a log line may wait for the journal).
  set_nmt_state_effects();
  spdlog::info("CANopen NMT: state {} (reset, boot-up sent, node id {})",
               static_cast<int>(e.nmt->state), canopen_.node_id());
}

void Gateway::set_nmt_state_effects() {
  links_.nmt_published.store((nmt_handled_ << 1) | (canopen_.pdo_allowed() ? 1U : 0U),
                             std::memory_order_release);
  if (emcy_held_ && canopen_.state() != protocol::NmtState::kStopped) {
    // The fault state changed while stopped: its latest EMCY now.
    emcy_held_ = false;
    control_frames_.send_frame(protocol::encode_error_frame(path_options_.can, faults_.last()));
    canopen_.record_emcy(static_cast<std::uint16_t>(faults_.last().fault_code));
  }
}

ListenConfig Gateway::listen_config() const {
  ListenConfig c;
  c.node_id = canopen_.node_id();
  c.sync = settings_.can.mode == config::CanTxMode::kSync;
  c.sync_id = settings_.can.sync_id;
  c.sync_every = std::max<std::uint32_t>(settings_.can.sync_every, 1);
  return c;
}

void Gateway::refresh_pdo_values() {
  const SerialState s = links_.serial_state.load();
  protocol::CanHeartbeatValues diagnostic;
  diagnostic.device_status = status_bits(s);
  diagnostic.uptime_s = uptime_s_;
  diagnostic.can_dropped = static_cast<std::uint16_t>(links_.can.dropped());
  // The counter of the last rate frame sent (the sequence holds the next one's).
  const auto counter =
      static_cast<std::uint8_t>(sequence_->counter.load(std::memory_order_relaxed) - 1U);
  const PdoFrames f = pdo_frames_of(path_options_, s.path, status_bits(s), counter, diagnostic);
  const protocol::CanLayout& can = path_options_.can;
  canopen_.set_pdo_values(0, can.rate, f.rate);
  canopen_.set_pdo_values(1, can.aux, f.aux);
  canopen_.set_pdo_values(2, can.rate_z, f.rate_z);
  canopen_.set_pdo_values(3, can.diagnostic, f.diagnostic);
}

std::uint32_t Gateway::check_sdo_write(const protocol::SdoWrite& w) {
  if (w.index == protocol::kOdBiasCapture && w.subindex == protocol::kOdBiasCaptureCommand &&
      bias_running_) {
    return protocol::kSdoAbortDeviceState;  // a capture is running
  }
  if (w.index == protocol::kOdSyncCobId || w.index == protocol::kOdEmcyCobId) {
    return cob_id_settings(w) ? 0 : protocol::kSdoAbortRange;
  }
  if (w.index == protocol::kOdStoreParameters && w.subindex == protocol::kOdStoreAll) {
    // "save" (the signature was checked by the node): the running settings, with a pending
    // node id, to the settings file, atomically (as the Modbus save command).
    if (options_.config_path.empty()) {
      spdlog::error("CANopen SDO: store refused: the gateway runs without a configuration file");
      return protocol::kOdAbortStore;
    }
    if (Status st = config::save_settings_file(options_.config_path, intended_settings()); !st) {
      spdlog::error("CANopen SDO: store failed, nothing saved: {}", st.error().message());
      return protocol::kOdAbortStore;
    }
    spdlog::info("CANopen SDO: settings stored to {}", options_.config_path);
  }
  return 0;
}

std::optional<config::Settings> Gateway::cob_id_settings(const protocol::SdoWrite& w) const {
  Expected<config::Settings> next =
      config::settings_with_cob_id(intended_settings(), w.index, w.value);
  if (!next) {
    spdlog::warn("CANopen SDO: 0x{:04X} = 0x{:08X} refused: {}", w.index, w.value,
                 next.error().message());
    return std::nullopt;
  }
  return std::move(next).value();
}

void Gateway::apply_sdo_write(const protocol::SdoWrite& w, Clock::time_point now) {
  const SdoSettingsChange c = sdo_settings_change(intended_settings(), settings_, w);
  if (!c.log.empty()) spdlog::info("{}", c.log);
  if (c.start_bias_capture) {
    canopen_.dictionary().set_value(protocol::kOdBiasCapture, protocol::kOdBiasCaptureCommand, 0);
    (void)start_bias_capture(*c.start_bias_capture, now);
    canopen_.dictionary().set_value(protocol::kOdBiasCapture, protocol::kOdBiasCaptureResult,
                                    static_cast<std::uint8_t>(BiasCaptureResult::kRunning));
  }
  if (c.settings) {
    apply_settings(*c.settings, now);
    ++config_generation_;
  }
  if (c.restart_aux) next_aux_ = now + std::chrono::milliseconds(w.value);
  if (c.restart_heartbeat) next_heartbeat_ = now + std::chrono::milliseconds(w.value);
}

}  // namespace gyrogate::gateway
