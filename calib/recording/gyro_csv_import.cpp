#include "calib/recording/gyro_csv_import.hpp"

#include "base/axes.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <system_error>
#include <utility>

namespace gyrogate::calib {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return s;
}

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(line.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

std::string Where(std::string_view source, std::size_t line, std::size_t column = 0,
                  std::string_view name = {}) {
  std::string w = std::string(source) + ":" + std::to_string(line);
  if (column > 0) w += ":" + std::to_string(column);
  if (!name.empty()) w += " (" + std::string(name) + ")";
  return w;
}

double TimeScale(TimeUnit u) {
  switch (u) {
    case TimeUnit::kSeconds:
      return 1.0;
    case TimeUnit::kMilliseconds:
      return 1e-3;
    case TimeUnit::kMicroseconds:
      return 1e-6;
    case TimeUnit::kNanoseconds:
      return 1e-9;
  }
  return 1.0;
}

// One mapped column: its index in the row and where its values go.
struct Target {
  std::size_t index = 0;
  std::string name;  // the header's text
  std::vector<double>* out = nullptr;
  double scale = 1.0;
};

}  // namespace

Expected<RateUnit> parse_rate_unit(std::string_view text) {
  if (text == "deg/s" || text == "dps") return RateUnit::kDegPerSecond;
  if (text == "rad/s") return RateUnit::kRadPerSecond;
  return Error{"--rate-unit", "unknown unit '" + std::string(text) + "' (known: deg/s, rad/s)"};
}

Expected<TimeUnit> parse_time_unit(std::string_view text) {
  if (text == "s") return TimeUnit::kSeconds;
  if (text == "ms") return TimeUnit::kMilliseconds;
  if (text == "us") return TimeUnit::kMicroseconds;
  if (text == "ns") return TimeUnit::kNanoseconds;
  return Error{"--time-unit", "unknown unit '" + std::string(text) + "' (known: s, ms, us, ns)"};
}

Expected<ColumnMapping> parse_column_mapping(std::string_view text) {
  ColumnMapping m;
  for (std::string_view pair : SplitFields(text)) {
    const std::size_t eq = pair.find('=');
    if (eq == std::string_view::npos) {
      return Error{"--columns", "'" + std::string(pair) +
                                    "' is not KEY=COLUMN (keys: time, x, y, z, temp, counter)"};
    }
    const std::string_view key = Trim(pair.substr(0, eq));
    const std::string value(Trim(pair.substr(eq + 1)));
    std::string* slot = nullptr;
    if (key == "time") slot = &m.time;
    if (key == "x") slot = &m.axis[0];
    if (key == "y") slot = &m.axis[1];
    if (key == "z") slot = &m.axis[2];
    if (key == "temp") slot = &m.temp;
    if (key == "counter") slot = &m.counter;
    if (slot == nullptr) {
      return Error{"--columns",
                   "unknown key '" + std::string(key) + "' (known: time, x, y, z, temp, counter)"};
    }
    if (!slot->empty()) return Error{"--columns", "key '" + std::string(key) + "' given twice"};
    if (value.empty()) return Error{"--columns", "key '" + std::string(key) + "' has no column"};
    *slot = value;
  }
  if (m.time.empty()) return Error{"--columns", "has no time=COLUMN"};
  if (m.axis[0].empty() && m.axis[1].empty() && m.axis[2].empty()) {
    return Error{"--columns", "names no axis: give x=, y= and/or z="};
  }
  return m;
}

