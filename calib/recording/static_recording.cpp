#include "calib/recording/static_recording.hpp"

#include "base/number_text.hpp"

#include <cstdio>

#include "base/axes.hpp"
#include "calib/io/text_file.hpp"

namespace gyrogate::calib {
namespace {

void Cut(ImportedRecording& r, RowRange range) {
  auto cut = [&](std::vector<double>& v) {
    if (v.empty()) return;
    v = std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(range.begin),
                            v.begin() + static_cast<std::ptrdiff_t>(range.end));
  };
  cut(r.time_s);
  for (auto& v : r.rate_dps) cut(v);
  for (auto& v : r.ref_dps) cut(v);
  cut(r.temp_degC);
  cut(r.counter);
  r.first_line += range.begin;
}

}  // namespace

Expected<ImportedRecording> read_gyro_recording(const std::string& path, const ReadingOptions& o) {
  ImportOptions import;
  if (!o.columns.empty()) {
    auto m = parse_column_mapping(o.columns);
    if (!m) return m.error();
    import.columns = m.value();
  }
  auto rate = parse_rate_unit(o.rate_unit);
  if (!rate) return rate.error();
  auto time = parse_time_unit(o.time_unit);
  if (!time) return time.error();
  import.rate_unit = rate.value();
  import.time_unit = time.value();
  import.from_s = o.from_s;
  import.to_s = o.to_s;
  auto text = load_text(path);
  if (!text) return text.error();
  return import_gyro_csv(text.value(), path, import);
}

Expected<StaticRecording> read_static_recording(const std::string& path, const ReadingOptions& o) {
  if (o.gaps != "refuse" && o.gaps != "split") {
    return Error{"--gaps", "unknown value '" + o.gaps + "' (known: refuse, split)"};
  }
  auto read = read_gyro_recording(path, o);
  if (!read) return read.error();
  StaticRecording s;
  s.recording = std::move(read).value();
  auto timing = check_timing(s.recording, o.rate_hz);
  if (!timing) return timing.error();
  s.timing = timing.value();
  if (!s.timing.gaps.empty()) {
    const SampleGap& g = s.timing.gaps.front();
    const std::string first = "gap at t = " + format_number("%.6g", g.time_s) + " s (line " +
                              std::to_string(s.recording.first_line + g.row) + "): " + g.rule;
    if (o.gaps == "refuse") {
      return Error{path, first +
                             (s.timing.gaps.size() > 1
                                  ? " (and " + std::to_string(s.timing.gaps.size() - 1) + " more)"
                                  : std::string()) +
                             "; an Allan curve across a gap has every tau wrong. Give --gaps "
                             "split to analyse the longest part without a gap, or --from/--to"};
    }
    const RowRange keep = longest_gap_free_range(s.timing, s.recording.size());
    const double t0 = s.recording.time_s.front();
    s.notes.push_back(std::to_string(s.timing.gaps.size()) + " gap(s), the first " + first +
                      "; analysed the longest part without a gap: t = " +
                      format_number("%.6g", s.recording.time_s[keep.begin] - t0) + " .. " +
                      format_number("%.6g", s.recording.time_s[keep.end - 1] - t0) + " s (" +
                      std::to_string(keep.end - keep.begin) + " samples)");
    Cut(s.recording, keep);
    if (s.recording.size() < 3) {
      return Error{path, "the longest part without a gap has " +
                             std::to_string(s.recording.size()) + " samples; too few"};
    }
  }
  for (std::size_t a = 0; a < 3; ++a) {
    if (!s.recording.has_axis[a]) continue;
    MotionCheck m = check_static(s.recording.rate_dps[a]);
    if (m.moving) {
      if (!o.allow_motion) {
        return Error{path, "axis " + std::string(axis_name(a)) + " is not static: " + m.reason +
                               ". Allan and bias analyses need a gyro standing still; give "
                               "--allow-motion to analyse it anyway"};
      }
      s.notes.push_back("axis " + std::string(axis_name(a)) +
                        " is not static (analysed anyway, --allow-motion): " + m.reason);
    }
    s.motion.push_back(m);
  }
  return s;
}

}  // namespace gyrogate::calib
