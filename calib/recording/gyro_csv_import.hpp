// Reading any gyro CSV: the columns named by header or index, rate and time units, a time window,
// any subset of the axes x, y, z, temperature and frame counter optional. Pure format code: the
// text comes in as a string (the caller reads the file), no global state, any thread.
//
//   --columns 'time=Time (s),x=Gyroscope X (deg/s),y=Gyroscope Y (deg/s),z=Gyroscope Z (deg/s)'
//
// Keys: time (required), x, y, z (at least one), temp, counter; each value is a header name as
// written in the file's first line (spaces inside kept, spaces around trimmed, surrounding
// double quotes removed) or a 1-based column index written '#N'. Without a mapping, the
// project's own recording header is used (docs/formats.md): time_s, raw_x_dps, raw_y_dps,
// raw_z_dps and temp_degc where present, the ref_*_dps columns as the turntable reference and the
// simulator's floor_*_dps columns (docs/formats.md) as the floor.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/expected.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::calib {

enum class RateUnit { kDegPerSecond, kRadPerSecond };
enum class TimeUnit { kSeconds, kMilliseconds, kMicroseconds, kNanoseconds };
// "deg/s" | "rad/s"; "s" | "ms" | "us" | "ns". Errors name the option and the known values.
[[nodiscard]] Expected<RateUnit> parse_rate_unit(std::string_view text);
[[nodiscard]] Expected<TimeUnit> parse_time_unit(std::string_view text);

// Column selectors: a header name or "#N" (1-based); empty: not read.
struct ColumnMapping {
  std::string time, temp, counter;
  std::array<std::string, 3> axis;  // x, y, z
};
// Parses "key=column,key=column,...". Errors: an unknown or repeated key, a pair without '=',
// no time, no axis.
[[nodiscard]] Expected<ColumnMapping> parse_column_mapping(std::string_view text);

struct ImportOptions {
  std::optional<ColumnMapping> columns;  // empty: the project's own header
  RateUnit rate_unit = RateUnit::kDegPerSecond;
  TimeUnit time_unit = TimeUnit::kSeconds;
  // The window, in seconds from the first sample's time: rows with from_s <= t - t0 <= to_s.
  std::optional<double> from_s, to_s;
};

// A recording as read: time in s from the first row's time (time_s[0] = 0; integer stamps, ns
// since 1970 say, by an exact integer difference), rates in deg/s, per axis present.
struct ImportedRecording {
  std::string source;
  std::vector<double> time_s;
  std::array<bool, 3> has_axis{};
  std::array<std::vector<double>, 3> rate_dps;   // empty where !has_axis
  std::vector<double> temp_degC;                 // empty: no temperature column
  std::vector<double> counter;                   // empty: no frame counter column
  std::array<std::vector<double>, 3> ref_dps;    // empty: no reference (own format only)
  std::array<std::vector<double>, 3> floor_dps;  // empty: no floor column (own format only)
  std::size_t first_line = 2;                    // file line of time_s[0] (after the window)

  [[nodiscard]] std::size_t size() const { return time_s.size(); }
  [[nodiscard]] bool has_reference() const { return !ref_dps[0].empty() || !ref_dps[1].empty(); }
};

// Parses `text` (the whole file; `source` names it in errors). Errors name the source, the line
// and column (and the column's header), and the rule: a mapped column missing from the header,
// a field that is not a finite number, a row with too few fields, time not strictly increasing,
// a window with from >= to, finite and >= 0, or one that keeps fewer than 2 rows.
// Accepts LF and CRLF, a trailing empty line, a '+' sign, spaces around fields.
[[nodiscard]] Expected<ImportedRecording> import_gyro_csv(std::string_view text,
                                                          std::string_view source,
                                                          const ImportOptions& options);

// The project's Recording (x and y required, z where read; temperature required, the reference
// where read, and with it the floor where read on every axis read). `need` names the subcommand in
// the error ("train needs ...").
[[nodiscard]] Expected<protocol::Recording> to_recording(const ImportedRecording& r,
                                                         std::string_view need);

}  // namespace gyrogate::calib
