#include "calib/cli/allan_command.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "base/axes.hpp"
#include "base/number_text.hpp"
#include "calib/allan/allan_analysis.hpp"
#include "calib/allan/allan_curve_output.hpp"
#include "calib/allan/allan_table.hpp"
#include "calib/cli/static_inputs.hpp"

namespace gyrogate::calib {
namespace {

// What the output says about the recording: the facts of `gyrocal allan` and `gyrocal bias`.
nlohmann::json recording_facts(const std::string& path, const StaticRecording& s) {
  const ImportedRecording& r = s.recording;
  nlohmann::json f;
  f["file"] = path;
  f["samples"] = r.size();
  f["duration_s"] = r.time_s.back() - r.time_s.front();
  f["sample_rate_hz"] = s.timing.sample_rate_hz;
  f["sample_rate_from"] = s.timing.rate_given ? "--rate-hz" : "1 / median time step";
  f["median_step_s"] = s.timing.median_step_s;
  f["jitter_rms_s"] = s.timing.jitter_rms_s;
  f["jitter_max_s"] = s.timing.jitter_max_s;
  f["gaps"] = s.timing.gaps.size();
  std::string axes;
  for (std::size_t a = 0; a < 3; ++a) {
    if (r.has_axis[a]) axes += (axes.empty() ? "" : ",") + std::string(axis_name(a));
  }
  f["axes"] = axes;
  return f;
}

}  // namespace

Status run_allan(const AllanCommand& command, CommandStreams io) {
  const std::string& recording = command.recording;
  const std::string& format = command.format;
  const std::string& spacing = command.spacing;
  const std::optional<double>& max_tau_s = command.max_tau_s;
  if (format != "markdown" && format != "csv" && format != "json") {
    return Error{"--format", "unknown format '" + format + "' (known: markdown, csv, json)"};
  }
  AllanOptions options;
  if (spacing == "log") {
    options.spacing = ClusterSpacing::kLogarithmic;
  } else if (spacing != "octave") {
    return Error{"--spacing", "unknown spacing '" + spacing + "' (known: octave, log)"};
  }
  if (max_tau_s) {
    if (!std::isfinite(*max_tau_s) || *max_tau_s <= 0.0) {
      return Error{"--max-tau", "is " + format_number("%g", *max_tau_s) +
                                    "; the longest cluster time must be finite and > 0 s"};
    }
    options.max_tau_s = max_tau_s;
  }
  auto inputs = read_static_inputs(recording, command.reading, command.model, io.err);
  if (!inputs) return inputs.error();
  const std::optional<model::AnyModelFile>& model = inputs.value().model;
  const StaticRecording& s = inputs.value().recording;
  const ImportedRecording& r = s.recording;
  const double fs_hz = s.timing.sample_rate_hz;
  std::vector<AllanSeriesResult> results;
  std::vector<AllanComparison> table3;
  for (std::size_t a = 0; a < 3; ++a) {
    if (!r.has_axis[a]) continue;
    const std::string name(axis_name(a));
    const std::vector<double>& raw = r.rate_dps[a];
    auto before = analyse_allan(raw, fs_hz, options);
    if (!before) {
      return Error{recording + " axis " + name + ": " + before.error().where, before.error().what};
    }
    results.push_back({name, "raw", before.value()});
    std::optional<AllanAnalysis> after;
    if (model.has_value()) {
      auto c = analyse_allan(inputs.value().compensated[a], fs_hz, options);
      if (!c) return Error{recording + " axis " + name + " compensated", c.error().what};
      after = c.value();
      results.push_back({name, "compensated", c.value()});
    }
    const AllanAnalysis& b = before.value();
    const AllanAnalysis& f = after ? *after : b;
    if (b.fit && f.fit) {
      table3.push_back({name, b.curve, f.curve, *b.fit, *f.fit, b.slope, f.slope});
    }
  }
  for (const std::string& note : s.notes) std::fprintf(io.err, "gyrocal: note: %s\n", note.c_str());
  if (!model.has_value()) {
    std::fprintf(io.err, "gyrocal: note: no --model: only the raw rates are analysed\n");
  }
  std::fprintf(io.err, "gyrocal: %s: %zu samples at %.6g Hz (%s)\n", recording.c_str(), r.size(),
               fs_hz, s.timing.rate_given ? "--rate-hz" : "1 / median time step");
  const nlohmann::json facts = recording_facts(recording, s);
  if (format == "csv") {
    std::fputs(allan_curve_csv(results).c_str(), io.out);
  } else if (format == "json") {
    nlohmann::json doc = allan_curve_json(facts, results);
    if (!table3.empty()) doc["table3"] = nlohmann::json::parse(allan_table_json(table3));
    std::fputs((doc.dump(2) + "\n").c_str(), io.out);
  } else {
    std::string text =
        "# Allan deviation of " + recording + "\n\n" + allan_curve_markdown(facts, results);
    if (!table3.empty()) {
      text += "\n## Table 3: before and after";
      text += model.has_value() ? "\n\n" : " (no --model: 'after' repeats 'before')\n\n";
      text += allan_table_markdown(table3);
    }
    std::fputs(text.c_str(), io.out);
  }
  return Done{};
}

}  // namespace gyrogate::calib
