#include "calib/stream/stream_loop.hpp"

#include <time.h>  // NOLINT(modernize-deprecated-headers): clock_gettime, clock_nanosleep

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "calib/stream/frame_pacing.hpp"

namespace gyrogate::calib {
namespace {

timespec to_timespec(std::chrono::nanoseconds t) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t.count() / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t.count() % 1'000'000'000);
  return ts;
}

}  // namespace

std::chrono::nanoseconds MonotonicClock::now() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
}

void MonotonicClock::sleep_until(std::chrono::nanoseconds t) {
  const std::chrono::nanoseconds until = std::min(t, now() + kWaitChunk);
  const timespec ts = to_timespec(until);
  // Returns EINTR when a signal handler ran: the caller looks at its stop flag then.
  ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
}

Expected<StreamTotals> stream_frames(const RecordingFrames& frames, StreamOutput& output,
                                     StreamClock& clock, const StreamLoopOptions& options,
                                     const std::atomic<bool>* stop) {
  if (options.rate_hz && !(std::isfinite(*options.rate_hz) && *options.rate_hz > 0)) {
    return Error{"rate", "the pacing rate must be finite and > 0 Hz, got " +
                             std::to_string(*options.rate_hz)};
  }
  const auto stop_requested = [stop] {
    return stop != nullptr && stop->load(std::memory_order_relaxed);
  };
  const std::uint64_t total =
      options.repeat ? std::numeric_limits<std::uint64_t>::max() : frames.samples();
  const std::size_t frame_size = frames.frame_size();
  const std::size_t batch_frames = std::max<std::size_t>(1, options.max_batch_bytes / frame_size);

  StreamTotals totals;
  std::vector<std::uint8_t> batch;
  batch.reserve(batch_frames * frame_size);
  const std::chrono::nanoseconds start = clock.now();
  std::optional<PacingSchedule> schedule;
  if (options.rate_hz) schedule.emplace(*options.rate_hz, start, options.max_lag);

  std::uint64_t next = 0;  // the next frame to send
  while (next < total) {
    if (stop_requested()) {
      totals.stopped = true;
      break;
    }
    std::uint64_t end = std::min<std::uint64_t>(total, next + batch_frames);
    std::chrono::nanoseconds wake_after{0};
    if (schedule) {
      const std::chrono::nanoseconds now = clock.now();
      if (schedule->rebase_if_late(next, now)) ++totals.rebases;
      const std::uint64_t due = schedule->frames_due(now);
      if (due <= next) {
        clock.sleep_until(schedule->wake_time(next, now, options.min_wake_interval));
        continue;
      }
      end = std::min(end, due);
      // At most one batch per min_wake_interval, also while catching up a small lag.
      wake_after = schedule->wake_time(end, now, options.min_wake_interval);
    }
    batch.clear();
    totals.saturated_frames += frames.append(next, static_cast<std::size_t>(end - next), batch);
    auto written = output.write_all(batch);
    if (!written) return written.error();
    totals.bytes += written.value().bytes_written;
    totals.frames = totals.bytes / frame_size;
    if (written.value().stopped) {
      totals.stopped = true;
      break;
    }
    next = end;
    if (schedule && next < total) clock.sleep_until(wake_after);
  }
  if (!totals.stopped) {
    auto finished = output.finish();
    if (!finished) return finished.error();
    totals.stopped = finished.value() == DrainEnd::kStopped;
  }
  totals.elapsed = clock.now() - start;
  return totals;
}

}  // namespace gyrogate::calib
