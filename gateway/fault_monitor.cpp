#include "gateway/fault_monitor.hpp"

namespace gyrogate::gateway {

using protocol::CanErrorValues;
using protocol::CanFaultCode;

namespace {

constexpr std::array<CanFaultCode, 8> kCodes = {
    CanFaultCode::kGeneric,
    CanFaultCode::kCanOverrun,
    CanFaultCode::kCanRecoveredBusOff,
    CanFaultCode::kModelRejected,
    CanFaultCode::kGyroDeviceLost,
    CanFaultCode::kGyroTimeout,
    CanFaultCode::kGyroFrameErrors,
    CanFaultCode::kGyroStatus,
};

bool is_communication(CanFaultCode code) {
  switch (code) {
    case CanFaultCode::kCanOverrun:
    case CanFaultCode::kCanRecoveredBusOff:
    case CanFaultCode::kGyroDeviceLost:
    case CanFaultCode::kGyroTimeout:
    case CanFaultCode::kGyroFrameErrors:
      return true;
    default:
      return false;
  }
}

bool is_manufacturer(CanFaultCode code) {
  return code == CanFaultCode::kModelRejected || code == CanFaultCode::kGyroStatus ||
         code == CanFaultCode::kGyroDeviceLost || code == CanFaultCode::kGyroTimeout ||
         code == CanFaultCode::kGyroFrameErrors;
}

}  // namespace

FaultMonitor::Slot* FaultMonitor::slot(CanFaultCode code) {
  for (std::size_t i = 0; i < kCodes.size(); ++i) {
    if (kCodes[i] == code) {
      slots_[i].code = code;
      return &slots_[i];
    }
  }
  return nullptr;
}

const FaultMonitor::Slot* FaultMonitor::slot(CanFaultCode code) const {
  for (std::size_t i = 0; i < kCodes.size(); ++i) {
    if (kCodes[i] == code) return &slots_[i];
  }
  return nullptr;
}

bool FaultMonitor::active(CanFaultCode code) const {
  const Slot* s = slot(code);
  return s != nullptr && s->active;
}

bool FaultMonitor::any_active() const {
  for (const Slot& s : slots_) {
    if (s.active) return true;
  }
  return false;
}

std::uint8_t FaultMonitor::error_register() const {
  std::uint8_t bits = 0;
  for (std::size_t i = 0; i < kCodes.size(); ++i) {
    if (!slots_[i].active) continue;
    bits |= protocol::kCanErrorRegisterGeneric;
    if (is_communication(kCodes[i])) bits |= protocol::kCanErrorRegisterCommunication;
    if (is_manufacturer(kCodes[i])) bits |= protocol::kCanErrorRegisterManufacturer;
  }
  return bits;
}

CanErrorValues FaultMonitor::frame(CanFaultCode code, std::uint32_t detail) {
  last_.fault_code = code;
  last_.error_register = error_register();
  last_.fault_events = static_cast<std::uint16_t>(events_);
  last_.fault_detail = detail;
  return last_;
}

std::optional<CanErrorValues> FaultMonitor::activate(CanFaultCode code, bool event,
                                                     std::uint32_t detail, TimePoint now) {
  Slot* s = slot(code);
  if (s == nullptr) return std::nullopt;
  s->detail = detail;
  s->last_seen = now;
  if (s->active) return std::nullopt;
  s->active = true;
  s->event = event;
  s->order = next_order_++;
  ++events_;
  return frame(code, detail);
}

std::optional<CanErrorValues> FaultMonitor::deactivate(Slot& s) {
  if (!s.active) return std::nullopt;
  s.active = false;
  const Slot* newest = nullptr;
  for (const Slot& other : slots_) {
    if (other.active && (newest == nullptr || other.order > newest->order)) newest = &other;
  }
  if (newest == nullptr) return frame(CanFaultCode::kNone, 0);
  return frame(newest->code, newest->detail);
}

std::optional<CanErrorValues> FaultMonitor::raise(CanFaultCode code, std::uint32_t detail,
                                                  TimePoint now) {
  return activate(code, /*event=*/false, detail, now);
}

std::optional<CanErrorValues> FaultMonitor::raise_event(CanFaultCode code, std::uint32_t detail,
                                                        TimePoint now) {
  return activate(code, /*event=*/true, detail, now);
}

std::optional<CanErrorValues> FaultMonitor::clear(CanFaultCode code) {
  Slot* s = slot(code);
  if (s == nullptr) return std::nullopt;
  return deactivate(*s);
}

std::optional<CanErrorValues> FaultMonitor::tick(TimePoint now) {
  for (Slot& s : slots_) {
    if (s.active && s.event && now - s.last_seen >= kEventHold) return deactivate(s);
  }
  return std::nullopt;
}

}  // namespace gyrogate::gateway
