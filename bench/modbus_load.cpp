#include "bench/modbus_load.hpp"

#include <modbus/modbus.h>
#include <sys/resource.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <string>

namespace gyrogate::bench {

Expected<std::unique_ptr<ModbusLoad>> ModbusLoad::start(std::uint16_t port, int address, int count,
                                                        std::optional<int> nice) {
  modbus_t* ctx = modbus_new_tcp("127.0.0.1", port);
  if (ctx == nullptr) return Error{"Modbus client", "modbus_new_tcp failed"};
  modbus_set_response_timeout(ctx, 5, 0);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (modbus_connect(ctx) != 0) {
    if (std::chrono::steady_clock::now() > end) {
      const std::string why = modbus_strerror(errno);
      modbus_free(ctx);
      return Error{"Modbus client to 127.0.0.1:" + std::to_string(port), "connect: " + why};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::unique_ptr<ModbusLoad> load(new ModbusLoad(ctx, address, count, nice));
  load->thread_ = std::thread([p = load.get()] { p->loop(); });
  return load;
}

ModbusLoad::~ModbusLoad() {
  stop();
  modbus_close(ctx_);
  modbus_free(ctx_);
}

void ModbusLoad::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void ModbusLoad::loop() {
  if (nice_) ::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), *nice_);
  std::array<std::uint16_t, 125> registers{};
  const auto first = std::chrono::steady_clock::now();
  while (!stop_) {
    const auto t0 = std::chrono::steady_clock::now();
    const int n = modbus_read_input_registers(ctx_, address_, count_, registers.data());
    const auto t1 = std::chrono::steady_clock::now();
    if (n == count_) {
      ++result_.reads;
      result_.response_ns.record(static_cast<std::uint64_t>(
          std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()));
    } else {
      ++result_.errors;
      modbus_close(ctx_);
      if (modbus_connect(ctx_) != 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  result_.elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - first).count();
}

}  // namespace gyrogate::bench
