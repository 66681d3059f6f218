#include "calib/stream/recording_frames.hpp"

#include <span>
#include <string>

namespace gyrogate::calib {

std::uint16_t ok_status_for_layout(const protocol::FrameLayout& layout) {
  const protocol::FrameField* status = layout.field_for(protocol::FrameFieldRole::kStatus);
  return status != nullptr ? status->status_ok_value : 0;
}

Expected<RecordingFrames> RecordingFrames::make(const protocol::Recording& recording,
                                                const protocol::FrameLayout& layout) {
  if (recording.size() == 0) return Error{"recording", "has no samples to stream"};
  if (recording.raw_x_dps.size() != recording.size() ||
      recording.raw_y_dps.size() != recording.size() ||
      recording.temp_degC.size() != recording.size() ||
      (recording.has_z && recording.raw_z_dps.size() != recording.size())) {
    return Error{"recording", "columns differ in size (time_s has " +
                                  std::to_string(recording.size()) + " rows)"};
  }
  if (auto error = layout.validate()) return Error{"frame layout '" + layout.name + "'", *error};
  return RecordingFrames(layout, recording);
}

RecordingFrames::RecordingFrames(const protocol::FrameLayout& layout,
                                 const protocol::Recording& recording)
    : encoder_(layout),
      rate_x_dps_(recording.raw_x_dps),
      rate_y_dps_(recording.raw_y_dps),
      temp_degC_(recording.temp_degC),
      layout_has_rate_z_(layout.field_for(protocol::FrameFieldRole::kRateZ) != nullptr),
      ok_status_(ok_status_for_layout(layout)) {
  if (layout_has_rate_z_ && recording.has_z) rate_z_dps_ = recording.raw_z_dps;
  layout_has_acc_ = layout.field_for(protocol::FrameFieldRole::kAccX) != nullptr;
  if (layout_has_acc_ && recording.has_acc) {
    acc_x_g_ = recording.acc_x_g;
    acc_y_g_ = recording.acc_y_g;
    acc_z_g_ = recording.acc_z_g;
  }
  if (const protocol::FrameField* c = layout.field_for(protocol::FrameFieldRole::kCounter)) {
    counter_modulus_ = c->counter_modulus != 0
                           ? c->counter_modulus
                           : std::uint64_t{1} << (8 * protocol::field_size_bytes(c->type));
    counter_step_ = c->counter_step;
  }
}

protocol::GyroSample RecordingFrames::sample(std::uint64_t frame_index) const {
  const std::size_t i = static_cast<std::size_t>(frame_index % rate_x_dps_.size());
  protocol::GyroSample s;
  s.rate_x_dps = rate_x_dps_[i];
  s.rate_y_dps = rate_y_dps_[i];
  s.rate_z_dps = rate_z_dps_.empty() ? 0.0 : rate_z_dps_[i];
  s.temp_degC = temp_degC_[i];
  s.has_rate_y = true;
  s.has_rate_z = layout_has_rate_z_;
  s.has_temp = true;
  if (!acc_x_g_.empty()) {
    s.acc_x_g = acc_x_g_[i];
    s.acc_y_g = acc_y_g_[i];
    s.acc_z_g = acc_z_g_[i];
  }
  s.has_acc = layout_has_acc_;
  if (counter_modulus_ != 0) {
    // Both factors are below 2^32 (the modulus fits the field, at most 32 bits): no overflow.
    s.counter = static_cast<std::uint32_t>((frame_index % counter_modulus_) * counter_step_ %
                                           counter_modulus_);
    s.has_counter = true;
  }
  s.status = ok_status_;
  s.has_status = layout().field_for(protocol::FrameFieldRole::kStatus) != nullptr;
  return s;
}

std::size_t RecordingFrames::append(std::uint64_t first, std::size_t count,
                                    std::vector<std::uint8_t>& out) const {
  const std::size_t size = frame_size();
  std::size_t at = out.size();
  out.resize(at + count * size);
  std::size_t saturated = 0;
  for (std::size_t j = 0; j < count; ++j, at += size) {
    const protocol::EncodeReport r =
        encoder_.encode(sample(first + j), std::span<std::uint8_t>(out.data() + at, size));
    if (r.saturated()) ++saturated;
  }
  return saturated;
}

}  // namespace gyrogate::calib
