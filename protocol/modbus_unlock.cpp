#include "protocol/modbus_unlock.hpp"

namespace gyrogate::protocol {

void ModbusUnlock::write(std::uint16_t value, Clock::time_point now) {
  if (value == kModbusUnlockKey && window_ > Clock::duration::zero()) {
    until_ = now + window_;
  } else {
    until_.reset();
  }
}

}  // namespace gyrogate::protocol
