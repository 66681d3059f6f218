// The recording CSV format: one file format written and read by every tool of the project
// (simulator, calibration, evaluation, the gateway's recorder).
//
//   time_s,raw_x_dps,raw_y_dps,temp_degc,ref_x_dps,ref_y_dps
//   0,0.0123,-0.0045,25,0,0
//   0.0005,0.0131,-0.0037,25,0,0
//
// - Units: time in s, rates in deg/s (dps), temperature in degC.
// - The header is exactly the line above. The two reference (turntable) columns may be empty on
//   every row ("0,0.01,-0.02,25,,") or absent from the header and the rows (a recording without
//   a turntable: `time_s,raw_x_dps,raw_y_dps,temp_degc`). A reference is all or nothing: both
//   reference fields filled on every row, or both empty on every row.
// - Fields are decimal numbers as read by std::from_chars (general format); spaces or tabs
//   around a field and one leading '+' are accepted. NaN and infinities are refused.
// - time_s is strictly increasing.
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

// The header line with and without the reference columns (no line end).
inline constexpr std::string_view kRecordingHeader =
    "time_s,raw_x_dps,raw_y_dps,temp_degc,ref_x_dps,ref_y_dps";
inline constexpr std::string_view kRecordingHeaderNoReference =
    "time_s,raw_x_dps,raw_y_dps,temp_degc";
inline constexpr std::size_t kRecordingColumns = 6;
inline constexpr std::size_t kRecordingColumnsNoReference = 4;

// One recording, column-wise. All vectors have size() elements, except ref_x_dps and ref_y_dps,
// which are empty when has_reference is false.
struct Recording {
  std::vector<double> time_s;
  std::vector<double> raw_x_dps;
  std::vector<double> raw_y_dps;
  std::vector<double> temp_degC;
  std::vector<double> ref_x_dps;
  std::vector<double> ref_y_dps;
  bool has_reference = false;

  [[nodiscard]] std::size_t size() const { return time_s.size(); }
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

// Writes the full header and one line per sample ("\n" line ends), the reference fields empty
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

}  // namespace gyrogate::protocol
