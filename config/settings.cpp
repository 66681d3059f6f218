#include "config/settings.hpp"

#include "protocol/frame_presets.hpp"

namespace gyrogate::config {

std::string_view to_string(CanTxMode mode) {
  switch (mode) {
    case CanTxMode::kEverySample:
      return "every_sample";
    case CanTxMode::kDecimated:
      return "decimated";
    case CanTxMode::kAveraged:
      return "averaged";
    case CanTxMode::kSync:
      return "sync";
  }
  return "?";
}

std::string_view to_string(LogLevel level) {
  switch (level) {
    case LogLevel::kTrace:
      return "trace";
    case LogLevel::kDebug:
      return "debug";
    case LogLevel::kInfo:
      return "info";
    case LogLevel::kWarn:
      return "warn";
    case LogLevel::kError:
      return "error";
    case LogLevel::kCritical:
      return "critical";
    case LogLevel::kOff:
      return "off";
  }
  return "?";
}

protocol::FrameLayout resolved_frame_layout(const FrameSettings& frame) {
  if (frame.layout.has_value()) return *frame.layout;
  return protocol::find_frame_preset(frame.preset).value_or(protocol::FrameLayout{});
}

protocol::CanLayout can_layout(const CanSettings& can) {
  protocol::CanLayoutParams p;
  p.ids.rate = can.rate_id;
  p.ids.rate_z = can.rate_z_id;
  p.ids.aux = can.aux_id;
  p.ids.heartbeat = can.heartbeat_id;
  p.ids.error = can.error_id;
  p.ids.diagnostic = can.diagnostic_id;
  p.ids.extended = can.extended_ids;
  p.aux_period_ms = can.aux_period_ms;
  p.heartbeat_period_ms = can.heartbeat_period_ms;
  return protocol::make_can_layout(p);
}

}  // namespace gyrogate::config
