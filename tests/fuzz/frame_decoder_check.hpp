// The invariants of the frame_decoder fuzz target, shared with tests/protocol/fuzz_regressions.
//
// Input: bytes 0-1 choose how the stream is cut (the seed of the split generator), byte 2 how
// small the pieces are; the bytes after them are the stream. For each preset of
// protocol/frame_presets.hpp the stream goes through a FrameDecoder in one piece and, in a second
// decoder, in pieces with output spans of 1 to 4 samples. Checked:
// - after every feed(): the byte balance of frame_decoder.hpp (bytes_fed = good_frames * length
//   + suffix bytes + bytes_skipped + buffered_bytes(), 0 <= suffix bytes <= good_frames * suffix
//   size), buffered_bytes() < length, false_syncs + damaged frames <= bytes_skipped, nothing
//   damaged or lost before the first good frame, the FeedResult (it consumes everything unless
//   `out` is full, never more than it was given, always makes progress), counters never decrease,
//   bytes_fed and good_frames advance by what the call reports;
// - every decoded sample: rates and temperature finite, has_* flags as the layout says;
// - both decoders hand back the same samples and end with the same counters and buffer;
// - restart_stream() at a cut keeps the balance (the buffered bytes become skipped bytes);
// - every decoded sample re-encoded with FrameEncoder decodes to itself (the counter modulo its
//   modulus), unsaturated;
// - a clean stream of 4 encoded frames with one byte of frame 1 or 2 corrupted (outside the
//   sync bytes) gives exactly 3 good frames, one damaged frame and one lost frame.
//
// Pure: no I/O, no global state. Returns std::nullopt when every invariant holds, else what
// failed, naming the preset and the values.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "protocol/frame_decoder.hpp"
#include "protocol/frame_encoder.hpp"
#include "protocol/frame_presets.hpp"

namespace gyrogate::fuzz {
namespace frame_decoder_detail {

using protocol::FrameDecoder;
using protocol::FrameDecoderCounters;
using protocol::FrameFieldRole;
using protocol::FrameLayout;
using protocol::GyroSample;

// splitmix64: the cuts and the corruption, reproducible from the input alone.
class SplitRng {
 public:
  explicit SplitRng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }

