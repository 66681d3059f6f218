#include "protocol/recording_csv.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <istream>
#include <ostream>
#include <system_error>

namespace gyrogate::protocol {
namespace {

constexpr std::array<std::string_view, kRecordingColumns> kColumnNames = {
    "time_s", "raw_x_dps", "raw_y_dps", "temp_degc", "ref_x_dps", "ref_y_dps"};
constexpr std::size_t kRefX = 4;
constexpr std::size_t kRefY = 5;

std::string quoted(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '\'';
  out += text;
  out += '\'';
  return out;
}

std::string number_text(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

CsvError make_error(std::string_view source, std::size_t line, std::size_t column,
                    std::string what) {
  CsvError error;
  error.source = std::string(source);
  error.line = line;
  error.column = column;
  if (column >= 1 && column <= kColumnNames.size()) {
    error.column_name = std::string(kColumnNames[column - 1]);
  }
  error.what = std::move(what);
  return error;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      fields.push_back(line.substr(start));
      return fields;
    }
    fields.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

std::string_view trim(std::string_view text) {
  const auto is_blank = [](char c) { return c == ' ' || c == '\t'; };
  while (!text.empty() && is_blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_blank(text.back())) text.remove_suffix(1);
  return text;
}

// Parses one numeric field; on failure returns the reason (the field quoted as written).
std::optional<std::string> parse_number(std::string_view field, double* value) {
  std::string_view text = trim(field);
  if (text.empty()) return std::string("empty field, a number is required");
  if (text.front() == '+') {
    text.remove_prefix(1);
    if (text.empty() || text.front() == '-' || text.front() == '+') {
      return "not a number: " + quoted(field);
    }
  }
  const char* const end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, *value, std::chars_format::general);
  if (result.ec == std::errc::result_out_of_range) {
    return "number out of the range of a double: " + quoted(field);
  }
  if (result.ec != std::errc() || result.ptr != end) return "not a number: " + quoted(field);
  if (!std::isfinite(*value)) return "not a finite number: " + quoted(field);
  return std::nullopt;
}

// The first mismatch between a header line and the expected header, as an error.
CsvError header_error(std::string_view source, std::string_view header) {
  const std::string expected = "expected the header '" + std::string(kRecordingHeader) +
                               "' (or without the last two columns)";
  if (header.empty()) return make_error(source, 1, 0, "empty header line; " + expected);
  const std::vector<std::string_view> fields = split_fields(header);
  for (std::size_t i = 0; i < fields.size() && i < kColumnNames.size(); ++i) {
    if (fields[i] != kColumnNames[i]) {
      return make_error(source, 1, i + 1,
                        "header field is " + quoted(fields[i]) + ", should be " +
                            quoted(kColumnNames[i]) + "; " + expected);
    }
  }
  if (fields.size() > kColumnNames.size()) {
    CsvError error = make_error(source, 1, kColumnNames.size() + 1,
                                "header has " + std::to_string(fields.size()) +
                                    " columns, at most 6 are allowed; " + expected);
    return error;
  }
  // A prefix of the header that is neither 4 nor 6 columns long.
  return make_error(
      source, 1, fields.size() + 1,
      "header has " + std::to_string(fields.size()) + " columns, 4 or 6 are required; " + expected);
}

class Reader {
 public:
  Reader(std::istream& in, std::string_view source) : in_(in), source_(source) {}

  RecordingReadResult run() {
    std::string text;
    std::size_t line_number = 0;
    if (!next_line(&text, &line_number)) {
      if (in_.bad()) return make_error(source_, 1, 0, "read error before the header");
      return make_error(source_, 1, 0,
                        "empty input, expected the header '" + std::string(kRecordingHeader) + "'");
    }
    std::string_view header = text;
    constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
    if (header.substr(0, kUtf8Bom.size()) == kUtf8Bom) header.remove_prefix(kUtf8Bom.size());
    if (header == kRecordingHeader) {
      columns_ = kRecordingColumns;
    } else if (header == kRecordingHeaderNoReference) {
      columns_ = kRecordingColumnsNoReference;
    } else {
      return header_error(source_, header);
    }

    std::size_t blank_line = 0;  // first empty line of the current run of empty lines, 0 = none
    while (next_line(&text, &line_number)) {
      if (text.empty()) {
        if (blank_line == 0) blank_line = line_number;
        continue;
      }
      if (blank_line != 0) {
        return make_error(source_, blank_line, 0, "empty line between rows");
      }
      if (std::optional<CsvError> error = parse_row(text, line_number)) return *std::move(error);
    }
    if (in_.bad()) return make_error(source_, line_number + 1, 0, "read error");
    if (!recording_.has_reference) {
      recording_.ref_x_dps.clear();
      recording_.ref_y_dps.clear();
    }
    return std::move(recording_);
  }

