#include "calib/evaluation/lead_response_report.hpp"

#include <cstdio>
#include <span>

namespace gyrogate::calib {

namespace {

std::span<const double> taps_of(const model::LeadFilter& lead, std::size_t axis) {
  return std::span<const double>(lead.coefficients[axis].data(),
                                 static_cast<std::size_t>(lead.taps));
}

// f takes two doubles.
std::string format(const char* f, double a, double b) {
  char text[96];
  std::snprintf(text, sizeof text, f, a, b);
  return text;
}

// f takes one double.
std::string format1(const char* f, double a) {
  char text[64];
  std::snprintf(text, sizeof text, f, a);
  return text;
}

}  // namespace

std::string lead_response_text(const model::LeadFilter& lead,
                               const std::vector<std::string>& axis_names,
                               const model::training::ResponseContracts& contracts) {
  std::string out;
  for (std::size_t a = 0; a < axis_names.size() && a < model::LeadFilter::kMaxAxes; ++a) {
    const model::SensorDynamics& d = lead.sensor[a];
    const std::string& name = axis_names[a];
    if (d.none()) {
      out += "axis " + name + " dynamics: no sensor lag identified (lead filter: the identity)\n";
      continue;
    }
    const model::training::LeadResponse r = lead_response(d, taps_of(lead, a), contracts);
    char line[512];
    std::snprintf(
        line, sizeof line,
        "axis %s dynamics: sensor order %d, %.1f Hz at %.0f Hz; compensated flat "
        "within +-%.2g dB to %.0f Hz, at most %+.2f dB (at %.0f Hz); group delay %.3f "
        "ms (raw %.3f), lag at 10 Hz %.2f samples (raw %.2f); %s (error at most %.3g x raw's)\n",
        name.c_str(), d.order, d.cutoff_hz, d.sample_rate_hz, contracts.max_gain_db,
        r.flat_bandwidth_hz, r.max_gain_db, r.max_gain_at_hz, r.compensated_group_delay_ms,
        r.raw_group_delay_ms, r.compensated_lag_10hz_samples, r.raw_lag_10hz_samples,
        r.meets_contracts ? "meets the contracts" : "MISSES A CONTRACT",
        contracts.max_error_over_raw);
    out += line;
    std::snprintf(line, sizeof line,
                  "  step: overshoot %.2f %% (raw %.2f), rise 10-90 %.3f ms (raw %.3f), delay "
                  "%.3f ms (raw %.3f), 2 %% settling %.3f ms (raw %.3f)\n",
                  r.compensated.overshoot_percent, r.raw.overshoot_percent,
                  r.compensated.rise_10_90_ms, r.raw.rise_10_90_ms, r.compensated.delay_ms,
                  r.raw.delay_ms, r.compensated.settling_ms, r.raw.settling_ms);
    out += line;
    out += "  magnitude:";
    for (const model::training::MagnitudeAt& m : r.vibration) {
      if (m.frequency_hz == 0.0) continue;
      out += format1(" %.0f Hz", m.frequency_hz) +
             format(" %+.2f dB (raw %+.2f);", m.compensated_db, m.raw_db);
    }
    out.back() = '\n';
  }
  return out;
}

std::string lead_response_markdown(const model::LeadFilter& lead,
                                   const std::vector<std::string>& axis_names,
                                   const model::training::ResponseContracts& contracts) {
  std::string out =
      "| axis | sensor | flat to [Hz] | max gain [dB] | overshoot [%] ours / raw | rise 10-90 "
      "[ms] | delay [ms] | settling [ms] | 60 Hz [dB] | 120 Hz [dB] | 200 Hz [dB] | lag 10 Hz "
      "[samples] |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t a = 0; a < axis_names.size() && a < model::LeadFilter::kMaxAxes; ++a) {
    const model::SensorDynamics& d = lead.sensor[a];
    if (d.none()) {
      out += "| " + axis_names[a] + " | no lag identified | | | | | | | | | | |\n";
      continue;
    }
    const model::training::LeadResponse r = lead_response(d, taps_of(lead, a), contracts);
    out += "| " + axis_names[a] + " | " +
           format("order %.0f, %.1f Hz", static_cast<double>(d.order), d.cutoff_hz) + " | " +
           format1("%.0f", r.flat_bandwidth_hz) + " | " + format1("%+.2f", r.max_gain_db) + " | " +
           format("%.2f / %.2f", r.compensated.overshoot_percent, r.raw.overshoot_percent) + " | " +
           format("%.3f / %.3f", r.compensated.rise_10_90_ms, r.raw.rise_10_90_ms) + " | " +
           format("%.3f / %.3f", r.compensated.delay_ms, r.raw.delay_ms) + " | " +
           format("%.3f / %.3f", r.compensated.settling_ms, r.raw.settling_ms);
    for (const model::training::MagnitudeAt& m : r.vibration) {
      out += " | " + format("%+.2f / %+.2f", m.compensated_db, m.raw_db);
    }
    out += " | " + format("%.2f / %.2f", r.compensated_lag_10hz_samples, r.raw_lag_10hz_samples) +
           " |\n";
  }
  return out;
}

nlohmann::json lead_response_json(const model::LeadFilter& lead,
                                  const std::vector<std::string>& axis_names,
                                  const model::training::ResponseContracts& contracts) {
  nlohmann::json out = nlohmann::json::array();
  const auto step_json = [](const model::training::StepMetrics& s) {
    nlohmann::json j;
    j["overshoot_percent"] = s.overshoot_percent;
    j["rise_10_90_ms"] = s.rise_10_90_ms;
    j["delay_ms"] = s.delay_ms;
    j["settling_ms"] = s.settling_ms;
    return j;
  };
  for (std::size_t a = 0; a < axis_names.size() && a < model::LeadFilter::kMaxAxes; ++a) {
    const model::SensorDynamics& d = lead.sensor[a];
    nlohmann::json j;
    j["axis"] = axis_names[a];
    j["sensor_order"] = d.order;
    if (!d.none()) {
      const model::training::LeadResponse r = lead_response(d, taps_of(lead, a), contracts);
      j["sensor_cutoff_hz"] = d.cutoff_hz;
      j["sample_rate_hz"] = d.sample_rate_hz;
      j["raw_step"] = step_json(r.raw);
      j["compensated_step"] = step_json(r.compensated);
      j["flat_bandwidth_hz"] = r.flat_bandwidth_hz;
      j["max_gain_db"] = r.max_gain_db;
      j["max_gain_at_hz"] = r.max_gain_at_hz;
      j["max_error_over_raw"] = r.max_error_ratio;
      j["raw_group_delay_ms"] = r.raw_group_delay_ms;
      j["compensated_group_delay_ms"] = r.compensated_group_delay_ms;
      j["raw_lag_10hz_samples"] = r.raw_lag_10hz_samples;
      j["compensated_lag_10hz_samples"] = r.compensated_lag_10hz_samples;
      j["meets_contracts"] = r.meets_contracts;
      nlohmann::json v = nlohmann::json::array();
      for (const model::training::MagnitudeAt& m : r.vibration) {
        if (m.frequency_hz == 0.0) continue;
        v.push_back({{"frequency_hz", m.frequency_hz},
                     {"raw_db", m.raw_db},
                     {"compensated_db", m.compensated_db}});
      }
      j["magnitude"] = std::move(v);
    }
    out.push_back(std::move(j));
  }
  return out;
}

}  // namespace gyrogate::calib