 private:
  std::uint64_t state_;
};

inline std::string counters_text(const FrameDecoder& d) {
  const FrameDecoderCounters& c = d.counters();
  return "bytes_fed " + std::to_string(c.bytes_fed) + ", good_frames " +
         std::to_string(c.good_frames) + ", bytes_skipped " + std::to_string(c.bytes_skipped) +
         ", buffered " + std::to_string(d.buffered_bytes()) + ", lost_frames " +
         std::to_string(c.lost_frames) + ", bad_checksums " + std::to_string(c.bad_checksums) +
         ", bad_trailers " + std::to_string(c.bad_trailers) + ", bad_values " +
         std::to_string(c.bad_values) + ", false_syncs " + std::to_string(c.false_syncs);
}

// The byte balance documented in frame_decoder.hpp.
inline std::optional<std::string> check_balance(const FrameDecoder& d, const std::string& where) {
  const FrameDecoderCounters& c = d.counters();
  const std::uint64_t length = d.layout().length;
  if (d.buffered_bytes() >= length) {
    return where + ": buffered_bytes() " + std::to_string(d.buffered_bytes()) +
           " is not below the frame length (" + counters_text(d) + ")";
  }
  const std::uint64_t accounted = c.good_frames * length + c.bytes_skipped + d.buffered_bytes();
  if (accounted > c.bytes_fed) {
    return where +
           ": good_frames * length + bytes_skipped + buffered = " + std::to_string(accounted) +
           " exceeds bytes_fed (" + counters_text(d) + ")";
  }
  // Every failed candidate skips its first byte; before the first good frame every failure is
  // a false sync, and no frame can be lost.
  if (c.false_syncs + c.damaged_frames() > c.bytes_skipped) {
    return where + ": more failed candidates than skipped bytes (" + counters_text(d) + ")";
  }
  if (c.good_frames == 0 && (c.damaged_frames() != 0 || c.lost_frames != 0)) {
    return where + ": damaged or lost frames before the first good frame (" + counters_text(d) +
           ")";
  }
  const std::uint64_t suffix = c.bytes_fed - accounted;
  const std::uint64_t max_suffix = c.good_frames * d.layout().optional_suffix.size();
  if (suffix > max_suffix) {
    return where + ": " + std::to_string(suffix) + " bytes unaccounted for, more than " +
           std::to_string(max_suffix) + " suffix bytes (" + counters_text(d) + ")";
  }
  return std::nullopt;
}

inline std::optional<std::string> check_sample(const GyroSample& s, const FrameLayout& layout,
                                               const std::string& where) {
  if (!std::isfinite(s.rate_x_dps) || !std::isfinite(s.rate_y_dps) ||
      !std::isfinite(s.rate_z_dps) || !std::isfinite(s.temp_degC)) {
    return where + ": a decoded sample is not finite (rate_x " + std::to_string(s.rate_x_dps) +
           ", rate_y " + std::to_string(s.rate_y_dps) + ", rate_z " + std::to_string(s.rate_z_dps) +
           ", temp " + std::to_string(s.temp_degC) + ")";
  }
  const auto has = [&layout](FrameFieldRole role) { return layout.field_for(role) != nullptr; };
  if (s.has_rate_y != has(FrameFieldRole::kRateY) || s.has_rate_z != has(FrameFieldRole::kRateZ) ||
      s.has_temp != has(FrameFieldRole::kTemperature) ||
      s.has_counter != has(FrameFieldRole::kCounter) ||
      s.has_status != has(FrameFieldRole::kStatus) ||
      s.has_latency != has(FrameFieldRole::kLatency)) {
    return where + ": the has_* flags of a decoded sample do not match the layout";
  }
  return std::nullopt;
}

inline bool same_sample(const GyroSample& a, const GyroSample& b) {
  return a.rate_x_dps == b.rate_x_dps && a.rate_y_dps == b.rate_y_dps &&
         a.rate_z_dps == b.rate_z_dps && a.temp_degC == b.temp_degC && a.counter == b.counter &&
         a.status == b.status && a.latency_us == b.latency_us && a.has_rate_y == b.has_rate_y &&
         a.has_rate_z == b.has_rate_z && a.has_temp == b.has_temp &&
         a.has_counter == b.has_counter && a.has_status == b.has_status &&
         a.has_latency == b.has_latency;
}

inline bool no_counter_decreased(const FrameDecoderCounters& before,
                                 const FrameDecoderCounters& after) {
  return after.bytes_fed >= before.bytes_fed && after.good_frames >= before.good_frames &&
         after.bytes_skipped >= before.bytes_skipped && after.lost_frames >= before.lost_frames &&
         after.bad_checksums >= before.bad_checksums && after.bad_trailers >= before.bad_trailers &&
         after.bad_values >= before.bad_values && after.false_syncs >= before.false_syncs;
}

inline std::uint64_t counter_modulus(const FrameLayout& layout) {
  const protocol::FrameField* c = layout.field_for(FrameFieldRole::kCounter);
  if (c == nullptr) return 0;
  return c->counter_modulus != 0 ? c->counter_modulus
                                 : std::uint64_t{1} << (8 * protocol::field_size_bytes(c->type));
}

// The stream in pieces of 1..max_piece bytes, each fed with output spans of 1..4 samples.
inline std::optional<std::string> feed_in_pieces(FrameDecoder& d,
                                                 std::span<const std::uint8_t> stream,
                                                 SplitRng& rng, std::size_t max_piece,
                                                 std::vector<GyroSample>* samples,
                                                 const std::string& where) {
  std::array<GyroSample, 4> out;
  std::size_t pos = 0;
  while (pos < stream.size()) {
    const std::size_t piece = std::min(stream.size() - pos, 1 + rng.below(max_piece));
    std::span<const std::uint8_t> bytes = stream.subspan(pos, piece);
    while (!bytes.empty()) {
      const std::size_t room = 1 + rng.below(out.size());
      const FrameDecoderCounters before = d.counters();
      const FrameDecoder::FeedResult r = d.feed(bytes, std::span<GyroSample>(out).first(room));
      const std::string at = where + " (stream byte " + std::to_string(pos) + ", " +
                             std::to_string(bytes.size()) + " bytes, room " + std::to_string(room) +
                             ")";
      if (r.bytes_consumed > bytes.size() || r.samples > room) {
        return at + ": feed() reports " + std::to_string(r.bytes_consumed) + " bytes and " +
               std::to_string(r.samples) + " samples";
      }
      if (r.samples < room && r.bytes_consumed != bytes.size()) {
        return at + ": feed() stopped after " + std::to_string(r.bytes_consumed) +
               " bytes with room left";
      }
      if (r.bytes_consumed == 0 && r.samples == 0) return at + ": feed() made no progress";
      const FrameDecoderCounters& after = d.counters();
      if (!no_counter_decreased(before, after)) return at + ": a counter decreased";
      if (after.bytes_fed != before.bytes_fed + r.bytes_consumed ||
          after.good_frames != before.good_frames + r.samples) {
        return at + ": bytes_fed or good_frames did not advance by the FeedResult (" +
               counters_text(d) + ")";
      }
      if (auto e = check_balance(d, at)) return e;
      for (std::size_t i = 0; i < r.samples; ++i) {
        if (auto e = check_sample(out[i], d.layout(), at)) return e;
        samples->push_back(out[i]);
      }
      bytes = bytes.subspan(r.bytes_consumed);
    }
    pos += piece;
  }
  return std::nullopt;
}

// Frame `which` of 4 clean frames damaged in one byte outside its sync bytes.
inline std::optional<std::string> check_one_damaged_frame(const FrameLayout& layout, SplitRng& rng,
                                                          const std::string& where) {
  const protocol::FrameEncoder encoder(layout);
  const std::uint64_t modulus = counter_modulus(layout);
  const protocol::FrameField* counter = layout.field_for(FrameFieldRole::kCounter);
  const std::uint64_t step = counter != nullptr ? counter->counter_step : 1;
  std::vector<std::uint8_t> stream;
  for (std::uint64_t i = 0; i < 4; ++i) {
    GyroSample s;
    s.rate_x_dps = static_cast<double>(static_cast<int>(rng.below(80001)) - 40000) * 0.01;
    s.rate_y_dps = static_cast<double>(static_cast<int>(rng.below(80001)) - 40000) * 0.01;
    s.rate_z_dps = static_cast<double>(static_cast<int>(rng.below(80001)) - 40000) * 0.01;
    s.temp_degC = static_cast<double>(static_cast<int>(rng.below(101)) - 20);
    s.counter = static_cast<std::uint32_t>(modulus != 0 ? (i * step) % modulus : 0);
    s.status = static_cast<std::uint16_t>(rng.below(256));
    s.latency_us = static_cast<std::uint32_t>(rng.below(1000));
    encoder.append(s, stream);
  }
  const std::size_t length = layout.length;
  const std::size_t which = 1 + rng.below(2);
  const std::size_t byte = layout.sync.size() + rng.below(length - layout.sync.size());
  const auto flip = static_cast<std::uint8_t>(1 + rng.below(255));
  stream[which * length + byte] ^= flip;

  FrameDecoder d(layout);
  std::size_t samples = 0;
  d.feed(std::span<const std::uint8_t>(stream), [&samples](const GyroSample&) { ++samples; });
  const FrameDecoderCounters& c = d.counters();
  const std::string at = where + ": 4 frames, frame " + std::to_string(which) + " byte " +
                         std::to_string(byte) + " xor " + std::to_string(flip);
  if (samples != 3 || c.good_frames != 3 || c.damaged_frames() != 1 ||
      (counter != nullptr && c.lost_frames != 1)) {
    return at + ": expected 3 good frames, 1 damaged, 1 lost (" + counters_text(d) + ")";
  }
  return check_balance(d, at);
}

// The checks that hold for any valid layout: one piece against pieces, the balance, the samples,
// restart_stream(). Hands back the samples decoded in one piece.
inline std::optional<std::string> check_decoding(const FrameLayout& layout,
                                                 std::span<const std::uint8_t> stream,
                                                 SplitRng& rng, std::size_t max_piece,
                                                 std::vector<GyroSample>* samples) {
  const std::string where = layout.name;
  // In one piece.
  FrameDecoder whole(layout);
  std::vector<GyroSample> whole_samples;
  whole.feed(stream, [&whole_samples](const GyroSample& s) { whole_samples.push_back(s); });
  if (whole.counters().bytes_fed != stream.size()) {
    return where + ": bytes_fed " + std::to_string(whole.counters().bytes_fed) + " after " +
           std::to_string(stream.size()) + " bytes";
  }
  if (whole.counters().good_frames != whole_samples.size()) {
    return where + ": good_frames " + std::to_string(whole.counters().good_frames) + " but " +
           std::to_string(whole_samples.size()) + " samples";
  }
  if (auto e = check_balance(whole, where + " in one piece")) return e;
  for (const GyroSample& s : whole_samples) {
    if (auto e = check_sample(s, layout, where + " in one piece")) return e;
  }

  // In pieces: the same samples and counters.
  FrameDecoder pieces(layout);
  std::vector<GyroSample> piece_samples;
  if (auto e =
          feed_in_pieces(pieces, stream, rng, max_piece, &piece_samples, where + " in pieces")) {
    return e;
  }
  if (piece_samples.size() != whole_samples.size()) {
    return where + ": " + std::to_string(piece_samples.size()) + " samples in pieces, " +
           std::to_string(whole_samples.size()) + " in one piece";
  }
  for (std::size_t i = 0; i < whole_samples.size(); ++i) {
    if (!same_sample(piece_samples[i], whole_samples[i])) {
      return where + ": sample " + std::to_string(i) + " differs between pieces and one piece";
    }
  }
  if (!(pieces.counters() == whole.counters()) ||
      pieces.buffered_bytes() != whole.buffered_bytes()) {
    return where + ": counters differ, in pieces (" + counters_text(pieces) + ") and in one (" +
           counters_text(whole) + ")";
  }

  // An interruption at a cut: the balance still holds.
  if (!stream.empty()) {
    const std::size_t cut = rng.below(stream.size() + 1);
    FrameDecoder restarted(layout);
    restarted.feed(stream.first(cut), [](const GyroSample&) {});
    restarted.restart_stream();
    if (restarted.buffered_bytes() != 0) return where + ": bytes buffered after restart_stream()";
    if (auto e = check_balance(restarted, where + " restart_stream() at " + std::to_string(cut))) {
      return e;
    }
    restarted.feed(stream.subspan(cut), [](const GyroSample&) {});
    if (auto e =
            check_balance(restarted, where + " after restart_stream() at " + std::to_string(cut))) {
      return e;
    }
  }
  *samples = std::move(whole_samples);
  return std::nullopt;
}

// For the presets, whose every byte is covered by the checksum or the trailer and whose scales
// re-encode exactly, also: decoded samples survive re-encoding, one damaged frame is one.
inline std::optional<std::string> check_preset(const FrameLayout& layout,
                                               std::span<const std::uint8_t> stream,
                                               std::uint64_t seed, std::size_t max_piece) {
  const std::string where = layout.name;
  SplitRng rng(seed);
  std::vector<GyroSample> whole_samples;
  if (auto e = check_decoding(layout, stream, rng, max_piece, &whole_samples)) return e;

  // Decoded samples survive re-encoding.
  const protocol::FrameEncoder encoder(layout);
  const std::uint64_t modulus = counter_modulus(layout);
  for (std::size_t i = 0; i < whole_samples.size() && i < 16; ++i) {
    GyroSample expected = whole_samples[i];
    if (modulus != 0) expected.counter = static_cast<std::uint32_t>(expected.counter % modulus);
    std::vector<std::uint8_t> frame;
    const protocol::EncodeReport report = encoder.append(whole_samples[i], frame);
    if (report.saturated())
      return where + ": re-encoding decoded sample " + std::to_string(i) + " saturated";
    FrameDecoder again(layout);
    std::vector<GyroSample> decoded;
    again.feed(std::span<const std::uint8_t>(frame),
               [&decoded](const GyroSample& s) { decoded.push_back(s); });
    if (decoded.size() != 1 || !same_sample(decoded[0], expected)) {
      return where + ": decoded sample " + std::to_string(i) +
             " re-encoded does not decode to itself";
    }
  }

  return check_one_damaged_frame(layout, rng, where);
}

}  // namespace frame_decoder_detail

inline std::optional<std::string> check_frame_decoder(std::span<const std::uint8_t> input) {
  using namespace frame_decoder_detail;
  constexpr std::size_t kControlBytes = 3;
  constexpr std::array<std::size_t, 6> kMaxPieces = {1, 2, 5, 17, 64, 400};
  std::uint64_t seed = input.size();
  std::size_t max_piece = 17;
  std::span<const std::uint8_t> stream = input;
  if (input.size() >= kControlBytes) {
    seed = seed * 65536 + input[0] * 256U + input[1];
    max_piece = kMaxPieces[input[2] % kMaxPieces.size()];
    stream = input.subspan(kControlBytes);
  }
  for (const auto& layout : {protocol::stim300_rate_layout(), protocol::kvh_dsp1760_layout(),
                             protocol::epson_g370pdf1_burst_layout()}) {
    if (auto e = check_preset(layout, stream, seed, max_piece)) return e;
  }
  return std::nullopt;
}

}  // namespace gyrogate::fuzz