Expected<ImportedRecording> import_gyro_csv(std::string_view text, std::string_view source,
                                            const ImportOptions& options) {
  ImportedRecording r;
  r.source = std::string(source);
  const std::size_t header_end = text.find('\n');
  const std::string_view header_line = Trim(text.substr(0, header_end));
  if (header_line.empty()) return Error{Where(source, 1), "no header line (the file is empty)"};
  std::vector<std::string> header;
  for (std::string_view f : SplitFields(header_line)) header.emplace_back(Trim(f));

  // Resolve a selector to a column index; empty selector: nullopt.
  auto find = [&](const std::string& selector,
                  std::string_view key) -> Expected<std::optional<std::size_t>> {
    if (selector.empty()) return std::optional<std::size_t>{};
    if (selector.size() > 1 && selector[0] == '#') {
      std::size_t index = 0;
      const auto [end, ec] =
          std::from_chars(selector.data() + 1, selector.data() + selector.size(), index);
      if (ec != std::errc() || end != selector.data() + selector.size() || index == 0 ||
          index > header.size()) {
        return Error{"--columns " + std::string(key),
                     "'" + selector + "' is not a column of " + std::string(source) + " (it has " +
                         std::to_string(header.size()) + " columns, numbered from #1)"};
      }
      return std::optional<std::size_t>{index - 1};
    }
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == selector) return std::optional<std::size_t>{i};
    }
    return Error{Where(source, 1), "no column '" + selector + "' for " + std::string(key) +
                                       " in the header '" + std::string(header_line) + "'"};
  };

  ColumnMapping mapping;
  bool own_format = !options.columns.has_value();
  if (own_format) {
    mapping.time = "time_s";
    const std::array<const char*, 3> raw = {"raw_x_dps", "raw_y_dps", "raw_z_dps"};
    for (std::size_t a = 0; a < 3; ++a) {
      for (const std::string& h : header) {
        if (h == raw[a]) mapping.axis[a] = raw[a];
      }
    }
    for (const std::string& h : header) {
      if (h == "temp_degc") mapping.temp = h;
    }
    if (mapping.axis[0].empty() && mapping.axis[1].empty() && mapping.axis[2].empty()) {
      return Error{Where(source, 1), "the header '" + std::string(header_line) +
                                         "' has no raw_x_dps, raw_y_dps or raw_z_dps column; "
                                         "name the columns of another tool with --columns"};
    }
  } else {
    mapping = *options.columns;
  }

  const double rate_scale =
      options.rate_unit == RateUnit::kRadPerSecond ? 180.0 / std::numbers::pi : 1.0;
  std::vector<Target> targets;
  auto add = [&](const std::string& selector, std::string_view key, std::vector<double>* out,
                 double scale) -> Status {
    auto index = find(selector, key);
    if (!index) return index.error();
    if (index.value()) targets.push_back({*index.value(), header[*index.value()], out, scale});
    return Done{};
  };
  if (auto s = add(mapping.time, "time", &r.time_s, TimeScale(options.time_unit)); !s) {
    return s.error();
  }
  for (std::size_t a = 0; a < 3; ++a) {
    if (auto s = add(mapping.axis[a], axis_name(a), &r.rate_dps[a], rate_scale); !s) {
      return s.error();
    }
    r.has_axis[a] = !mapping.axis[a].empty();
  }
  if (auto s = add(mapping.temp, "temp", &r.temp_degC, 1.0); !s) return s.error();
  if (auto s = add(mapping.counter, "counter", &r.counter, 1.0); !s) return s.error();
  if (own_format) {
    const std::array<const char*, 3> ref = {"ref_x_dps", "ref_y_dps", "ref_z_dps"};
    const std::array<const char*, 3> floor = {"floor_x_dps", "floor_y_dps", "floor_z_dps"};
    for (std::size_t a = 0; a < 3; ++a) {
      if (!r.has_axis[a]) continue;
      for (std::size_t i = 0; i < header.size(); ++i) {
        if (header[i] == ref[a]) targets.push_back({i, header[i], &r.ref_dps[a], 1.0});
        if (header[i] == floor[a]) targets.push_back({i, header[i], &r.floor_dps[a], 1.0});
      }
    }
  }
  std::size_t last_needed = 0;
  for (const Target& t : targets) last_needed = std::max(last_needed, t.index);
  // One allocation per column: as many rows as line ends.
  const auto rows = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  for (const Target& t : targets) t.out->reserve(rows);

  // The rows. Fields are located once per row; only mapped ones are converted.
  std::vector<std::string_view> fields;
  std::size_t line_number = 1;
  std::size_t pos = header_end == std::string_view::npos ? text.size() : header_end + 1;
  bool blank_seen = false;
  std::size_t blank_line = 0;
  // The first row's time: every time is kept relative to it, an integer one exactly.
  long long first_ticks = 0;
  bool first_is_integer = false;
  double first_time = 0.0;
  while (pos < text.size()) {
    ++line_number;
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (Trim(line).empty()) {
      if (!blank_seen) blank_line = line_number;
      blank_seen = true;
      continue;
    }
    if (blank_seen) return Error{Where(source, blank_line), "empty line between rows"};
    fields.clear();
    std::size_t start = 0;
    while (fields.size() <= last_needed) {
      const std::size_t comma = line.find(',', start);
      if (comma == std::string_view::npos) {
        fields.push_back(line.substr(start));
        break;
      }
      fields.push_back(line.substr(start, comma - start));
      start = comma + 1;
    }
    if (fields.size() <= last_needed) {
      return Error{Where(source, line_number), "has " + std::to_string(fields.size()) +
                                                   " fields; column " +
                                                   std::to_string(last_needed + 1) + " is needed"};
    }
    for (const Target& t : targets) {
      std::string_view f = fields[t.index];
      while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
      while (!f.empty() && (f.back() == ' ' || f.back() == '\t')) f.remove_suffix(1);
      if (!f.empty() && f.front() == '+') f.remove_prefix(1);
      if (f.empty() && own_format &&
          (t.name.rfind("ref_", 0) == 0 || t.name.rfind("floor_", 0) == 0)) {
        t.out->push_back(std::nan(""));  // an empty reference or floor: checked below
        continue;
      }
      if (t.out == &r.time_s) {
        // Time, relative to the first row's: integers (ROS stamps in ns since 1970 need 61
        // bits; a double holds 53) by an exact integer difference when the first was one too.
        long long ticks = 0;
        const auto [pi, eci] = std::from_chars(f.data(), f.data() + f.size(), ticks);
        if (eci == std::errc() && pi == f.data() + f.size()) {
          if (r.time_s.empty()) {
            first_ticks = ticks;
            first_is_integer = true;
            first_time = static_cast<double>(ticks);
          }
          r.time_s.push_back(first_is_integer
                                 ? static_cast<double>(ticks - first_ticks) * t.scale
                                 : (static_cast<double>(ticks) - first_time) * t.scale);
          continue;
        }
      }
      double v = 0.0;
      const auto [p, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
      if (ec != std::errc() || p != f.data() + f.size() || !std::isfinite(v)) {
        return Error{Where(source, line_number, t.index + 1, t.name),
                     "not a finite number: '" + std::string(fields[t.index]) + "'"};
      }
      if (t.out == &r.time_s) {
        if (r.time_s.empty()) first_time = v;
        r.time_s.push_back((v - first_time) * t.scale);
        continue;
      }
      t.out->push_back(v * t.scale);
    }
    const std::size_t n = r.time_s.size();
    if (n >= 2 && !(r.time_s[n - 1] > r.time_s[n - 2])) {
      const Target& t = targets.front();
      return Error{Where(source, line_number, t.index + 1, t.name),
                   "time does not increase (the row before is at the same or a later time)"};
    }
  }
  // An own-format reference, and floor, is all or nothing (docs/formats.md).
  for (std::size_t a = 0; a < 3; ++a) {
    for (const auto& [prefix, column] :
         {std::pair{"ref_", &r.ref_dps[a]}, std::pair{"floor_", &r.floor_dps[a]}}) {
      std::size_t empty = 0;
      for (double v : *column) empty += std::isnan(v) ? 1 : 0;
      if (empty == column->size()) {
        column->clear();
      } else if (empty > 0) {
        return Error{std::string(source), prefix + std::string(axis_name(a)) +
                                              "_dps is filled on some rows and empty on others"};
      }
    }
  }
  // The window.
  if (options.from_s || options.to_s) {
    const double from = options.from_s.value_or(0.0);
    const double to = options.to_s.value_or(HUGE_VAL);
    if (!std::isfinite(from) || from < 0.0 || std::isnan(to) || !(to > from)) {
      return Error{"--from/--to", "the window [" + std::to_string(from) + ", " +
                                      std::to_string(to) +
                                      "] s must have 0 <= from < to, finite from"};
    }
    if (!r.time_s.empty()) {
      const double t0 = r.time_s.front();
      const double duration_s = r.time_s.back() - t0;
      std::size_t first = 0, last = 0;
      while (first < r.size() && r.time_s[first] - t0 < from) ++first;
      last = first;
      while (last < r.size() && r.time_s[last] - t0 <= to) ++last;
      auto cut = [&](std::vector<double>& v) {
        if (v.empty()) return;
        v = std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(first),
                                v.begin() + static_cast<std::ptrdiff_t>(last));
      };
      cut(r.time_s);
      for (auto& v : r.rate_dps) cut(v);
      for (auto& v : r.ref_dps) cut(v);
      for (auto& v : r.floor_dps) cut(v);
      cut(r.temp_degC);
      cut(r.counter);
      r.first_line = 2 + first;
      if (r.size() < 2) {
        return Error{std::string(source), "the window --from " + std::to_string(from) + " --to " +
                                              std::to_string(to) + " s keeps " +
                                              std::to_string(r.size()) +
                                              " rows; at least 2 are needed (the recording "
                                              "lasts " +
                                              std::to_string(duration_s) + " s)"};
      }
    }
  }
  if (r.size() < 2) {
    return Error{Where(source, 1), "has " + std::to_string(r.size()) +
                                       " rows; at least 2 are needed to know the sample rate"};
  }
  return r;
}

