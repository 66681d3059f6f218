// Recording files on disk: the CSV of protocol/recording_csv.hpp, opened and saved by gyrocal.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "base/expected.hpp"
#include "calib/recording/turntable_reference.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::calib {

// A recording named on the command line as PATH, PATH@RATE or PATH@x=RATE,y=RATE,z=RATE: the
// turntable's constant rate [deg/s], the same on every axis or per axis, for a file without
// reference columns.
struct RecordingSpec {
  std::filesystem::path path;
  std::optional<AxisRates> reference;
};
// A text that names an existing file is that path, '@' and all ("runs/lab@2/still.csv");
// otherwise the part after the last '@' is the reference (calib/recording/turntable_reference.hpp).
// Fails on an '@' followed by neither.
[[nodiscard]] Expected<RecordingSpec> parse_recording_spec(const std::string& text);

// Reads and checks the file; a constant reference fills the reference columns of a file that has
// none (and is an error for a file that has them: two references disagree; or for an axis of the
// file that the reference gives no rate).
// Errors carry the file, line and column.
[[nodiscard]] Expected<protocol::Recording> load_recording(const RecordingSpec& spec);

// Writes the file through a temporary beside it and a rename (calib/io/text_file.hpp), so a reader
// never sees half a file.
[[nodiscard]] Status save_recording(const std::filesystem::path& path,
                                    const protocol::Recording& recording);

// Samples per second from the time column: (n - 1) / (t_last - t_first). Fails below 2 samples.
[[nodiscard]] Expected<double> sample_rate_hz(const protocol::Recording& recording);

}  // namespace gyrogate::calib
