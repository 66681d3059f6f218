// The recording CSV format: one file format written and read by every tool of the project
// (simulator, calibration, evaluation, the gateway's recorder).
//
//   time_s,raw_x_dps,raw_y_dps,temp_degc,ref_x_dps,ref_y_dps                      (two axes)
//   time_s,raw_x_dps,raw_y_dps,raw_z_dps,temp_degc,ref_x_dps,ref_y_dps,ref_z_dps  (three axes)
//   0,0.0123,-0.0045,25,0,0
//   0.0005,0.0131,-0.0037,25,0,0
//
// - Units: time in s, rates in deg/s (dps), temperature in degC.
// - The header is exactly one of the two lines above (recording_header()). The reference
//   (turntable) columns may be empty on every row ("0,0.01,-0.02,25,,") or absent from the
//   header and the rows (a recording without a turntable: `time_s,raw_x_dps,raw_y_dps,temp_degc`
//   or `time_s,raw_x_dps,raw_y_dps,raw_z_dps,temp_degc`). A reference is all or nothing: every
//   reference field filled on every row, or every one empty on every row. The two-axis header is
//   the format's first version, read and written as before.
// - Simulated recordings may end in the floor columns after the reference columns, one per axis:
//   `...,ref_x_dps,ref_y_dps,floor_x_dps,floor_y_dps` (two axes) or
//   `...,ref_x_dps,ref_y_dps,ref_z_dps,floor_x_dps,floor_y_dps,floor_z_dps` (three axes): per
//   sample and axis the part of raw - ref that no memoryless calibration can remove (the
//   simulator's noise terms; calib/sim/gyro_error_model.hpp). Optional: only with the reference,
//   and then filled on every row. Files without them read as before (has_floor false).
// - Recordings of a gyro with an accelerometer (the simulated mpu6000 and stim300) carry three
//   more columns right after temp_degc, in every header above (two or three axes, with or
//   without reference and floor columns, and record mode's before arrival_s):
//   `acc_x_g,acc_y_g,acc_z_g`, the accelerometer's reading in the sensor frame in g
//   (1 g = 9.80665 m/s^2): the specific force (acceleration minus gravity), +1 g on an axis
//   pointing up at rest. E.g. `time_s,raw_x_dps,raw_y_dps,raw_z_dps,temp_degc,acc_x_g,acc_y_g,
//   acc_z_g,ref_x_dps,ref_y_dps,ref_z_dps`. Optional: files without them read as before
//   (has_acc false); when present, filled on every row.
// - Fields are decimal numbers as read by std::from_chars (general format); spaces or tabs
//   around a field and one leading '+' are accepted. NaN and infinities are refused.
// - time_s is strictly increasing.
// - Record mode's headers end in one more column, `arrival_s`: the header without reference
//   columns followed by ",arrival_s" (`time_s,raw_x_dps,raw_y_dps,temp_degc,arrival_s`, or with
//   raw_z_dps). Then time_s is the gyro's sample time (its frame counter, unwrapped, times the
//   nominal sample period) and arrival_s the time the sample reached the gateway (seconds on its
//   monotonic clock since the first recorded sample, not strictly increasing: samples of one read
//   arrive together). The writer never writes it (write_recording); the reader keeps it in
//   Recording::arrival_s.
// - Line ends LF or CRLF; a trailing newline (and trailing empty lines) is accepted, an empty
//   line between rows is not. No quoting, no comments.
// - The writer prints every number in its shortest round-trip form (std::to_chars without a
//   precision), so write -> read gives back bit-identical doubles.
//
// Pure format code: no file is opened here (the caller opens the stream), no global state;
// every function may be called from any thread on distinct streams.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace gyrogate::protocol {

// The two-axis header line with and without the reference columns (no line end).
inline constexpr std::string_view kRecordingHeader =
    "time_s,raw_x_dps,raw_y_dps,temp_degc,ref_x_dps,ref_y_dps";
inline constexpr std::string_view kRecordingHeaderNoReference =
    "time_s,raw_x_dps,raw_y_dps,temp_degc";
// The three-axis header lines.
inline constexpr std::string_view kRecordingHeaderXyz =
    "time_s,raw_x_dps,raw_y_dps,raw_z_dps,temp_degc,ref_x_dps,ref_y_dps,ref_z_dps";
