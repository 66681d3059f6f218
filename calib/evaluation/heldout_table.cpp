#include "calib/evaluation/heldout_table.hpp"

#include "base/axes.hpp"

#include <algorithm>

#include "base/number_text.hpp"
#include "calib/evaluation/floor_metrics.hpp"
#include "calib/evaluation/sine_delay.hpp"
#include "calib/recording/recording_file.hpp"

namespace gyrogate::calib {

std::optional<double> held_out_sine_hz(std::string_view name) {
  if (name == "heldout-sine-1hz") return 1.0;
  if (name == "heldout-sine-10hz") return 10.0;
  return std::nullopt;
}

namespace {

// Mean of (out - ref) over [begin, end).
double mean_error(std::span<const double> out, std::span<const double> ref, std::size_t begin,
                  std::size_t end) {
  double s = 0.0;
  for (std::size_t i = begin; i < end; ++i) s += out[i] - ref[i];
  return end > begin ? s / static_cast<double>(end - begin) : 0.0;
}

bool shows_drift(std::string_view recording) {
  return recording.find("thermal") != std::string_view::npos;
}

}  // namespace

Expected<std::vector<HeldOutRow>> held_out_table(const std::vector<HeldOutRecording>& recordings,
                                                 const std::vector<HeldOutMethod>& methods) {
  std::vector<HeldOutRow> rows;
  for (const HeldOutRecording& h : recordings) {
    const protocol::Recording& r = h.recording;
    std::vector<std::vector<std::vector<double>>> outputs;
    for (const HeldOutMethod& m : methods) {
      auto out = m.run(r);
      if (!out) return Error{h.name + ": " + m.name, out.error().message()};
      if (out.value().size() != r.axis_count()) {
        return Error{h.name + ": " + m.name, "gave " + std::to_string(out.value().size()) +
                                                 " axes for a recording of " +
                                                 std::to_string(r.axis_count())};
      }
      outputs.push_back(std::move(out).value());
    }
    const auto rate_hz = sample_rate_hz(r);  // a recording of under 2 samples has no lag
    for (std::size_t axis = 0; axis < r.axis_count(); ++axis) {
      for (std::size_t k = 0; k < methods.size(); ++k) {
        const std::vector<double>& out = outputs[k][axis];
        auto c = compare_to_floor(r.floor_dps(axis), r.ref_dps(axis), out);
        if (!c) {
          return Error{h.name + ": " + methods[k].name + ": " + std::string(axis_name(axis)),
                       c.error().message()};
        }
        HeldOutRow row;
        row.recording = h.name;
        row.axis = axis;
        row.method = methods[k].name;
        row.mse_dps2 = c.value().mse_dps2;
        row.floor_mse_dps2 = c.value().floor_mse_dps2;
        row.mse_over_floor = c.value().mse_over_floor;
        const std::size_t tenth = std::max<std::size_t>(1, out.size() / 10);
        row.mean_error_drift_dps =
            mean_error(out, r.ref_dps(axis), out.size() - tenth, out.size()) -
            mean_error(out, r.ref_dps(axis), 0, tenth);
        if (h.sine_hz && rate_hz) {
          if (const auto d = sine_delay(r.ref_dps(axis), out, *h.sine_hz, rate_hz.value())) {
            row.lag_samples = d->delay_samples;
          }
        }
        rows.push_back(std::move(row));
      }
    }
  }
  return rows;
}

std::string held_out_markdown(const std::vector<HeldOutRow>& rows) {
  std::string out;
  std::size_t i = 0;
  while (i < rows.size()) {
    const std::string& name = rows[i].recording;
    std::size_t end = i;
    std::size_t axes = 0;
    while (end < rows.size() && rows[end].recording == name) {
      axes = std::max(axes, rows[end].axis + 1);
      ++end;
    }
    const bool lag = rows[i].lag_samples.has_value();
    const bool drift = shows_drift(name);
    out += "\n" + name + " (floor MSE";
    for (std::size_t a = 0; a < axes; ++a) {
      for (std::size_t k = i; k < end; ++k) {
        if (rows[k].axis == a) {
          out += std::string(a == 0 ? " " : ", ") + std::string(axis_name(a)) + " " +
                 format_number("%.3g", rows[k].floor_mse_dps2) + " (deg/s)^2";
          break;
        }
      }
    }
    out += ")\n\n| method |";
    for (std::size_t a = 0; a < axes; ++a) {
      out += std::string(" ") + std::string(axis_name(a)) + ": MSE / floor |";
      if (lag) out += std::string(" ") + std::string(axis_name(a)) + ": lag [samples] |";
      if (drift)
        out += std::string(" ") + std::string(axis_name(a)) + ": mean error drift [deg/s] |";
    }
    out += "\n|---|";
    for (std::size_t a = 0; a < axes * (lag || drift ? 2 : 1); ++a) out += "---|";
    out += "\n";
    // Methods in their order of appearance on axis 0.
    for (std::size_t k = i; k < end && rows[k].axis == 0; ++k) {
      out += "| " + rows[k].method + " |";
      for (std::size_t a = 0; a < axes; ++a) {
        for (std::size_t j = i; j < end; ++j) {
          if (rows[j].axis != a || rows[j].method != rows[k].method) continue;
          out += " " + format_number("%.3g", rows[j].mse_over_floor) + " |";
          if (lag) {
            out += " " + (rows[j].lag_samples ? format_number("%.2f", *rows[j].lag_samples) : "-") +
                   " |";
          }
          if (drift) out += " " + format_number("%.3g", rows[j].mean_error_drift_dps) + " |";
        }
      }
      out += "\n";
    }
    i = end;
  }
  return out;
}

std::string held_out_ratio_markdown(const std::vector<HeldOutRow>& rows,
                                    const std::string& numerator, const std::string& denominator) {
  std::vector<std::string> recordings;
  std::size_t axes = 0;
  for (const HeldOutRow& r : rows) {
    if (recordings.empty() || recordings.back() != r.recording) recordings.push_back(r.recording);
    axes = std::max(axes, r.axis + 1);
  }
  std::string out = "| recording |";
  for (std::size_t a = 0; a < axes; ++a) out += std::string(" ") + std::string(axis_name(a)) + " |";
  out += "\n|---|";
  for (std::size_t a = 0; a < axes; ++a) out += "---|";
  out += "\n";
  for (const std::string& name : recordings) {
    out += "| " + name + " |";
    for (std::size_t a = 0; a < axes; ++a) {
      const HeldOutRow* num = nullptr;
      const HeldOutRow* den = nullptr;
      for (const HeldOutRow& r : rows) {
        if (r.recording != name || r.axis != a) continue;
        if (r.method == numerator) num = &r;
        if (r.method == denominator) den = &r;
      }
      out += num != nullptr && den != nullptr && den->mse_dps2 > 0.0
                 ? " " + format_number("%.3g", num->mse_dps2 / den->mse_dps2) + " |"
                 : " - |";
    }
    out += "\n";
  }
  return out;
}

HeldOutMethod raw_method() {
  return {"raw", [](const protocol::Recording& r) -> Expected<std::vector<std::vector<double>>> {
            std::vector<std::vector<double>> out;
            for (std::size_t a = 0; a < r.axis_count(); ++a) out.push_back(r.raw_dps(a));
            return out;
          }};
}

}  // namespace gyrogate::calib