Expected<protocol::Recording> to_recording(const ImportedRecording& r, std::string_view need) {
  if (!r.has_axis[0] || !r.has_axis[1]) {
    return Error{r.source,
                 std::string(need) + " needs the x and y rates (map them with --columns)"};
  }
  if (r.temp_degC.empty()) {
    return Error{r.source,
                 std::string(need) + " needs the temperature (map it with --columns temp=...)"};
  }
  protocol::Recording out;
  out.time_s = r.time_s;
  out.raw_x_dps = r.rate_dps[0];
  out.raw_y_dps = r.rate_dps[1];
  out.temp_degC = r.temp_degC;
  out.has_z = r.has_axis[2];
  if (out.has_z) out.raw_z_dps = r.rate_dps[2];
  const bool ref =
      !r.ref_dps[0].empty() && !r.ref_dps[1].empty() && (!out.has_z || !r.ref_dps[2].empty());
  if (ref) {
    out.has_reference = true;
    out.ref_x_dps = r.ref_dps[0];
    out.ref_y_dps = r.ref_dps[1];
    if (out.has_z) out.ref_z_dps = r.ref_dps[2];
    // The simulator's floor columns (they need the reference), on every axis read or none.
    const bool floor = !r.floor_dps[0].empty() && !r.floor_dps[1].empty() &&
                       (!out.has_z || !r.floor_dps[2].empty());
    if (floor) {
      out.has_floor = true;
      out.floor_x_dps = r.floor_dps[0];
      out.floor_y_dps = r.floor_dps[1];
      if (out.has_z) out.floor_z_dps = r.floor_dps[2];
    }
  }
  return out;
}

}  // namespace gyrogate::calib
