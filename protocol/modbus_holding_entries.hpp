// The holding table's entries with their value accessors, and the wording of the register map's
// numbers, shared by the tables (protocol/modbus_register_map.cpp), the request checks
// (protocol/modbus_register_checks.cpp) and the documentation
// (protocol/modbus_register_doc.cpp). Internal to protocol/.
//
// Plain data and pure functions; any thread.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "base/hex_text.hpp"
#include "protocol/modbus_register_map.hpp"

namespace gyrogate::protocol::modbus_map {

using HoldingGetter = std::int64_t (*)(const ModbusHoldingValues&);
using HoldingSetter = void (*)(ModbusHoldingValues&, std::int64_t);  // value in [min, max]

struct HoldingEntry {
  ModbusRegister reg;
  HoldingGetter get = nullptr;  // nullptr: unlock and command
  HoldingSetter set = nullptr;
};

inline constexpr std::int64_t kU16Max = 65535;

// The holding table, in address order (covering [0, kModbusHoldingRegisterCount)).
[[nodiscard]] std::span<const HoldingEntry> holding_entries();

// The holding entry containing `address`, or nullptr.
[[nodiscard]] const HoldingEntry* holding_entry_at(std::uint32_t address);

// 0x + upper-case hex, at least 3 digits (as the CAN ids are written elsewhere).
[[nodiscard]] inline std::string hex_text(std::int64_t v) { return format_hex(v, 3); }

[[nodiscard]] inline std::string number_text(std::int64_t v, bool as_hex) {
  return as_hex ? hex_text(v) : std::to_string(v);
}

// "[min, max]", in hex with as_hex.
[[nodiscard]] inline std::string range_text(std::int64_t min, std::int64_t max, bool as_hex) {
  return "[" + number_text(min, as_hex) + ", " + number_text(max, as_hex) + "]";
}

}  // namespace gyrogate::protocol::modbus_map
