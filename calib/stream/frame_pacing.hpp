// When each frame of a paced stream is due: an absolute schedule, frame k at
//   origin_time + (k - origin_frame) / rate_hz
// computed from k directly, never by adding periods, so rounding never accumulates (no drift):
// frame 7 200 000 of a 2 kHz stream is due exactly 3600 s after frame 0.
//
// The schedule is restarted (rebased) only when the sender fell behind by more than max_lag, e.g.
// because nobody read the device for a while: the frame that is due then is due now, and the ones
// after it follow at the rate again, instead of a burst that would catch up the time lost. A
// real gyro does not send faster after its line was blocked either.
//
// Pure arithmetic on std::chrono::nanoseconds values of any one clock (the stream uses
// CLOCK_MONOTONIC); no clock is read here. Not thread-safe (rebase() changes it); cheap to copy.
#pragma once

#include <chrono>
#include <cstdint>

namespace gyrogate::calib {

class PacingSchedule {
 public:
  using Nanoseconds = std::chrono::nanoseconds;

  // Frame 0 is due at `start`. Precondition: rate_hz finite and > 0, max_lag >= 0.
  PacingSchedule(double rate_hz, Nanoseconds start, Nanoseconds max_lag);

  [[nodiscard]] double rate_hz() const { return rate_hz_; }

  // When frame k is due (k >= the origin frame; earlier frames give times before the origin).
  [[nodiscard]] Nanoseconds due_time(std::uint64_t frame) const;

  // How many frames are due at `now`: the smallest count c (>= the origin frame) such that frame c
  // is due after `now`, i.e. frames origin .. c - 1 are due at or before `now`.
  [[nodiscard]] std::uint64_t frames_due(Nanoseconds now) const;

  // When the sender, whose next frame to send is `next_frame`, should wake up: when that frame is
  // due, but not before now + min_interval (so a fast stream sends several frames per wake-up).
  [[nodiscard]] Nanoseconds wake_time(std::uint64_t next_frame, Nanoseconds now,
                                      Nanoseconds min_interval) const;

  // If frame `next_frame` was due more than max_lag before `now`, makes it due at `now` (the
  // frames after it follow at the rate) and returns true; else changes nothing and returns false.
  bool rebase_if_late(std::uint64_t next_frame, Nanoseconds now);

 private:
  double rate_hz_;
  Nanoseconds max_lag_;
  std::uint64_t origin_frame_ = 0;
  Nanoseconds origin_time_;
};

}  // namespace gyrogate::calib
