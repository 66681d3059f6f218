#include "config/can_bus_budget.hpp"

#include <algorithm>
#include <cmath>

#include <cstdarg>
#include <cstdio>

namespace gyrogate::config {

namespace {

protocol::CanFrameShape shape_of(const protocol::CanFrameLayout& frame, const CanSettings& can) {
  // The gateway never sets BRS: its FD frames run at the nominal rate throughout.
  return {frame.dlc, frame.extended, can.fd, false};
}

// printf into a std::string (config/ has no fmt).
std::string format(const char* f, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* f, ...) {
  char buf[512];
  va_list args;
  va_start(args, f);
  const int n = std::vsnprintf(buf, sizeof buf, f, args);
  va_end(args);
  return std::string(
      buf, n < 0 ? 0 : std::min<std::size_t>(static_cast<std::size_t>(n), sizeof buf - 1));
}

double per_period(std::uint32_t period_ms) {
  return period_ms == 0 ? 0.0 : 1000.0 / static_cast<double>(period_ms);
}

}  // namespace

std::uint16_t BusBudget::load_permille() const {
  const double permille = std::round(load.load * 1000.0);
  return static_cast<std::uint16_t>(std::clamp(permille, 0.0, 65535.0));
}

std::vector<protocol::CanTrafficItem> configured_can_traffic(const Settings& settings) {
  const CanSettings& can = settings.can;
  const protocol::CanLayout layout = can_layout(can);
  const bool has_z =
      resolved_frame_layout(settings.frame).field_for(protocol::FrameFieldRole::kRateZ) != nullptr;
  const bool sync = can.mode == CanTxMode::kSync;
  double samples_per_s = static_cast<double>(can.gyro_rate_hz);
  if (can.mode == CanTxMode::kDecimated || can.mode == CanTxMode::kAveraged) {
    samples_per_s /= static_cast<double>(std::max<std::uint32_t>(can.decimation, 1));
  } else if (sync) {
    samples_per_s = static_cast<double>(can.sync_rate_hz);
  }
  std::vector<protocol::CanTrafficItem> t;
  if (sync) t.push_back({"sync", {0, false, false, false}, samples_per_s});
  t.push_back({"rate", shape_of(layout.rate, can), samples_per_s});
  if (has_z && can.z_frame) t.push_back({"rate_z", shape_of(layout.rate_z, can), samples_per_s});
  if (can.aux_period_ms != 0) {
    t.push_back(
        {"aux", shape_of(layout.aux, can), sync ? samples_per_s : per_period(can.aux_period_ms)});
  }
  if (can.heartbeat_period_ms != 0) {
    const double hz = per_period(can.heartbeat_period_ms);
    protocol::CanFrameShape heartbeat = shape_of(layout.heartbeat, can);
    heartbeat.data_bytes = 1;  // CiA 301: the NMT state only
    t.push_back({"heartbeat", heartbeat, hz});
    t.push_back({"diagnostic", shape_of(layout.diagnostic, can), hz});
  }
  return t;
}

BusBudget evaluate_bus_budget(const Settings& settings, std::optional<CanBitrates> kernel) {
  BusBudget b;
  if (kernel && kernel->nominal_bps > 0) {
    b.bitrates = *kernel;
    b.bitrate_source = "the kernel";
  } else if (settings.can.bitrate_bps > 0) {
    b.bitrates.nominal_bps = settings.can.bitrate_bps;
    b.bitrate_source = "can.bitrate_bps";
  } else {
    b.bitrate_source = "unknown";
  }
  b.traffic = configured_can_traffic(settings);
  b.load = protocol::can_bus_load(b.traffic, b.bitrates.nominal_bps, b.bitrates.data_bps);
  std::string items;
  for (const protocol::CanTrafficItem& t : b.traffic) {
    if (!items.empty()) items += ", ";
    items += std::string(t.name) + format(" %g/s", t.frames_per_s);
  }
  b.summary = "CAN bus budget on " + settings.can.interface +
              format(": %.0f frames/s (", b.load.frames_per_s) + items +
              format("), %.2f-%.2f Mbit/s with stuffing", b.load.unstuffed_bits_per_s / 1e6,
                     b.load.worst_bits_per_s / 1e6);
  if (b.bitrates.nominal_bps == 0) {
    b.verdict = BusBudgetVerdict::kUnknownBitrate;
    b.summary +=
        "; the bit rate is unknown (the kernel reports none for this interface, e.g. a vcan, and "
        "can.bitrate_bps is 0): the load is not judged";
    return b;
  }
  b.summary += format(", at most %.1f %% of %u bit/s (", 100.0 * b.load.load,
                      static_cast<unsigned>(b.bitrates.nominal_bps)) +
               std::string(b.bitrate_source) + ")";
  if (b.bitrates.data_bps > 0) {
    b.summary += format(", data bit rate %u bit/s", static_cast<unsigned>(b.bitrates.data_bps));
  }
  if (b.load.load > kBusLoadRefuse) {
    if (settings.can.allow_bus_load_over_90_percent) {
      b.verdict = BusBudgetVerdict::kForced;
      b.summary +=
          "; above 90 %, allowed by can.allow_bus_load_over_90_percent: other nodes' "
          "frames will be delayed or lost";
    } else {
      b.verdict = BusBudgetVerdict::kRefused;
      b.summary +=
          "; above 90 %: refused (lower the rate with can.mode = \"decimated\" or "
          "\"averaged\", set can.z_frame = false, raise the bit rate, or set "
          "can.allow_bus_load_over_90_percent = true)";
    }
  } else if (b.load.load > kBusLoadWarn) {
    b.verdict = BusBudgetVerdict::kHigh;
    b.summary += "; above 50 %: little room for the other nodes' traffic";
  } else {
    b.verdict = BusBudgetVerdict::kOk;
  }
  return b;
}

}  // namespace gyrogate::config
