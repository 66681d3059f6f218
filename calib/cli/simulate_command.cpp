#include "calib/cli/simulate_command.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "calib/recording/recording_file.hpp"
#include "calib/stream/frame_stream.hpp"
#include "calib/stream/recording_frames.hpp"
#include "calib/stream/stream_loop.hpp"
#include "posix/stop_signals.hpp"
#include "protocol/frame_presets.hpp"

namespace gyrogate::calib {
namespace {

namespace fs = std::filesystem;

Status run_stream(const protocol::Recording& recording, double fs_hz, const StreamRequest& request,
                  CommandStreams io) {
  std::string preset_error;
  const auto layout = protocol::find_frame_preset(request.format, &preset_error);
  if (!layout) return Error{"--format", preset_error};
  auto frames = RecordingFrames::make(recording, *layout);
  if (!frames) return frames.error();
  // SIGINT and SIGTERM end the stream (exit code 0), not the process.
  if (auto s = posix::install_stop_signal_handlers(); !s) return s.error();

  auto stream = request.link.empty() ? FrameStream::open_tty(request.device, request.baud_bps)
                                     : FrameStream::create_pty(request.link);
  if (!stream) return stream.error();
  if (stream.value().is_pty()) {
    std::fprintf(io.out, "gyrocal: streaming on %s (%s)\n", stream.value().path().c_str(),
                 stream.value().slave_path().c_str());
  }
  std::fflush(io.out);

  WaitOptions wait;
  wait.stop = &posix::stop_flag();
  if (request.reader_timeout_s > 0) {
    wait.stall_timeout = std::chrono::milliseconds(
        static_cast<std::int64_t>(std::ceil(request.reader_timeout_s * 1000.0)));
  }
  FrameStreamOutput output(stream.value(), wait);
  MonotonicClock clock;
  StreamLoopOptions options;
  if (request.realtime) options.rate_hz = fs_hz;
  options.repeat = request.repeat;
  auto totals = stream_frames(frames.value(), output, clock, options, &posix::stop_flag());
  stream.value().close();  // removes the link before the last words
  if (!totals) return totals.error();
  const StreamTotals& t = totals.value();
  if (t.saturated_frames > 0) {
    std::fprintf(io.err,
                 "gyrocal: warning: %llu frames had a value beyond the range of %s (clamped)\n",
                 static_cast<unsigned long long>(t.saturated_frames), request.format.c_str());
  }
  std::fprintf(io.err, "gyrocal: streamed %llu frames (%llu bytes) in %.3f s\n",
               static_cast<unsigned long long>(t.frames), static_cast<unsigned long long>(t.bytes),
               std::chrono::duration<double>(t.elapsed).count());
  return Done{};
}

}  // namespace

Status run_simulate(const SimulateCommand& command, CommandStreams io) {
  const SimulateRequest& request = command.request;
  const std::string& out = command.out;
  const StreamRequest& stream = command.stream;
  if (!stream.active() && out.empty()) {
    return Error{"--out",
                 "is required: a directory (--scenario paper, heldout) or a CSV file, "
                 "unless the frames go to --stream or --pty"};
  }
  auto simulated = simulate_request(request);
  if (!simulated) return simulated.error();
  const SimulationOutput& sim = simulated.value();
  if (sim.is_set) {
    if (stream.active()) {
      return Error{stream.link.empty() ? "--stream" : "--pty",
                   "streams one recording, not the set of --scenario " + sim.scenario +
                       ": use --scenario constant or static (or any one recording)"};
    }
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) return Error{out, "cannot create the directory: " + ec.message()};
    for (const ScenarioRecording& r : sim.recordings) {
      const fs::path path = fs::path(out) / (r.name + ".csv");
      if (auto s = save_recording(path, r.recording); !s) return s.error();
      std::fprintf(io.out, "%s: %zu samples (%zu for training)\n", path.c_str(), r.recording.size(),
                   r.training_samples);
    }
    return Done{};
  }
  const protocol::Recording& recording = sim.recordings.front().recording;
  if (!out.empty()) {
    if (auto s = save_recording(out, recording); !s) return s.error();
    std::fprintf(io.out, "%s: %zu samples at %g Hz, scenario %s, gyro preset %s\n", out.c_str(),
                 recording.size(), request.sample_rate_hz, sim.scenario.c_str(),
                 request.preset.c_str());
  }
  if (stream.active()) return run_stream(recording, request.sample_rate_hz, stream, io);
  return Done{};
}

}  // namespace gyrogate::calib
