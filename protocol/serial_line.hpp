// The framing of an asynchronous serial line (UART, RS422, RS485): parity and stop bits, as the
// gyro's port and the Modbus RTU port are configured. One type for the settings (config/) and
// the device (gateway/serial_port.hpp); 8 data bits throughout.
//
// Pure: enums and name functions, callable from any thread.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace gyrogate::protocol {

enum class Parity : std::uint8_t { kNone, kEven, kOdd };

// The numeric values are the stop bit counts.
enum class StopBits : std::uint8_t { kOne = 1, kTwo = 2 };

inline constexpr std::array<Parity, 3> kParities = {Parity::kNone, Parity::kEven, Parity::kOdd};

// "none", "even", "odd": the names the settings file uses.
[[nodiscard]] std::string_view to_string(Parity parity);

}  // namespace gyrogate::protocol
