#include "protocol/frame_preset_detector.hpp"

#include "protocol/frame_presets.hpp"

namespace gyrogate::protocol {

FramePresetDetector::FramePresetDetector(const FrameLayout& configured) {
  for (const std::string_view name : frame_preset_names()) {
    FrameLayout layout = *find_frame_preset(name);
    FrameLayout same = configured;
    same.name = layout.name;
    if (same == layout) continue;
    candidates_.push_back(Candidate{name, FrameDecoder(layout)});
  }
}

void FramePresetDetector::feed(std::span<const std::uint8_t> bytes) {
  if (!recognised_.empty()) return;
  bytes_fed_ += bytes.size();
  for (Candidate& c : candidates_) {
    c.decoder.feed(bytes, [](const GyroSample&) {});
    if (c.decoder.counters().good_frames >= kFramesToRecognise) {
      recognised_ = c.name;
      return;
    }
  }
}

void FramePresetDetector::reset() {
  if (bytes_fed_ == 0 && recognised_.empty()) return;
  for (Candidate& c : candidates_) c.decoder.reset();
  recognised_ = {};
  bytes_fed_ = 0;
}

}  // namespace gyrogate::protocol
