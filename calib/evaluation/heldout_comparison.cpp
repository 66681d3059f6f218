#include "calib/evaluation/heldout_comparison.hpp"

#include <memory>
#include <utility>

#include "calib/evaluation/lead_response_report.hpp"
#include "calib/evaluation/model_evaluation.hpp"
#include "calib/recording/recording_file.hpp"
#include "calib/sim/simulate_request.hpp"
#include "model/training/lead_filter_fit.hpp"
#include "model/training/stage_inverse.hpp"

namespace gyrogate::calib {

namespace {

Expected<SimulationOutput> simulate(const HeldOutComparisonOptions& o, const char* scenario,
                                    std::uint64_t seed) {
  SimulateRequest r;
  r.scenario = scenario;
  r.preset = o.preset;
  r.errors = o.errors;
  r.seed = seed;
  r.sample_rate_hz = o.sample_rate_hz;
  return simulate_request(r);
}

}  // namespace

HeldOutMethod gyro_model_method(std::string name, const model::GyroModelFile& file) {
  auto model = std::make_shared<const AnyModelFile>(AnyModelFile{std::nullopt, file});
  return {std::move(name),
          [model](const protocol::Recording& r) -> Expected<std::vector<std::vector<double>>> {
            std::vector<std::vector<double>> raw;
            for (std::size_t a = 0; a < r.axis_count(); ++a) raw.push_back(r.raw_dps(a));
            return compensate_axes(*model, raw, r.temp_degC, acc_columns(r));
          }};
}

HeldOutMethod causal_floor_method(std::string name, const model::GyroModelFile& file,
                                  const model::training::ResponseContracts& contracts) {
  auto ours = std::make_shared<const model::GyroModelFile>(file);
  return {
      std::move(name),
      [ours,
       contracts](const protocol::Recording& r) -> Expected<std::vector<std::vector<double>>> {
        const std::size_t axes = r.axis_count();
        std::vector<std::vector<double>> raw;
        for (std::size_t a = 0; a < axes; ++a) raw.push_back(r.raw_dps(a));
        const model::LeadFilter& lead = ours->model.lead;
        bool known = false;
        for (const model::SensorDynamics& d : lead.sensor) known = known || !d.none();
        if (lead.taps < 2 || !known) {
          return compensate_axes(AnyModelFile{std::nullopt, *ours}, raw, r.temp_degC,
                                 acc_columns(r));
        }
        auto rate = sample_rate_hz(r);
        if (!rate) return rate.error();
        // The target: what the sensor would have output without lag, through ours' stage.
        const model::training::StageInverse inverse(ours->model.linear);
        std::vector<std::vector<double>> desired(axes, std::vector<double>(r.size()));
        std::array<double, model::LinearStage::kMaxAxes> ref{};
        for (std::size_t k = 0; k < r.size(); ++k) {
          for (std::size_t a = 0; a < axes; ++a) ref[a] = r.ref_dps(a)[k];
          // As compensate_axes evaluates the stage: 0 degC without a temperature column.
          const auto u = inverse(ref, r.temp_degC.empty() ? 0.0 : r.temp_degC[k]);
          for (std::size_t a = 0; a < axes; ++a) desired[a][k] = u[a];
        }
        model::training::LeadFitSeries s;
        for (std::size_t a = 0; a < axes; ++a) {
          s.raw_dps[a] = raw[a];
          s.desired_dps[a] = desired[a];
        }
        s.end = r.size();
        model::training::LeadFitOptions o;
        o.axes = static_cast<int>(axes);
        o.taps = lead.taps;
        o.sample_rate_hz = rate.value();
        o.contracts = contracts;
        o.lag_weight = 0.0;  // the floor is the recording's best MSE
        auto oracle = model::training::design_lead_filter(std::span(&s, 1), lead.sensor, o);
        if (!oracle) return Error{"causal floor: " + oracle.error().where, oracle.error().what};
        model::GyroModelFile floor = *ours;
        floor.model.lead = oracle.value();
        return compensate_axes(AnyModelFile{std::nullopt, floor}, raw, r.temp_degC, acc_columns(r));
      }};
}

std::string held_out_comparison_markdown(const HeldOutComparison& c) {
  return held_out_markdown(c.rows) +
         "\nOurs over its causal floor (MSE of ours / MSE of the best causal lead filter of the "
         "same length under the same contracts, fitted on that recording):\n\n" +
         held_out_ratio_markdown(c.rows, kOursV2MethodName, kCausalFloorMethodName) +
         "\nOurs' dynamics on the sensor its training identified (ours / raw):\n\n" +
         lead_response_markdown(c.ours_model.model.lead, c.ours_model.axis_names);
}

Expected<HeldOutComparison> run_held_out_comparison(const HeldOutComparisonOptions& o) {
  auto cal = simulate(o, "calibration", o.calibration_seed);
  if (!cal) return Error{"calibration run", cal.error().message()};
  const protocol::Recording& calibration = cal.value().recordings.at(0).recording;

  ConditionInput train{"calibration", &calibration, 0, calibration.size(), 0, 0, true};
  auto ours = train_gyro_model_file({train}, o.ours);
  if (!ours) return Error{"ours", ours.error().message()};
  auto baselines = tuned_baselines(calibration, o.baselines);
  if (!baselines) return baselines.error();

  auto held = simulate(o, "heldout", o.heldout_seed);
  if (!held) return Error{"held-out recordings", held.error().message()};
  std::vector<HeldOutRecording> recordings;
  for (ScenarioRecording& s : held.value().recordings) {
    HeldOutRecording h;
    h.name = s.name;
    h.sine_hz = held_out_sine_hz(s.name);
    h.recording = std::move(s.recording);
    recordings.push_back(std::move(h));
  }
  std::vector<HeldOutMethod> methods = {raw_method()};
  for (HeldOutMethod& m : baselines.value()) methods.push_back(std::move(m));
  methods.push_back(gyro_model_method(kOursV2MethodName, ours.value().file));
  model::training::ResponseContracts contracts;
  contracts.max_error_over_raw = o.ours.lead_max_error_over_raw;
  methods.push_back(causal_floor_method(kCausalFloorMethodName, ours.value().file, contracts));

  auto rows = held_out_table(recordings, methods);
  if (!rows) return rows.error();
  return HeldOutComparison{std::move(rows).value(), std::move(ours).value().file};
}

}  // namespace gyrogate::calib
