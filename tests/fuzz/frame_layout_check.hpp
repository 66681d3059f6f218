// The invariants of the frame_layout fuzz target (the declarative frame layout parser), shared
// with tests/protocol/fuzz_regressions.
//
// Input: TOML text inserted under a [frame.layout] table header and given to
// config::load_settings(). When it is accepted:
// - the settings hold a layout, which passes FrameLayout::validate(), and validate_settings();
// - to_toml() -> load_settings() gives equal settings (operator==), and to_toml() of those is
//   the same text;
// - FrameDecoder and FrameEncoder accept the layout, and two encoded frames whose values are the
//   fields' physical offsets (raw 0), followed by the optional suffix, decode as exactly those two
//   samples: no byte skipped or left over, no damaged or lost frame, no false sync;
// - the decoder invariants that hold for any layout (frame_decoder_check.hpp, check_decoding:
//   the byte balance, one piece against pieces, finite samples, restart_stream()) on a stream
//   of such frames, the input's bytes, and such frames again.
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
#include <vector>

#include "config/settings.hpp"
#include "frame_decoder_check.hpp"
#include "protocol/frame_decoder.hpp"
#include "protocol/frame_encoder.hpp"

namespace gyrogate::fuzz {
namespace frame_layout_detail {

using protocol::FrameFieldRole;
using protocol::FrameLayout;
using protocol::GyroSample;

// Settings accepted once must survive to_toml() -> load_settings() unchanged.
inline std::optional<std::string> check_round_trip(const config::Settings& settings) {
  const std::string text = config::to_toml(settings);
  const Expected<config::Settings> again = config::load_settings(text, "to_toml");
  if (!again.ok()) {
    return "to_toml() output does not load: " + again.error().message() + "\n" + text;
  }
  if (!(again.value() == settings))
    return "to_toml() -> load_settings() changed the settings\n" + text;
  if (config::to_toml(again.value()) != text) return "to_toml() is not stable\n" + text;
  return std::nullopt;
}

inline double offset_of(const FrameLayout& layout, FrameFieldRole role) {
  const protocol::FrameField* f = layout.field_for(role);
  return f != nullptr ? f->physical_offset : 0.0;
}

// A sample whose values are the fields' physical offsets: raw 0 in every field.
inline GyroSample raw_zero_sample(const FrameLayout& layout) {
  GyroSample s;
  s.rate_x_dps = offset_of(layout, FrameFieldRole::kRateX);
  s.rate_y_dps = offset_of(layout, FrameFieldRole::kRateY);
  s.rate_z_dps = offset_of(layout, FrameFieldRole::kRateZ);
  s.temp_degC = offset_of(layout, FrameFieldRole::kTemperature);
  return s;
}

// Two frames of raw 0 values, the second one counter_step on, each followed by the optional
// suffix. Precondition: layout.validate() is std::nullopt.
inline std::vector<std::uint8_t> encoded_frames(const FrameLayout& layout,
                                                bool* saturated = nullptr) {
  const protocol::FrameEncoder encoder(layout, /*append_optional_suffix=*/true);
  const protocol::FrameField* counter = layout.field_for(FrameFieldRole::kCounter);
  const GyroSample s = raw_zero_sample(layout);
  GyroSample next = s;
  if (counter != nullptr) next.counter = counter->counter_step;
  std::vector<std::uint8_t> stream;
  const protocol::EncodeReport first = encoder.append(s, stream);
  const protocol::EncodeReport second = encoder.append(next, stream);
  if (saturated != nullptr) *saturated = first.saturated() || second.saturated();
  return stream;
}

// The layout with every temperature field after the first made role other. With several, the
// encoder writes the one temperature into each (their raw values then differ, and may not fit),
// so "raw 0 everywhere" is only reachable for one of them.
inline FrameLayout with_one_temperature(FrameLayout layout) {
  bool seen = false;
  for (protocol::FrameField& f : layout.fields) {
    if (f.role != FrameFieldRole::kTemperature) continue;
    if (seen) f.role = FrameFieldRole::kOther;
    seen = true;
  }
  return layout;
}

// Two frames of raw 0 values through the layout's encoder and decoder.
inline std::optional<std::string> check_codec(const FrameLayout& original) {
  const FrameLayout layout = with_one_temperature(original);
  try {
    protocol::FrameDecoder decoder(layout);
    const GyroSample s = raw_zero_sample(layout);
    bool saturated = false;
    const std::vector<std::uint8_t> stream = encoded_frames(layout, &saturated);
    if (saturated) return std::string("encoding raw 0 saturated");
    if (stream.size() != 2 * (layout.length + layout.optional_suffix.size())) {
      return "encoder wrote " + std::to_string(stream.size()) + " bytes for two frames";
    }
    std::vector<GyroSample> decoded;
    decoder.feed(std::span<const std::uint8_t>(stream),
                 [&decoded](const GyroSample& d) { decoded.push_back(d); });
    const protocol::FrameDecoderCounters& c = decoder.counters();
    if (decoded.size() != 2 || c.good_frames != 2 || c.bytes_skipped != 0 ||
        decoder.buffered_bytes() != 0 || c.damaged_frames() != 0 || c.lost_frames != 0 ||
        c.false_syncs != 0 || c.bytes_fed != stream.size()) {
      return "two encoded frames decode as " + std::to_string(decoded.size()) +
             " samples (good_frames " + std::to_string(c.good_frames) + ", bytes_skipped " +
             std::to_string(c.bytes_skipped) + ", buffered " +
             std::to_string(decoder.buffered_bytes()) + ", damaged " +
             std::to_string(c.damaged_frames()) + ", lost " + std::to_string(c.lost_frames) +
             ", false_syncs " + std::to_string(c.false_syncs) + ")";
    }
    for (const GyroSample& d : decoded) {
      if (d.rate_x_dps != s.rate_x_dps || d.rate_y_dps != s.rate_y_dps ||
          d.rate_z_dps != s.rate_z_dps || d.temp_degC != s.temp_degC) {
        return std::string("a frame of raw 0 values does not decode to the physical offsets");
      }
    }
  } catch (const std::exception& e) {
    return std::string("decoder or encoder refused a validated layout: ") + e.what();
  }
  return std::nullopt;
}

}  // namespace frame_layout_detail

inline std::optional<std::string> check_frame_layout(std::span<const std::uint8_t> input) {
  using namespace frame_layout_detail;
  std::string text = "[frame.layout]\n";
  text.append(reinterpret_cast<const char*>(input.data()), input.size());
  const Expected<config::Settings> loaded = config::load_settings(text, "fuzz.toml");
  if (!loaded.ok()) {
    if (loaded.error().what.empty())
      return "a rejection without a message at " + loaded.error().where;
    return std::nullopt;
  }
  const config::Settings& settings = loaded.value();
  if (!settings.frame.layout.has_value()) return std::string("accepted without frame.layout");
  const FrameLayout& layout = *settings.frame.layout;
  if (auto e = layout.validate()) return "accepted a layout that fails validate(): " + *e;
  if (const Status s = config::validate_settings(settings); !s.ok()) {
    return "accepted settings that fail validate_settings(): " + s.error().message();
  }
  if (auto e = check_round_trip(settings)) return e;
  if (auto e = check_codec(layout)) return e;
  // The decoder invariants of frame_decoder_check.hpp for this layout, on its own frames around
  // the input's bytes.
  std::vector<std::uint8_t> stream = encoded_frames(layout);
  stream.insert(stream.end(), input.begin(), input.end());
  const std::vector<std::uint8_t> tail = encoded_frames(layout);
  stream.insert(stream.end(), tail.begin(), tail.end());
  frame_decoder_detail::SplitRng rng(input.size());
  std::vector<GyroSample> samples;
  return frame_decoder_detail::check_decoding(layout, stream, rng, 1 + input.size() % 23, &samples);
}

}  // namespace gyrogate::fuzz
