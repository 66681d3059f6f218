#include "calib/sim/simulate_request.hpp"

#include <algorithm>
#include <string_view>
#include <utility>
#include <vector>

#include "calib/io/text_file.hpp"
#include "calib/sim/gyro_presets.hpp"
#include "calib/sim/profile_toml.hpp"
#include "calib/sim/simulation_plan.hpp"
#include "calib/sim/simulation_scenarios.hpp"

namespace gyrogate::calib {
namespace {

constexpr const char* kKnownScenarios =
    "paper, constant, static, profile, plan, calibration, heldout, heldout-<name>";

Expected<ScenarioRecording> one(std::string name, Expected<protocol::Recording> recording) {
  if (!recording.ok()) return recording.error();
  return ScenarioRecording{std::move(name), std::move(recording).value(), 0};
}

// The turntable of the profile scenario: --profile for every axis, --profile-x/-y/-z for one.
Expected<TurntableProfile> profile_rates(const SimulateRequest& r) {
  TurntableProfile rates;
  if (!r.profile_all.empty()) {
    Expected<RateProfile> all = parse_rate_profile_text(r.profile_all, "--profile");
    if (!all.ok()) return all.error();
    rates = TurntableProfile::same(all.value());
  }
  const std::pair<const std::string*, RateProfile*> axes[] = {
      {&r.profile_x, &rates.x}, {&r.profile_y, &rates.y}, {&r.profile_z, &rates.z}};
  const char* options[] = {"--profile-x", "--profile-y", "--profile-z"};
  for (std::size_t a = 0; a < 3; ++a) {
    if (axes[a].first->empty()) continue;
    Expected<RateProfile> profile = parse_rate_profile_text(*axes[a].first, options[a]);
    if (!profile.ok()) return profile.error();
    *axes[a].second = std::move(profile).value();
  }
  return rates;
}

// The preset with only the terms of --errors kept.
Expected<GyroErrorParams> select_error_terms(const GyroErrorParams& params,
                                             const std::string& errors) {
  if (errors.empty() || errors == "all") return params;
  if (errors == "none") return without_nonlinear_terms(params);
  std::vector<NonlinearTerm> kept;
  std::size_t start = 0;
  while (start <= errors.size()) {
    const std::size_t comma = std::min(errors.find(',', start), errors.size());
    Expected<NonlinearTerm> term =
        parse_nonlinear_term(std::string_view(errors).substr(start, comma - start), "--errors");
    if (!term.ok()) return term.error();
    kept.push_back(term.value());
    start = comma + 1;
  }
  return with_nonlinear_terms_only(params, kept);
}

}  // namespace

Expected<SimulationOutput> simulate_request(const SimulateRequest& r) {
  const bool has_profile = !r.profile_all.empty() || !r.profile_x.empty() || !r.profile_y.empty() ||
                           !r.profile_z.empty();
  SimulationOutput out;
  out.scenario = r.scenario;
  if (out.scenario.empty())
    out.scenario = !r.plan_path.empty() ? "plan" : has_profile ? "profile" : "paper";
  const std::string& scenario = out.scenario;
  if (has_profile && scenario != "profile") {
    return Error{"--profile", "applies to --scenario profile only (got '" + scenario + "')"};
  }
  if (!r.plan_path.empty() && scenario != "plan") {
    return Error{"--plan", "applies to --scenario plan only (got '" + scenario + "')"};
  }
  const bool takes_temperature =
      scenario == "constant" || scenario == "static" || scenario == "profile";
  if (!r.temperature.empty() && !takes_temperature) {
    return Error{"--temperature", "applies to constant, static and profile (the scenario '" +
                                      scenario + "' sets its own temperatures)"};
  }
  Expected<GyroErrorParams> preset = gyro_preset(r.preset);
  if (!preset.ok()) return preset.error();
  Expected<GyroErrorParams> selected = select_error_terms(preset.value(), r.errors);
  if (!selected.ok()) return selected.error();
  GyroErrorParams params = selected.value();
  if (!r.temperature.empty()) {
    Expected<TemperatureProfile> temperature =
        parse_temperature_text(r.temperature, "--temperature");
    if (!temperature.ok()) return temperature.error();
    params.temperature = temperature.value();
  }
  const double fs = r.sample_rate_hz;
  const std::size_t samples = r.seconds > 0 ? static_cast<std::size_t>(r.seconds * fs) : r.samples;

  if (scenario == "paper") {
    Expected<std::vector<ScenarioRecording>> recordings = paper_scenario(r.seed, params);
    if (!recordings.ok()) return recordings.error();
    out.recordings = std::move(recordings).value();
    out.is_set = true;
    return out;
  }
  Expected<ScenarioRecording> single = Error{"--scenario", "unknown"};
  if (scenario == "constant" || scenario == "static") {
    const double rate_dps = scenario == "static" ? 0.0 : r.rate_dps;
    single = one(scenario, simulate(TurntableProfile::same(RateProfile::constant(rate_dps)), params,
                                    fs, samples, r.seed));
  } else if (scenario == "profile") {
    if (!has_profile) {
      return Error{"--scenario", "profile needs --profile or --profile-x/-y/-z"};
    }
    Expected<TurntableProfile> rates = profile_rates(r);
    if (!rates.ok()) return rates.error();
    single = one(scenario, simulate(rates.value(), params, fs, samples, r.seed));
  } else if (scenario == "plan") {
    if (r.plan_path.empty()) return Error{"--scenario", "plan needs --plan FILE"};
    Expected<std::string> text = load_text(r.plan_path);
    if (!text.ok()) return text.error();
    Expected<SimulationPlan> plan =
        parse_simulation_plan(text.value(), r.plan_path, params.reference_temp_degC);
    if (!plan.ok()) return plan.error();
    single = one(scenario, simulate_plan(plan.value(), params, fs, r.seed));
  } else if (scenario == kCalibrationScenario || scenario == "heldout" ||
             held_out_index(scenario) >= 0) {
    Expected<double> range = gyro_preset_range_of_use_dps(r.preset);
    if (!range.ok()) return range.error();
    if (scenario == kCalibrationScenario) {
      single =
          one(scenario, simulate_plan(calibration_plan(range.value(), params.reference_temp_degC),
                                      params, fs, r.seed));
    } else {
      for (std::string_view name : held_out_scenario_names()) {
        if (scenario != "heldout" && scenario != name) continue;
        Expected<SimulationPlan> plan =
            held_out_plan(name, range.value(), params.reference_temp_degC, params.temperature);
        if (!plan.ok()) return plan.error();
        const auto index = static_cast<std::uint64_t>(held_out_index(name));
        Expected<ScenarioRecording> recording = one(
            std::string(name), simulate_plan(plan.value(), params, fs, derive_seed(r.seed, index)));
        if (!recording.ok()) return recording.error();
        out.recordings.push_back(std::move(recording).value());
      }
      out.is_set = scenario == "heldout";
      return out;
    }
  } else {
    if (scenario.rfind("heldout-", 0) == 0) {
      return held_out_plan(scenario, 1.0, params.reference_temp_degC, params.temperature).error();
    }
    return Error{"--scenario",
                 "unknown scenario '" + scenario + "' (known: " + kKnownScenarios + ")"};
  }
  if (!single.ok()) return single.error();
  out.recordings.push_back(std::move(single).value());
  return out;
}

}  // namespace gyrogate::calib
