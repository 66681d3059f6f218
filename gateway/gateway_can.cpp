// The Gateway's CAN interface, on the control thread: its two sockets opened (the control
// thread's: this node's SDO requests and the controller's bus-off / restart error frames; the
// serial thread's, receive only: NMT, and SYNC in mode sync), the boot-up frame at the first
// opening, both handed to the serial thread (gateway/path_handover.hpp), retried every
// kCanRetryPeriod while missing; the bus budget with the kernel's bit rate; what the control
// thread's socket receives (bus-off raises kCanRecoveredBusOff, a restart clears it, anything
// else goes to the CANopen node: gateway/gateway_canopen.cpp).
#include <linux/can.h>
#include <linux/can/error.h>

#include <memory>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

#include "gateway/gateway.hpp"
#include "posix/can_link_info.hpp"

namespace gyrogate::gateway {

using protocol::CanFaultCode;

void Gateway::try_open_can(Clock::time_point now) {
  // Two sockets on the interface. This thread's: this node's SDO requests (11-bit data frames)
  // and the controller's bus-off / restart error frames; it sends everything but the serial
  // thread's frames. The serial thread's (receive only): NMT commands, and SYNC in mode sync.
  constexpr canid_t kExact = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
  CanSocketOptions o;
  o.can_fd = settings_.can.fd;
  o.filters = std::vector<CanFilter>{{protocol::kCanSdoRequestBaseId + canopen_.node_id(), kExact}};
  o.error_mask = CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;
  CanSocketOptions lo;
  std::vector<CanFilter> listen_filters = {{protocol::kCanNmtCommandId, kExact}};
  if (settings_.can.mode == config::CanTxMode::kSync) {
    listen_filters.push_back({settings_.can.sync_id, kExact});
  }
  lo.filters = std::move(listen_filters);
  auto socket = CanSocket::open(settings_.can.interface, o);
  Expected<CanSocket> listen =
      socket ? CanSocket::open(settings_.can.interface, lo) : Expected<CanSocket>(socket.error());
  if (socket && !listen) socket = listen.error();
  if (!socket) {
    // A fault at once (Modbus fault_code 0x8140, status bits "fault" and "CAN down"); its EMCY
    // goes out when the interface is back.
    emit_fault(faults_.raise(CanFaultCode::kCanRecoveredBusOff, 0, now));
    can_retry_at_ = now + kCanRetryPeriod;
    if (!can_failure_logged_) {
      spdlog::warn("{}; retrying every {} ms, frames are dropped meanwhile",
                   socket.error().message(), kCanRetryPeriod.count());
      can_failure_logged_ = true;
    }
    return;
  }
  auto opened = std::make_shared<CanSocket>(std::move(socket).value());
  if (Status s = epoll_.add(opened->fd(), EPOLLIN, kTagCan); !s) {
    spdlog::error("{}", s.error().message());
    can_retry_at_ = now + kCanRetryPeriod;
    return;
  }
  can_ = opened;
  if (!booted_) {
    // CiA 301: the boot-up message first, then the node's state (PDOs only in operational).
    control_frames_.send_frame(canopen_.boot());
    booted_ = true;
    next_heartbeat_ = now + std::chrono::milliseconds(settings_.can.heartbeat_period_ms);
    set_nmt_state_effects();
    const auto since_start = Clock::now() - options_.program_start.value_or(started_);
    spdlog::info("CANopen node {}: boot-up sent {:.1f} ms after the program's start, NMT {}",
                 canopen_.node_id(), std::chrono::duration<double, std::milli>(since_start).count(),
                 canopen_.pdo_allowed() ? "operational" : "pre-operational");
  }
  report_can_back();
  if (budget_query_failed_) {
    // The interface was missing when the budget was evaluated: now the kernel can say.
    budget_ = evaluate_budget(settings_, /*query=*/true);
    if (budget_.verdict == config::BusBudgetVerdict::kRefused) {
      spdlog::error(
          "{} (the interface appeared after the start: the output goes on; change the "
          "settings)",
          budget_.summary);
    }
  }
  PathCommand& c = pending();
  c.set_can = true;
  c.can = std::move(opened);
  c.listen = std::make_unique<CanSocket>(std::move(listen).value());
  c.listen_config = listen_config();
  push_pending();
  can_failure_logged_ = false;
  spdlog::info("CAN interface {} open ({}, mode {})", can_->interface_name(),
               can_->can_fd() ? "CAN FD" : "classic frames", config::to_string(settings_.can.mode));
}

config::BusBudget Gateway::evaluate_budget(const config::Settings& settings, bool query) {
  if (query || settings.can.interface != budget_interface_) {
    budget_interface_ = settings.can.interface;
    kernel_bitrates_.reset();
    const auto info = posix::query_can_link(settings.can.interface);
    budget_query_failed_ = !info;
    if (!info) {
      spdlog::info("{}: the bus budget has no bit rate from the kernel", info.error().message());
    } else if (const auto& rates = info.value().bitrates) {
      kernel_bitrates_ = config::CanBitrates{rates->nominal_bps, rates->data_bps};
    }
  }
  if (kernel_bitrates_ && settings.can.bitrate_bps != 0 &&
      settings.can.bitrate_bps != kernel_bitrates_->nominal_bps) {
    spdlog::warn("can.bitrate_bps {} is not the bit rate of {}, {} bit/s: the kernel's is used",
                 settings.can.bitrate_bps, settings.can.interface, kernel_bitrates_->nominal_bps);
  }
  config::BusBudget b = config::evaluate_bus_budget(settings, kernel_bitrates_);
  if (b.verdict == config::BusBudgetVerdict::kHigh ||
      b.verdict == config::BusBudgetVerdict::kForced) {
    spdlog::warn("{}", b.summary);
  } else if (b.verdict != config::BusBudgetVerdict::kRefused) {  // the caller says "refused"
    spdlog::info("{}", b.summary);
  }
  return b;
}

void Gateway::close_can() {
  if (!can_) return;
  epoll_.remove(can_->fd());
  can_.reset();  // the serial thread's reference goes when it takes the next socket
  PathCommand& c = pending();
  c.set_can = true;
  c.can.reset();
  c.listen.reset();
}

void Gateway::read_can(Clock::time_point now) {
  for (int i = 0; i < 64 && can_; ++i) {
    canfd_frame f{};
    const ReceiveResult r = can_->receive(f);
    if (r.status == ReceiveStatus::kWouldBlock) return;
    if (r.status == ReceiveStatus::kInterfaceDown) {
      links_.can.set_down();  // logged and raised by check_serial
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
    on_canopen_frame(f, now);
  }
}

void Gateway::report_can_back() {
  if (!faults_.active(CanFaultCode::kCanRecoveredBusOff)) return;
  // Back after being missing or down: the EMCY of the fault (0x8140), then its clearing.
  protocol::CanErrorValues v = faults_.last();
  v.fault_code = CanFaultCode::kCanRecoveredBusOff;
  emit_fault(v);
  emit_fault(faults_.clear(CanFaultCode::kCanRecoveredBusOff));
}

}  // namespace gyrogate::gateway
