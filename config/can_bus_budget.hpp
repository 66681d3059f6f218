// The CAN bus budget of the configured output: which frames the gateway sends how often (from
// can.mode, can.decimation, the gyro's rate can.gyro_rate_hz, the z frame of a three-axis gyro,
// the aux, heartbeat and diagnostic periods, and in mode sync can.sync_rate_hz SYNC frames a
// second, each answered), the worst-case load that puts on a bus of a given bit rate
// (protocol/can_bus_load.hpp), and the verdict: above kBusLoadWarn a warning, above
// kBusLoadRefuse refused unless can.allow_bus_load_over_90_percent.
//
// Counted: rate frames, z frames, aux frames (one per period, or one per SYNC in mode sync), the
// CiA 301 heartbeat (1 byte) and the diagnostic frame that goes with it, the SYNC frames
// themselves in mode sync (the master's, 0 bytes). Not counted: EMCY frames (events), SDO
// answers (requests), the servo controller's own traffic.
//
// The bit rate: the kernel's (the caller reads it through rtnetlink, posix/can_link_info.hpp)
// when it has one, else can.bitrate_bps when set, else unknown (the load in frames/s and bit/s
// only, never refused).
//
// Pure functions of the settings; callable from any thread.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "config/settings.hpp"
#include "protocol/can_bus_load.hpp"

namespace gyrogate::config {

inline constexpr double kBusLoadWarn = 0.50;
inline constexpr double kBusLoadRefuse = 0.90;

// The bit rates of an interface; 0 = unknown (a vcan has neither; a classic controller has no
// data bit rate).
struct CanBitrates {
  std::uint32_t nominal_bps = 0;
  std::uint32_t data_bps = 0;

  friend bool operator==(const CanBitrates&, const CanBitrates&) = default;
};

enum class BusBudgetVerdict : std::uint8_t {
  kUnknownBitrate,  // no bit rate: not judged
  kOk,              // at most kBusLoadWarn
  kHigh,            // above kBusLoadWarn: a warning
  kForced,          // above kBusLoadRefuse, allowed by can.allow_bus_load_over_90_percent
  kRefused,         // above kBusLoadRefuse
};

struct BusBudget {
  CanBitrates bitrates;             // those used (nominal 0: unknown)
  std::string_view bitrate_source;  // "the kernel", "can.bitrate_bps" or "unknown"
  std::vector<protocol::CanTrafficItem> traffic;
  protocol::CanBusLoad load;
  BusBudgetVerdict verdict = BusBudgetVerdict::kUnknownBitrate;
  // One line for the log, e.g. "CAN bus budget on can0: 4011 frames/s (rate 2000/s, rate_z
  // 2000/s, aux 10/s, heartbeat 1/s, diagnostic 1/s), 0.45-0.54 Mbit/s with stuffing, at most
  // 108.3 % of 500000 bit/s (the kernel)"; the verdict's consequence appended.
  std::string summary;

  // The worst-case load in tenths of a percent, saturated at 65535 (0 when unknown).
  [[nodiscard]] std::uint16_t load_permille() const;
};

// The frames the settings make the gateway send, per second (see above).
[[nodiscard]] std::vector<protocol::CanTrafficItem> configured_can_traffic(
    const Settings& settings);

// The budget of `settings` on a bus whose bit rate the kernel reports as `kernel` (std::nullopt
// or nominal 0: the kernel has none).
[[nodiscard]] BusBudget evaluate_bus_budget(const Settings& settings,
                                            std::optional<CanBitrates> kernel);

}  // namespace gyrogate::config
