// The invariants of the settings fuzz target, shared with tests/protocol/fuzz_regressions.
//
// Input: any text, given to config::load_settings() as a TOML file. When it is accepted:
// - validate_settings() accepts the settings too;
// - to_toml() -> load_settings() gives equal settings (operator==), and to_toml() of those is
//   the same text (frame_layout_check.hpp, check_round_trip);
// - the resolved frame layout passes validate() and a FrameDecoder accepts it;
// - the CAN layout of the settings passes CanLayout::validate() (make_can_layout() promises it
//   for ids in range and distinct, which validate_settings() checks).
// A rejection must carry a message.
//
// Pure: no I/O, no global state. Returns std::nullopt when every invariant holds, else what
// failed.
#pragma once

#include <cstdint>
#include <exception>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "config/settings.hpp"
#include "frame_layout_check.hpp"
#include "protocol/frame_decoder.hpp"

namespace gyrogate::fuzz {

inline std::optional<std::string> check_settings(std::span<const std::uint8_t> input) {
  const std::string_view text(reinterpret_cast<const char*>(input.data()), input.size());
  const Expected<config::Settings> loaded = config::load_settings(text, "fuzz.toml");
  if (!loaded.ok()) {
    if (loaded.error().what.empty())
      return "a rejection without a message at " + loaded.error().where;
    return std::nullopt;
  }
  const config::Settings& settings = loaded.value();
  if (const Status s = config::validate_settings(settings); !s.ok()) {
    return "accepted settings that fail validate_settings(): " + s.error().message();
  }
  if (auto e = frame_layout_detail::check_round_trip(settings)) return e;
  const protocol::FrameLayout layout = config::resolved_frame_layout(settings.frame);
  if (auto e = layout.validate()) return "accepted a frame layout that fails validate(): " + *e;
  try {
    const protocol::FrameDecoder decoder(layout);
  } catch (const std::exception& e) {
    return std::string("FrameDecoder refused the accepted frame layout: ") + e.what();
  }
  if (auto e = config::can_layout(settings.can).validate()) {
    return "accepted CAN settings whose layout fails validate(): " + *e;
  }
  return std::nullopt;
}

}  // namespace gyrogate::fuzz
