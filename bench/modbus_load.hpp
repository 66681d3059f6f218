// The Modbus side of gateway_bench: one libmodbus TCP client on its own thread that reads
// `count` input registers at `address` in a loop, as fast as the gateway answers, and times each
// request (steady clock around modbus_read_input_registers).
//
// Ownership / threads: ModbusLoad owns the modbus_t and the thread; stop() (or the destructor)
// ends the loop after the request in flight and joins. result() after stop() only.
// Errors: start() fails when no connection comes within 5 s (the server is not listening),
// naming the port and libmodbus's error text. A request that fails later counts as an error and
// the client reconnects.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <thread>

#include "base/expected.hpp"
#include "gateway/latency_histogram.hpp"

struct _modbus;

namespace gyrogate::bench {

struct ModbusLoadResult {
  std::uint64_t reads = 0;   // requests answered with the registers
  std::uint64_t errors = 0;  // requests that failed (timeout, exception, connection)
  double elapsed_s = 0.0;    // from the first request to stop()
  gateway::LatencyHistogram response_ns;
};

class ModbusLoad {
 public:
  // `nice`: the client thread's nice value (setpriority), to keep a client that stands for a
  // remote master from competing for the gateway's CPU; nullopt leaves it as it is.
  [[nodiscard]] static Expected<std::unique_ptr<ModbusLoad>> start(
      std::uint16_t port, int address, int count, std::optional<int> nice = std::nullopt);
  ModbusLoad(const ModbusLoad&) = delete;
  ModbusLoad& operator=(const ModbusLoad&) = delete;
  ~ModbusLoad();

  void stop();
  [[nodiscard]] const ModbusLoadResult& result() const noexcept { return result_; }

 private:
  ModbusLoad(_modbus* ctx, int address, int count, std::optional<int> nice)
      : ctx_(ctx), address_(address), count_(count), nice_(nice) {}
  void loop();

  _modbus* ctx_;
  int address_;
  int count_;
  std::optional<int> nice_;
  std::atomic<bool> stop_{false};
  ModbusLoadResult result_;
  std::thread thread_;
};

}  // namespace gyrogate::bench
