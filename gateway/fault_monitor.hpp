// Which faults are active, and the CAN error (EMCY) frames their changes call for.
//
// A fault is one of protocol::CanFaultCode (except kNone). Two kinds:
// - conditions (device lost, gyro timeout, gyro status, model rejected): active from raise()
//   until clear();
// - events (frame errors, CAN overrun): raise_event() makes them active; they clear by
//   themselves once kEventHold has passed without a new event (tick()).
// Every change of the active set gives one CanErrorValues to send: a fault that becomes active
// sends its own code; a fault that clears sends the code of a fault still active (the most
// recently raised one) or kNone ("error reset") when none is. fault_events counts the faults
// that became active (modulo 65536 on the wire); fault_detail is the detail given with the
// code sent. A raise of an already active fault only updates its detail and sends nothing.
//
// Pure: no clock (callers pass `now`), no I/O. Not thread-safe: the gateway's control thread
// owns it (the serial thread sets the fault bit of what it sees itself: gateway/gateway.hpp,
// "Faults").
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>

#include "protocol/can_layout.hpp"

namespace gyrogate::gateway {

class FaultMonitor {
 public:
  using Clock = std::chrono::steady_clock;
  using TimePoint = Clock::time_point;
  static constexpr std::chrono::milliseconds kEventHold{1000};

  // A condition became (or is still) true.
  [[nodiscard]] std::optional<protocol::CanErrorValues> raise(protocol::CanFaultCode code,
                                                              std::uint32_t detail, TimePoint now);
  // A condition ended.
  [[nodiscard]] std::optional<protocol::CanErrorValues> clear(protocol::CanFaultCode code);
  // An event happened now (stays active kEventHold after the last one).
  [[nodiscard]] std::optional<protocol::CanErrorValues> raise_event(protocol::CanFaultCode code,
                                                                    std::uint32_t detail,
                                                                    TimePoint now);
  // Clears the events whose hold has passed; at most one frame per call (call again while it
  // returns a value).
  [[nodiscard]] std::optional<protocol::CanErrorValues> tick(TimePoint now);

  [[nodiscard]] bool active(protocol::CanFaultCode code) const;
  [[nodiscard]] bool any_active() const;
  [[nodiscard]] std::uint32_t events() const { return events_; }
  // The values of the last frame produced (kNone before any).
  [[nodiscard]] const protocol::CanErrorValues& last() const { return last_; }

  // The CiA 301 error register bits for the current active set.
  [[nodiscard]] std::uint8_t error_register() const;

 private:
  struct Slot {
    protocol::CanFaultCode code = protocol::CanFaultCode::kNone;
    bool active = false;
    bool event = false;
    std::uint32_t detail = 0;
    TimePoint last_seen{};
    std::uint64_t order = 0;  // when it became active (for "most recently raised")
  };
  static constexpr std::size_t kSlots = 8;

  Slot* slot(protocol::CanFaultCode code);
  const Slot* slot(protocol::CanFaultCode code) const;
  std::optional<protocol::CanErrorValues> activate(protocol::CanFaultCode code, bool event,
                                                   std::uint32_t detail, TimePoint now);
  std::optional<protocol::CanErrorValues> deactivate(Slot& s);
  protocol::CanErrorValues frame(protocol::CanFaultCode code, std::uint32_t detail);

  std::array<Slot, kSlots> slots_{};
  std::uint64_t next_order_ = 1;
  std::uint32_t events_ = 0;
  protocol::CanErrorValues last_{};
};

}  // namespace gyrogate::gateway
