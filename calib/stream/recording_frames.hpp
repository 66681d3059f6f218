// The frames a simulated gyro sends for a recording: frame k carries sample k mod n of the
// recording (n samples), so a stream may loop over the recording for ever while the frame counter
// keeps counting. Pure: no I/O, no clock; the bytes of frame k depend on k only.
//
// What frame k carries (protocol/gyro_sample.hpp, protocol/frame_encoder.hpp):
// - rate_x_dps, rate_y_dps: the recording's raw_x_dps, raw_y_dps of sample k mod n (what the
//   gyro measured, not the turntable reference).
// - rate_z_dps: raw_z_dps of that sample when the recording has z (has_z) and the layout a rate_z
//   field; 0 in a layout's rate_z field for a two-axis recording; left out (has_rate_z false)
//   when the layout has no rate_z field.
// - temp_degC: temp_degC of that sample.
// - counter: (k * counter_step) mod counter_modulus of the layout's counter field, i.e. it
//   advances by the field's counter_step per frame as the decoder expects; 0 without a counter.
// - status: the layout's "all OK" value (ok_status_for_layout), latency 0.
// Values outside a field's range are clamped by the encoder and counted (append()).
//
// Immutable after make(): every member may be called from any number of threads at once. It
// keeps its own copy of the columns it needs, so the recording may go away after make().
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "base/expected.hpp"
#include "protocol/frame_encoder.hpp"
#include "protocol/frame_layout.hpp"
#include "protocol/gyro_sample.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::calib {

// The status value a healthy gyro sends in `layout`'s status field: the field's status_ok_value
// (protocol/frame_layout.hpp; the presets set it: STIM300 0, KVH 0x03 = X and Y valid, Epson 0
// = EA clear), which passes the field's status_ok() rule; 0 without a status field.
[[nodiscard]] std::uint16_t ok_status_for_layout(const protocol::FrameLayout& layout);

class RecordingFrames {
 public:
  // Errors: an empty recording (where "recording"), a recording whose columns differ in size
  // (raw_z_dps included when has_z), a layout that does not validate (where "frame layout 'NAME'").
  [[nodiscard]] static Expected<RecordingFrames> make(const protocol::Recording& recording,
                                                      const protocol::FrameLayout& layout);

  // Samples of the recording: frames per pass over it.
  [[nodiscard]] std::size_t samples() const { return rate_x_dps_.size(); }
  // Bytes of every frame (the layout length; no optional suffix).
  [[nodiscard]] std::size_t frame_size() const { return encoder_.encoded_size(); }
  [[nodiscard]] const protocol::FrameLayout& layout() const { return encoder_.layout(); }

  // The sample frame `frame_index` carries (see the top of this file).
  [[nodiscard]] protocol::GyroSample sample(std::uint64_t frame_index) const;

  // Appends the bytes of frames first, first + 1, ..., first + count - 1 to `out`. Returns how
  // many of them had a value clamped to its field's range.
  std::size_t append(std::uint64_t first, std::size_t count, std::vector<std::uint8_t>& out) const;

 private:
  RecordingFrames(const protocol::FrameLayout& layout, const protocol::Recording& recording);

  protocol::FrameEncoder encoder_;
  std::vector<double> rate_x_dps_;
  std::vector<double> rate_y_dps_;
  std::vector<double> rate_z_dps_;  // empty: the recording has no z, or the layout no rate_z
  std::vector<double> temp_degC_;
  // The accelerometer's columns [g]; empty: the recording has none, or the layout no acc roles
  // (then a layout with them is sent 0 g).
  std::vector<double> acc_x_g_, acc_y_g_, acc_z_g_;
  bool layout_has_rate_z_ = false;
  bool layout_has_acc_ = false;
  std::uint64_t counter_modulus_ = 0;  // 0: the layout has no counter
  std::uint64_t counter_step_ = 1;
  std::uint16_t ok_status_ = 0;
};

}  // namespace gyrogate::calib
