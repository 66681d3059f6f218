// The clocks gateway_bench stamps with, in nanoseconds. Thread-safe.
// - monotonic_ns(): CLOCK_MONOTONIC, for durations and for pairs of user-space stamps taken in
//   this process (a write and an arrival stamped by the reader thread).
// - realtime_ns(): CLOCK_REALTIME, the clock of the kernel's socket receive timestamps
//   (SO_TIMESTAMPNS): write stamps to be compared with those use this one. It may be stepped
//   (settimeofday, NTP); no run measured here lasts long enough for slewing to matter.
#pragma once

#include <time.h>

#include <cstdint>

namespace gyrogate::bench {

inline std::int64_t clock_ns(clockid_t clock) noexcept {
  timespec t{};
  ::clock_gettime(clock, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}
inline std::int64_t monotonic_ns() noexcept { return clock_ns(CLOCK_MONOTONIC); }
inline std::int64_t realtime_ns() noexcept { return clock_ns(CLOCK_REALTIME); }

}  // namespace gyrogate::bench