inline constexpr std::string_view kRecordingHeaderXyzNoReference =
    "time_s,raw_x_dps,raw_y_dps,raw_z_dps,temp_degc";
// The simulator's headers with the floor columns (see above).
inline constexpr std::string_view kRecordingHeaderFloor =
    "time_s,raw_x_dps,raw_y_dps,temp_degc,ref_x_dps,ref_y_dps,floor_x_dps,floor_y_dps";
inline constexpr std::string_view kRecordingHeaderXyzFloor =
    "time_s,raw_x_dps,raw_y_dps,raw_z_dps,temp_degc,ref_x_dps,ref_y_dps,ref_z_dps,floor_x_dps,"
    "floor_y_dps,floor_z_dps";
// Record mode's headers with the sample time and the arrival time (see above).
inline constexpr std::string_view kRecordingHeaderArrival =
    "time_s,raw_x_dps,raw_y_dps,temp_degc,arrival_s";
inline constexpr std::string_view kRecordingHeaderXyzArrival =
    "time_s,raw_x_dps,raw_y_dps,raw_z_dps,temp_degc,arrival_s";

// The header line (no line end) of a recording with or without z and reference columns (and the
// floor columns, which need the reference), and with or without the accelerometer columns.
[[nodiscard]] std::string_view recording_header(bool has_z, bool has_reference,
                                                bool has_floor = false, bool has_acc = false);
// Record mode's header (ending in arrival_s), with or without z and the accelerometer columns:
// kRecordingHeaderArrival / kRecordingHeaderXyzArrival without them.
[[nodiscard]] std::string_view recording_arrival_header(bool has_z, bool has_acc);

// One recording, column-wise. time_s, raw_x_dps, raw_y_dps and temp_degC have size() elements;
// raw_z_dps has size() elements when has_z, else none; ref_x_dps and ref_y_dps have size()
// elements when has_reference, else none; ref_z_dps has size() when has_reference and has_z;
// floor_x_dps and floor_y_dps have size() elements when has_floor (which needs has_reference),
// floor_z_dps too when has_z as well, else none; acc_x_g, acc_y_g and acc_z_g have size()
// elements when has_acc (all three, on a two-axis gyro too), else none.
struct Recording {
  std::vector<double> time_s;
  std::vector<double> raw_x_dps;
  std::vector<double> raw_y_dps;
  std::vector<double> raw_z_dps;
  std::vector<double> temp_degC;
  // The accelerometer's reading [g] (see the header comment): specific force in the sensor frame.
  std::vector<double> acc_x_g;
  std::vector<double> acc_y_g;
  std::vector<double> acc_z_g;
  std::vector<double> ref_x_dps;
  std::vector<double> ref_y_dps;
  std::vector<double> ref_z_dps;
  std::vector<double> floor_x_dps;
  std::vector<double> floor_y_dps;
  std::vector<double> floor_z_dps;
  // Record mode's arrival times (see the header comment): as long as time_s when read from a
  // record-mode file, else empty. Not written by write_recording, not checked by
  // validate_recording.
  std::vector<double> arrival_s;
  bool has_z = false;
  bool has_reference = false;
  bool has_floor = false;
  bool has_acc = false;

  [[nodiscard]] std::size_t size() const { return time_s.size(); }
  // 2 or 3.
  [[nodiscard]] std::size_t axis_count() const { return has_z ? 3 : 2; }
  // The raw and reference columns of axis 0 (x), 1 (y) or 2 (z); axis < axis_count().
  [[nodiscard]] const std::vector<double>& raw_dps(std::size_t axis) const;
  [[nodiscard]] const std::vector<double>& ref_dps(std::size_t axis) const;
  [[nodiscard]] std::vector<double>& raw_dps(std::size_t axis);
  [[nodiscard]] std::vector<double>& ref_dps(std::size_t axis);
  // The floor column of axis 0, 1 or 2; axis < axis_count(); empty without has_floor.
  [[nodiscard]] const std::vector<double>& floor_dps(std::size_t axis) const;
  [[nodiscard]] std::vector<double>& floor_dps(std::size_t axis);
  // The accelerometer column of axis 0 (x), 1 (y) or 2 (z), axis < 3; empty without has_acc.
  [[nodiscard]] const std::vector<double>& acc_g(std::size_t axis) const;
  [[nodiscard]] std::vector<double>& acc_g(std::size_t axis);
};

