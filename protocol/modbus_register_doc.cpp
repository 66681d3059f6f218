// The register map as Markdown (generate_register_map_markdown(), protocol/modbus_register_map.hpp;
// gyrogate --print-register-map, docs/register-map.md).
#include <array>
#include <charconv>
#include <string>

#include "protocol/modbus_holding_entries.hpp"
#include "protocol/modbus_register_map.hpp"

namespace gyrogate::protocol {
namespace {

using modbus_map::hex_text;
using modbus_map::range_text;
using Type = ModbusRegisterType;

// Shortest round-trip form without exponent ("0.01", "0.0001").
std::string real_text(double v) {
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::fixed);
  return std::string(buf.data(), r.ptr);
}

}  // namespace

std::string generate_register_map_markdown() {
  std::string out;
  out += "Register map version " + std::to_string(kModbusMapVersion) +
         ". Addresses are the 0-based addresses of the Modbus PDU; tools that count from 1 show "
         "input register N as 30001 + N and holding register N as 40001 + N. A float32 or uint32 "
         "takes two registers in the configured word order (holding register `word_order`, TOML "
         "`modbus.word_order`, default ABCD: high word first, high byte first), the same for every "
         "32-bit value of both tables. Counters are the low 32 bits of 64-bit counts. A scaled "
         "int16 is physical value / scale, rounded, saturated at +-32767; 0x8000 means not "
         "available (as a NaN float32: no sample yet, or no temperature in the gyro's frame).\n";

  out += "\n### Input registers (function 04)\n\n";
  out += "| Address | Count | Name | Type | Scale | Unit | Description |\n";
  out += "|---:|---:|---|---|---:|---|---|\n";
  for (const ModbusRegister& r : modbus_input_registers()) {
    out += "| " + std::to_string(r.address) + " | " + std::to_string(r.count) + " | `" +
           std::string(r.name) + "` | " + std::string(to_string(r.type)) + " | " +
           (r.type == Type::kInt16 ? real_text(r.scale) : std::string()) + " | " +
           std::string(r.unit) + " | " + std::string(r.description) + " |\n";
  }

  out += "\n### Holding registers (functions 03, 06, 16)\n\n";
  out += "| Address | Count | Name | Type | Range | Scale | Unit | Description |\n";
  out += "|---:|---:|---|---|---|---:|---|---|\n";
  for (const ModbusRegister& r : modbus_holding_registers()) {
    out += "| " + std::to_string(r.address) + " | " + std::to_string(r.count) + " | `" +
           std::string(r.name) + "` | " + std::string(to_string(r.type)) + " | " +
           range_text(r.min, r.max, r.hex) + " | " +
           (r.type == Type::kInt16 ? real_text(r.scale) : std::string()) + " | " +
           std::string(r.unit) + " | " + std::string(r.description) + " |\n";
  }

  out += "\n### Writing holding registers\n\n";
  out += "- Unlock first: write " + hex_text(kModbusUnlockKey) + " to `unlock` (register " +
         std::to_string(kModbusHoldingUnlock) + "); the other holding registers then accept " +
         "writes for " + std::to_string(kModbusUnlockWindow.count()) +
         " s. Writing the key again restarts the window; any other value locks at once. One "
         "request may write the key and the configuration together (the unlock register is "
         "applied first). The unlock guards against accidental writes; it is not access "
         "control (that is the TCP allow-list and the bind address).\n";
  out +=
      "- A write is all or nothing: when any register of it is refused nothing changes. An "
      "accepted change takes effect between two samples.\n";
  out +=
      "- 32-bit values are written in the word order in force when the request arrives; both "
      "registers of a 32-bit value must be written by the same request.\n";
  out +=
      "- `command`: 1 save the configuration, 2 reload the model file, 3 reset the counters, "
      "4 capture the bias, 5 capture the bias and save, 6 restart the CANopen node (NMT reset "
      "node: a new node_id applies). It runs after the values written by "
      "the same request. 0 does nothing; it reads 0.\n";
  out +=
      "- Exceptions: 0x01 ILLEGAL FUNCTION when configuration writes are locked; 0x02 ILLEGAL "
      "DATA ADDRESS for an address outside the table or one half of a 32-bit value; 0x03 "
      "ILLEGAL DATA VALUE for a count out of range (reads 1 to " +
      std::to_string(kModbusMaxReadRegisters) + ", writes 1 to " +
      std::to_string(kModbusMaxWriteRegisters) +
      "), a value out of its range, or a broken rule between values (CAN ids pairwise "
      "distinct; 11-bit ids at most 0x7FF and not `sync_id`). A write of more than 123 "
      "registers does not fit a Modbus frame: over TCP it is a malformed frame and the "
      "connection is closed, over RTU its bytes are dropped; no exception is answered.\n";
  out +=
      "- Precedence when a request breaks several rules: the count first (0x03), then the "
      "addresses (0x02, also while locked), then the lock (0x01), then the values (0x03).\n";
  return out;
}

}  // namespace gyrogate::protocol
