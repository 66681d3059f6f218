// The gateway's record mode: every decoded raw sample appended to a recording CSV
// (protocol/recording_csv.hpp, without reference columns; with raw_z_dps when the gyro's frame
// has z, and acc_x_g, acc_y_g, acc_z_g when it has the accelerometer), so that a turntable run
// can be
// recorded with the gateway itself and trained on with gyrocal.
//
// Without a sample clock, time_s is the sample's arrival time in seconds since the first recorded
// sample, on the caller's monotonic clock, made strictly increasing (a sample that arrives in the
// same read as the previous one gets the previous time + 1 us): the file always loads with
// read_recording. Lost frames show as a longer step in time_s.
// With a sample clock (gateway/sample_clock.hpp: the frame counter times the nominal period, the
// settings' record.sample_rate_hz), time_s is the gyro's sample time (made strictly increasing
// the same way, for a repeated counter) and the arrival time goes to a column of its own,
// arrival_s (protocol/recording_csv.hpp's record-mode header).
//
// Ownership: a Recorder owns its file descriptor (move-only, closed once, after a final flush,
// by the destructor). Rows are buffered and written with write(2) when 64 KiB are pending and on
// flush(); the daemon flushes every second and at shutdown, so at most about a second of rows is
// lost on a crash. A failed write keeps the rows (up to kMaxPendingBytes, then new rows are
// dropped and counted) and flush() reports the error; a later flush retries.
//
// Not thread-safe: one thread uses it, the recording writer's (gateway/record_writer.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "base/expected.hpp"
#include "gateway/sample_clock.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::gateway {

class Recorder {
 public:
  static constexpr std::size_t kFlushBytes = 64 * 1024;
  static constexpr std::size_t kMaxPendingBytes = 16 * 1024 * 1024;

  // Creates (or truncates) `path`, mode 0644, and writes the header (three-axis when `with_z`,
  // with the accelerometer's columns when `with_acc`). The Error names the path and the failed
  // call.
  [[nodiscard]] static Expected<Recorder> open(const std::filesystem::path& path,
                                               bool with_z = false,
                                               std::optional<SampleClock> clock = std::nullopt,
                                               bool with_acc = false);

  Recorder(Recorder&&) noexcept = default;
  Recorder& operator=(Recorder&&) noexcept = default;
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;
  ~Recorder();

  // Appends one row. `arrival_s` is the monotonic arrival time in seconds (any origin);
  // raw_z_dps is written only when opened with z, acc_g [g] only when opened with accelerations;
  // `counter` (the frame's) is used only with a sample clock.
  void add(double arrival_s, double raw_x_dps, double raw_y_dps, double temp_degC,
           double raw_z_dps = 0.0, std::uint64_t counter = 0,
           const std::array<double, 3>& acc_g = {});
  // Writes every pending row. Done, or the write error (rows stay pending).
  Status flush();

  [[nodiscard]] std::uint64_t rows() const { return rows_; }
  [[nodiscard]] std::uint64_t dropped_rows() const { return dropped_rows_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  Recorder(posix::UniqueFd fd, std::string path, bool with_z, bool with_acc,
           std::optional<SampleClock> clock);

  posix::UniqueFd fd_;
  std::string path_;
  std::string pending_;
  bool with_z_ = false;
  bool with_acc_ = false;
  std::optional<SampleClock> clock_;
  std::uint64_t rows_ = 0;
  std::uint64_t dropped_rows_ = 0;
  bool have_origin_ = false;
  double origin_s_ = 0.0;
  double last_time_s_ = 0.0;
};

}  // namespace gyrogate::gateway
