#include "calib/stream/frame_pacing.hpp"

#include <algorithm>
#include <cmath>

namespace gyrogate::calib {

PacingSchedule::PacingSchedule(double rate_hz, Nanoseconds start, Nanoseconds max_lag)
    : rate_hz_(rate_hz), max_lag_(max_lag), origin_time_(start) {}

PacingSchedule::Nanoseconds PacingSchedule::due_time(std::uint64_t frame) const {
  // long double: 64 significant bits, so k * 1e9 / rate is exact to well under a nanosecond for
  // any stream that could run (2^63 ns are 292 years).
  const long double frames = frame >= origin_frame_
                                 ? static_cast<long double>(frame - origin_frame_)
                                 : -static_cast<long double>(origin_frame_ - frame);
  const long double offset_ns = std::nearbyint(frames * 1e9L / static_cast<long double>(rate_hz_));
  return origin_time_ + Nanoseconds(static_cast<Nanoseconds::rep>(offset_ns));
}

std::uint64_t PacingSchedule::frames_due(Nanoseconds now) const {
  if (now < origin_time_) return origin_frame_;
  const long double elapsed_s = static_cast<long double>((now - origin_time_).count()) / 1e9L;
  auto count = origin_frame_ + static_cast<std::uint64_t>(std::floor(elapsed_s * rate_hz_)) + 1;
  // The estimate may be one off where due_time() rounded: settle it against due_time() itself.
  while (due_time(count) <= now) ++count;
  while (count > origin_frame_ + 1 && due_time(count - 1) > now) --count;
  return count;
}

PacingSchedule::Nanoseconds PacingSchedule::wake_time(std::uint64_t next_frame, Nanoseconds now,
                                                      Nanoseconds min_interval) const {
  return std::max(due_time(next_frame), now + min_interval);
}

bool PacingSchedule::rebase_if_late(std::uint64_t next_frame, Nanoseconds now) {
  if (now - due_time(next_frame) <= max_lag_) return false;
  origin_frame_ = next_frame;
  origin_time_ = now;
  return true;
}

}  // namespace gyrogate::calib
