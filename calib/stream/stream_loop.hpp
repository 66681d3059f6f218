// The loop of `gyrocal simulate --stream/--pty`: sends a recording's frames to an output, as fast
// as the output takes them or paced at the recording's sample rate, once or over and over, until
// done or stopped.
//
// The loop talks to the world through two small interfaces, so a test drives it with a fake
// clock and a fake output, and gyrocal with CLOCK_MONOTONIC and a FrameStream:
// - StreamOutput: write_all() takes bytes (waiting for room itself), finish() waits until they
//   have left the device;
// - StreamClock: now() and sleep_until() on one monotonic time line.
//
// Pacing (StreamLoopOptions::rate_hz set): frame k is due at start + k / rate_hz
// (calib/stream/frame_pacing.hpp; no drift). At each wake-up the loop sends every frame that is
// due, at most max_batch_bytes per write, then sleeps until the next frame is due but at least
// min_wake_interval, so a fast stream sends a few frames per wake-up. Falling behind by more
// than max_lag (the output blocked: no reader) restarts the schedule at the frame due then, so
// frames are late but never sent in a catch-up burst, and none is skipped.
//
// Stopping: the stop flag is looked at before each batch and each sleep, and the output looks at
// it while it waits; a stop ends the loop without finish(), as a success with totals.stopped.
//
// Not thread-safe: one loop per output. The stop flag may be set from any thread or a signal
// handler.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "base/expected.hpp"
#include "calib/stream/frame_stream.hpp"
#include "calib/stream/recording_frames.hpp"

namespace gyrogate::calib {

class StreamOutput {
 public:
  virtual ~StreamOutput() = default;
  // All of `bytes`, or fewer with stopped = true; an Error ends the stream.
  [[nodiscard]] virtual Expected<WriteProgress> write_all(std::span<const std::uint8_t> bytes) = 0;
  // After the last frame: waits until the bytes have left (or the stop flag).
  [[nodiscard]] virtual Expected<DrainEnd> finish() = 0;
};

class StreamClock {
 public:
  virtual ~StreamClock() = default;
  [[nodiscard]] virtual std::chrono::nanoseconds now() = 0;
  // Sleeps until `t` on the now() time line; may return earlier (a signal, a bounded sleep):
  // the loop then looks at the time and the stop flag again.
  virtual void sleep_until(std::chrono::nanoseconds t) = 0;
};

// CLOCK_MONOTONIC; sleep_until() is clock_nanosleep(TIMER_ABSTIME) in pieces of at most
// kWaitChunk, returning early on EINTR (a signal handler ran).
class MonotonicClock final : public StreamClock {
 public:
  [[nodiscard]] std::chrono::nanoseconds now() override;
  void sleep_until(std::chrono::nanoseconds t) override;
};

// A FrameStream as a StreamOutput, waiting as `wait` says. Keeps references: both must outlive
// it.
class FrameStreamOutput final : public StreamOutput {
 public:
  FrameStreamOutput(FrameStream& stream, const WaitOptions& wait) : stream_(stream), wait_(wait) {}
  [[nodiscard]] Expected<WriteProgress> write_all(std::span<const std::uint8_t> bytes) override {
    return stream_.write_all(bytes, wait_);
  }
  [[nodiscard]] Expected<DrainEnd> finish() override { return stream_.drain(wait_); }

 private:
  FrameStream& stream_;
  const WaitOptions& wait_;
};

struct StreamLoopOptions {
  std::optional<double> rate_hz;  // pace at this rate (finite, > 0); nullopt: as fast as possible
  bool repeat = false;            // loop over the recording until stopped
  std::size_t max_batch_bytes = 16 * 1024;  // per write_all(); at least one frame is written
  std::chrono::nanoseconds min_wake_interval = std::chrono::milliseconds(1);
  std::chrono::nanoseconds max_lag = std::chrono::milliseconds(250);
};

struct StreamTotals {
  std::uint64_t frames = 0;  // whole frames written
  std::uint64_t bytes = 0;   // bytes written (a stop may leave the last frame partly written)
  std::uint64_t saturated_frames = 0;   // frames with a value clamped to its field's range
  std::uint64_t rebases = 0;            // times the schedule was restarted (see above)
  std::chrono::nanoseconds elapsed{0};  // from the first frame to the end (finish() included)
  bool stopped = false;                 // ended by the stop flag
};

// Streams frames 0 .. frames.samples() - 1 (or for ever with repeat) to `output`. Errors: the
// output's, with nothing else done after them; an invalid rate_hz.
[[nodiscard]] Expected<StreamTotals> stream_frames(const RecordingFrames& frames,
                                                   StreamOutput& output, StreamClock& clock,
                                                   const StreamLoopOptions& options,
                                                   const std::atomic<bool>* stop);

}  // namespace gyrogate::calib
