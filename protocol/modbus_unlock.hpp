// The unlock step in front of Modbus configuration writes: a guard against accidental writes
// (a mis-addressed client, a scan tool), not a security measure. The key is documented and
// reads back while unlocked; access control is the TCP allow-list and the bind address.
//
// - Writing kModbusUnlockKey (0xC0DE) to the unlock holding register unlocks configuration
//   writes for `window` (default kModbusUnlockWindow, 60 s) from that write; writing the key
//   again restarts the window. Configuration writes do not extend it.
// - Writing any other value (0 included) locks at once. The window running out locks too.
// - Reading the unlock register gives kModbusUnlockKey while unlocked and 0 while locked, so a
//   client that reads the holding block and writes it back (read-modify-write) keeps the state
//   it read.
//
// The time is passed in (steady_clock, monotonic); nothing here reads a clock. Unlocked means
// now < unlocked_until(), so at exactly the end of the window it is locked.
//
// A plain value: copyable, comparable, no internal synchronisation. One thread (the Modbus
// thread) owns it; validate_holding_write() takes it by const reference and hands back the
// state after a write, which the owner stores only when the write is accepted.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

namespace gyrogate::protocol {

inline constexpr std::uint16_t kModbusUnlockKey = 0xC0DE;
inline constexpr std::chrono::seconds kModbusUnlockWindow{60};

class ModbusUnlock {
 public:
  using Clock = std::chrono::steady_clock;

  // Locked, with the default window.
  ModbusUnlock() = default;
  // Locked, with another window (> 0; a window <= 0 never unlocks).
  explicit ModbusUnlock(Clock::duration window) : window_(window) {}

  // A write of `value` to the unlock register at `now`: the key unlocks until now + window,
  // anything else locks.
  void write(std::uint16_t value, Clock::time_point now);
  void lock() { until_.reset(); }

  [[nodiscard]] bool is_unlocked(Clock::time_point now) const {
    return until_.has_value() && now < *until_;
  }
  // What a read of the unlock register gives at `now`: kModbusUnlockKey or 0.
  [[nodiscard]] std::uint16_t register_value(Clock::time_point now) const {
    return is_unlocked(now) ? kModbusUnlockKey : std::uint16_t{0};
  }
  // The end of the window of the last key write (it may have passed); std::nullopt after a
  // lock or before any key write.
  [[nodiscard]] std::optional<Clock::time_point> unlocked_until() const { return until_; }
  [[nodiscard]] Clock::duration window() const { return window_; }

  friend bool operator==(const ModbusUnlock&, const ModbusUnlock&) = default;

 private:
  Clock::duration window_ = kModbusUnlockWindow;
  std::optional<Clock::time_point> until_;
};

}  // namespace gyrogate::protocol
