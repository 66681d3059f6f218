// The Modbus server's counters as plain values: what ModbusServer::counters() returns (each
// field read from its own atomic, so two fields may come from moments a request apart) and
// what the input registers modbus_requests / modbus_exceptions publish.
#pragma once

#include <cstdint>

namespace gyrogate::gateway {

struct ModbusServerCounters {
  std::uint64_t requests = 0;           // responses sent, exception responses included
  std::uint64_t exceptions = 0;         // exception responses sent
  std::uint64_t clients_accepted = 0;   // TCP connections served
  std::uint64_t clients_refused = 0;    // TCP connections closed at once (allow-list, full)
  std::uint64_t clients_open = 0;       // TCP connections open now (not reset)
  std::uint64_t rtu_bytes_dropped = 0;  // RTU bytes discarded: bad CRC, noise, broken frames

  friend bool operator==(const ModbusServerCounters&, const ModbusServerCounters&) = default;
};

}  // namespace gyrogate::gateway