 private:
  // Reads the next line without its line end ("\n" or "\r\n"); false at end of input.
  bool next_line(std::string* text, std::size_t* line_number) {
    if (!std::getline(in_, *text)) return false;
    ++*line_number;
    if (!text->empty() && text->back() == '\r') text->pop_back();
    return true;
  }

  std::optional<CsvError> parse_row(std::string_view text, std::size_t line) {
    const std::vector<std::string_view> fields = split_fields(text);
    if (fields.size() != columns_) {
      const std::string what = "expected " + std::to_string(columns_) + " fields, found " +
                               std::to_string(fields.size());
      if (fields.size() < columns_) return make_error(source_, line, fields.size() + 1, what);
      CsvError error = make_error(source_, line, columns_ + 1, what);
      error.column_name.clear();
      return error;
    }
    std::array<double, kRecordingColumns> values{};
    for (std::size_t i = 0; i < kRefX && i < columns_; ++i) {
      if (std::optional<std::string> what = parse_number(fields[i], &values[i])) {
        return make_error(source_, line, i + 1, *std::move(what));
      }
    }
    bool row_has_reference = false;
    if (columns_ == kRecordingColumns) {
      const bool x_empty = trim(fields[kRefX]).empty();
      const bool y_empty = trim(fields[kRefY]).empty();
      if (x_empty != y_empty) {
        const std::size_t empty_column = x_empty ? kRefX : kRefY;
        const std::size_t filled_column = x_empty ? kRefY : kRefX;
        return make_error(source_, line, empty_column + 1,
                          "reference field empty while " +
                              std::string(kColumnNames[filled_column]) +
                              " is filled; both reference fields are filled or both empty");
      }
      row_has_reference = !x_empty;
      if (row_has_reference) {
        for (std::size_t i = kRefX; i <= kRefY; ++i) {
          if (std::optional<std::string> what = parse_number(fields[i], &values[i])) {
            return make_error(source_, line, i + 1, *std::move(what));
          }
        }
      }
      if (first_row_line_ == 0) {
        recording_.has_reference = row_has_reference;
      } else if (row_has_reference != recording_.has_reference) {
        return make_error(source_, line, kRefX + 1,
                          std::string(row_has_reference ? "reference present, but empty on line "
                                                        : "reference empty, but present on line ") +
                              std::to_string(first_row_line_) +
                              "; the reference columns are filled on every row or on none");
      }
    }
    if (first_row_line_ != 0 && !(values[0] > previous_time_s_)) {
      return make_error(source_, line, 1,
                        "time not strictly increasing: " + number_text(values[0]) + " after " +
                            number_text(previous_time_s_) + " on line " +
                            std::to_string(previous_line_));
    }
    if (first_row_line_ == 0) first_row_line_ = line;
    previous_time_s_ = values[0];
    previous_line_ = line;
    recording_.time_s.push_back(values[0]);
    recording_.raw_x_dps.push_back(values[1]);
    recording_.raw_y_dps.push_back(values[2]);
    recording_.temp_degC.push_back(values[3]);
    if (row_has_reference) {
      recording_.ref_x_dps.push_back(values[kRefX]);
      recording_.ref_y_dps.push_back(values[kRefY]);
    }
    return std::nullopt;
  }

