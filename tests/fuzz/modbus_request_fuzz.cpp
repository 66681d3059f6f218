// libFuzzer target: the Modbus request path: framing, PDU parsing, validate_read() /
// validate_holding_write(). The invariants are those of modbus_request_check.hpp; a violation
// prints what failed and traps, so libFuzzer keeps the input as a crash.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <span>

#include "modbus_request_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (const auto failure =
          gyrogate::fuzz::check_modbus_request(std::span<const std::uint8_t>(data, size))) {
    std::fprintf(stderr, "modbus_request: invariant violated: %s\n", failure->c_str());
    __builtin_trap();
  }
  return 0;
}