// A format error located in the text: `line` and `column` count from 1 (line 1 is the header;
// column k is the k-th comma-separated field). `column` is 0 when the error concerns a whole
// line (e.g. a missing header) and `column_name` is empty when no named column is concerned.
struct CsvError {
  std::string source;  // file name or other label given by the caller
  std::size_t line = 0;
  std::size_t column = 0;
  std::string column_name;  // e.g. "raw_y_dps"
  std::string what;         // e.g. "not a number: 'abc'"

  // "run.csv:17:3 (raw_y_dps): not a number: 'abc'"; the ":column" and " (name)" parts are
  // left out when column is 0 or column_name is empty.
  [[nodiscard]] std::string message() const;
};

// Either a Recording or a CsvError. Access value() only after checking ok().
class [[nodiscard]] RecordingReadResult {
 public:
  RecordingReadResult(Recording recording) : state_(std::move(recording)) {}  // NOLINT
  RecordingReadResult(CsvError error) : state_(std::move(error)) {}           // NOLINT

  [[nodiscard]] bool ok() const { return std::holds_alternative<Recording>(state_); }
  explicit operator bool() const { return ok(); }

  [[nodiscard]] const Recording& value() const& { return std::get<Recording>(state_); }
  [[nodiscard]] Recording& value() & { return std::get<Recording>(state_); }
  [[nodiscard]] Recording&& value() && { return std::get<Recording>(std::move(state_)); }
  [[nodiscard]] const CsvError& error() const { return std::get<CsvError>(state_); }

 private:
  std::variant<Recording, CsvError> state_;
};

// Reads a whole recording from `in` (until end of stream). `source` names the input in errors.
// The first error found (in reading order) is returned; nothing is returned partially.
// has_reference is true when the header has the reference columns and they are filled (a
// header-only file gives an empty recording without reference). A stream that fails with
// badbit is reported as an error on the line being read.
[[nodiscard]] RecordingReadResult read_recording(std::istream& in, std::string_view source);

// Checks that `recording` can be written and read back: equal column sizes (reference columns
// empty when !has_reference), every value finite, time strictly increasing. Returns the first
// violation located as the writer would place it (line = row index + 2), or nullopt.
[[nodiscard]] std::optional<CsvError> validate_recording(const Recording& recording,
                                                         std::string_view source);

// Writes the full header (two or three axes, with the accelerometer columns when has_acc, the
// reference columns, and the floor columns when has_floor) and one line per sample
// ("\n" line ends), the reference fields empty
// when !has_reference. Validates first (see validate_recording) and writes nothing on a
// violation. Returns nullopt on success, or the violation, or an error (line 0) if the stream
// failed.
[[nodiscard]] std::optional<CsvError> write_recording(std::ostream& out, const Recording& recording,
                                                      std::string_view destination);

// Appends one row without reference columns, "time_s,raw_x_dps,raw_y_dps,temp_degc\n", in the
// writer's number format, to `buffer`: the streaming form of the format, for a recorder that
// writes kRecordingHeaderNoReference and then one row per sample. The caller keeps time_s
// strictly increasing and the values finite (what read_recording will demand).
void append_recording_row(std::string& buffer, double time_s, double raw_x_dps, double raw_y_dps,
                          double temp_degC);
// The same with z, "time_s,raw_x_dps,raw_y_dps,raw_z_dps,temp_degc\n", after the header
// kRecordingHeaderXyzNoReference.
void append_recording_row(std::string& buffer, double time_s, double raw_x_dps, double raw_y_dps,
                          double raw_z_dps, double temp_degC);

// The same with the accelerometer columns after temp_degc, after the header
// recording_header(has_z, false, false, true) (or recording_arrival_header(has_z, true)).
void append_recording_row_with_acc(std::string& buffer, double time_s, double raw_x_dps,
                                   double raw_y_dps, double temp_degC, double acc_x_g,
                                   double acc_y_g, double acc_z_g);
void append_recording_row_with_acc(std::string& buffer, double time_s, double raw_x_dps,
                                   double raw_y_dps, double raw_z_dps, double temp_degC,
                                   double acc_x_g, double acc_y_g, double acc_z_g);

// Record mode: turns the row just appended (ending in '\n') into one with the arrival_s field
// after it, for the headers kRecordingHeaderArrival / kRecordingHeaderXyzArrival.
void append_arrival_field(std::string& buffer, double arrival_s);

}  // namespace gyrogate::protocol
