// The last samples of a stream, newest first: the one delay line of the compensators (per axis,
// packed and per gyro). Header-only: it is on the real-time path.
//
// A line of `taps` samples is a doubled ring: each sample is written at ring[p] and
// ring[p + taps], p moving down, so ring[p + t] is the sample t ago for every t < taps and the
// history is always one contiguous span, without shifting taps samples per sample. The first
// push() after construction or reset() fills the line with its sample, as make_dataset does for
// the start of a recording (model/input_layout.hpp).
//
// Contract: taps in [1, kMaxTaps] and the same for every push() between two resets (a
// compensator's model fixes it). push() and reset() allocate nothing and never throw. A line
// belongs to one thread at a time.
#pragma once

#include <algorithm>
#include <array>
#include <cassert>
#include <cstddef>
#include <span>

namespace gyrogate::model {

template <typename Sample, int kMaxTaps>
class DelayLine {
 public:
  // Appends `now` and returns the line: result[t] is the sample t ago, t < taps.
  std::span<const Sample> push(const Sample& now, int taps) noexcept {
    assert(taps >= 1 && taps <= kMaxTaps);
    if (!filled_) {
      std::fill_n(ring_.begin(), 2 * taps, now);
      p_ = 0;
      filled_ = true;
    } else {
      p_ = p_ == 0 ? taps - 1 : p_ - 1;
      ring_[static_cast<std::size_t>(p_)] = now;
      ring_[static_cast<std::size_t>(p_ + taps)] = now;
    }
    return {ring_.data() + p_, static_cast<std::size_t>(taps)};
  }

  // Forgets the samples: the next push() fills the line.
  void reset() noexcept { filled_ = false; }

  [[nodiscard]] bool filled() const noexcept { return filled_; }

 private:
  std::array<Sample, 2 * static_cast<std::size_t>(kMaxTaps)> ring_{};
  int p_ = 0;
  bool filled_ = false;
};

}  // namespace gyrogate::model