  std::istream& in_;
  std::string_view source_;
  std::size_t columns_ = 0;
  std::size_t first_row_line_ = 0;  // 0 until the first data row
  std::size_t previous_line_ = 0;
  double previous_time_s_ = 0.0;
  Recording recording_;
};

}  // namespace

std::string CsvError::message() const {
  std::string text = source;
  if (line > 0) text += ":" + std::to_string(line);
  if (line > 0 && column > 0) text += ":" + std::to_string(column);
  if (!column_name.empty()) text += " (" + column_name + ")";
  text += ": ";
  text += what;
  return text;
}

RecordingReadResult read_recording(std::istream& in, std::string_view source) {
  return Reader(in, source).run();
}

std::optional<CsvError> validate_recording(const Recording& recording, std::string_view source) {
  const std::size_t n = recording.size();
  const std::array<const std::vector<double>*, kRecordingColumns> columns = {
      &recording.time_s,    &recording.raw_x_dps, &recording.raw_y_dps,
      &recording.temp_degC, &recording.ref_x_dps, &recording.ref_y_dps};
  for (std::size_t c = 1; c < kRecordingColumns; ++c) {
    const std::size_t expected = (c >= kRefX && !recording.has_reference) ? 0 : n;
    if (columns[c]->size() != expected) {
      CsvError error =
          make_error(source, 0, 0,
                     "column holds " + std::to_string(columns[c]->size()) + " values, expected " +
                         std::to_string(expected) +
                         (expected == 0 ? " (has_reference is false)" : " (the size of time_s)"));
      error.column_name = std::string(kColumnNames[c]);
      return error;
    }
  }
  const std::size_t used_columns = recording.has_reference ? kRecordingColumns : kRefX;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t line = i + 2;
    for (std::size_t c = 0; c < used_columns; ++c) {
      const double value = (*columns[c])[i];
      if (!std::isfinite(value)) {
        return make_error(source, line, c + 1, "not a finite number: " + number_text(value));
      }
    }
    if (i > 0 && !(recording.time_s[i] > recording.time_s[i - 1])) {
      return make_error(source, line, 1,
                        "time not strictly increasing: " + number_text(recording.time_s[i]) +
                            " after " + number_text(recording.time_s[i - 1]) + " on line " +
                            std::to_string(line - 1));
    }
  }
  return std::nullopt;
}

namespace {

void append_number(std::string& buffer, double value) {
  std::array<char, 32> number{};
  const auto result = std::to_chars(number.data(), number.data() + number.size(), value);
  buffer.append(number.data(), result.ptr);
}

}  // namespace

void append_recording_row(std::string& buffer, double time_s, double raw_x_dps, double raw_y_dps,
                          double temp_degC) {
  append_number(buffer, time_s);
  buffer += ',';
  append_number(buffer, raw_x_dps);
  buffer += ',';
  append_number(buffer, raw_y_dps);
  buffer += ',';
  append_number(buffer, temp_degC);
  buffer += '\n';
}

std::optional<CsvError> write_recording(std::ostream& out, const Recording& recording,
                                        std::string_view destination) {
  if (std::optional<CsvError> error = validate_recording(recording, destination)) return error;

  std::string buffer;
  constexpr std::size_t kFlushBytes = 1 << 16;
  buffer.reserve(kFlushBytes + 256);
  buffer += kRecordingHeader;
  buffer += '\n';
  for (std::size_t i = 0; i < recording.size(); ++i) {
    append_number(buffer, recording.time_s[i]);
    buffer += ',';
    append_number(buffer, recording.raw_x_dps[i]);
    buffer += ',';
    append_number(buffer, recording.raw_y_dps[i]);
    buffer += ',';
    append_number(buffer, recording.temp_degC[i]);
    buffer += ',';
    if (recording.has_reference) append_number(buffer, recording.ref_x_dps[i]);
    buffer += ',';
    if (recording.has_reference) append_number(buffer, recording.ref_y_dps[i]);
    buffer += '\n';
    if (buffer.size() >= kFlushBytes) {
      out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      buffer.clear();
    }
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  out.flush();
  if (!out) return make_error(destination, 0, 0, "write failed");
  return std::nullopt;
}

}  // namespace gyrogate::protocol
