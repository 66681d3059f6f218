// Ours v2 on simulated three-axis gyros with the 3x3 coupling, bandwidth and temperature
// coefficients (presets mpu6000 and stim300): trained by gyrocal's training on the `calibration`
// scenario, judged on the held-out set of another seed through gyrocal's evaluation
// (calib/evaluation/model_evaluation.hpp), against the recordings' floor columns. The figures of
// every recording are printed (docs/model.md quotes them).
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "calib/evaluation/gyro_model_training.hpp"
#include "calib/evaluation/model_evaluation.hpp"
#include "calib/evaluation/sine_delay.hpp"
#include "calib/sim/simulate_request.hpp"
#include "calib/sim/simulation_scenarios.hpp"
#include "model/training/lead_response.hpp"

namespace gyrogate::calib {
namespace {

class OursV2Accuracy : public ::testing::TestWithParam<const char*> {};

std::vector<ScenarioRecording> simulated(const std::string& scenario, std::uint64_t seed) {
  SimulateRequest request;
  request.scenario = scenario;
  request.preset = ::testing::TestWithParam<const char*>::GetParam();
  // The linear gyro (without issue 27's acceleration and thermal terms): the figures of ours v2
  // as before them; the nonlinear terms are for the residual networks to earn.
  request.errors = "none";
  request.seed = seed;
  auto out = simulate_request(request);
  EXPECT_TRUE(out.ok()) << out.error().message();
  return out.ok() ? std::move(out.value().recordings) : std::vector<ScenarioRecording>{};
}

const AxisEvaluation& axis_of(const std::vector<RecordingEvaluation>& results,
                              const std::string& name, std::size_t axis) {
  for (const RecordingEvaluation& r : results) {
    if (r.name == name) return r.axes.at(axis);
  }
  throw std::runtime_error("no recording " + name);
}

TEST_P(OursV2Accuracy, OnHeldOutRecordings) {
  const std::string preset = GetParam();
  const std::vector<ScenarioRecording> calibration = simulated("calibration", 3);
  ASSERT_EQ(calibration.size(), 1u);
  const protocol::Recording& cal = calibration[0].recording;
  const std::vector<ConditionInput> train = {{"calibration", &cal, 0, cal.size(), 0, 0, true}};
  auto trained = train_gyro_model_file(train, GyroModelTrainingOptions{});
  ASSERT_TRUE(trained.ok()) << trained.error().message();
  const model::GyroModelFile& file = trained.value().file;
  std::printf("%s: %s\n", preset.c_str(), file.training.notes.c_str());
  EXPECT_FALSE(file.trained_only_on_constant_rates);
  EXPECT_EQ(file.model.linear.bias_degree, 1);  // three temperatures and a ramp

  const std::vector<ScenarioRecording> held = simulated("heldout", 7);
  ASSERT_EQ(held.size(), 19u);
  std::vector<ConditionInput> test;
  for (const ScenarioRecording& r : held) {
    test.push_back({r.name, &r.recording, 0, 0, 0, r.recording.size()});
  }
  AnyModelFile model;
  model.gyro = file;
  auto evaluated = evaluate_model_file(model, test);
  ASSERT_TRUE(evaluated.ok()) << evaluated.error().message();
  const std::vector<RecordingEvaluation>& results = evaluated.value();
  for (const RecordingEvaluation& r : results) {
    for (const AxisEvaluation& a : r.axes) {
      ASSERT_TRUE(a.floor_mse_dps2.has_value());
      std::printf(
          "%s %s %s: ours %.4g, raw %.4g (deg/s)^2, floor %.4g, ours / floor %.2f; "
          "in envelope %zu, out %zu\n",
          preset.c_str(), r.name.c_str(), a.axis.c_str(), a.all.model_mse_dps2, a.all.raw_mse_dps2,
          *a.floor_mse_dps2, a.all.model_mse_dps2 / *a.floor_mse_dps2, a.in_envelope.samples,
          a.out_of_envelope.samples);
      // Every sample of the outside-range recording, and only those, is outside the envelope.
      EXPECT_EQ(a.out_of_envelope.samples,
                r.name == "heldout-outside-range" ? a.all.samples : std::size_t{0})
          << r.name;
    }
  }
  // At rest over a 40 degC ramp: the bias' temperature polynomial leaves the floor.
  for (std::size_t a = 0; a < 3; ++a) {
    const AxisEvaluation& e = axis_of(results, "heldout-thermal-ramp", a);
    EXPECT_LT(e.all.model_mse_dps2 / *e.floor_mse_dps2, 1.2) << a;
    EXPECT_LE(e.all.model_mse_dps2, e.all.raw_mse_dps2) << a;
  }
  // At 1.5 times the calibrated range, outside the envelope: the linear stage alone, fitted on
  // the calibration's steady rows, extrapolates to the floor, far below raw.
  for (std::size_t a = 0; a < 3; ++a) {
    const AxisEvaluation& e = axis_of(results, "heldout-outside-range", a);
    EXPECT_LT(e.out_of_envelope.model_mse_dps2 / *e.floor_mse_dps2, 1.3) << a;
    EXPECT_LT(e.out_of_envelope.model_mse_dps2, e.out_of_envelope.raw_mse_dps2) << a;
  }
  // Motion about x alone: y and z only see the coupling, which the stage removes.
  for (std::size_t a = 1; a < 3; ++a) {
    const AxisEvaluation& e = axis_of(results, "heldout-one-axis", a);
    EXPECT_LT(e.all.model_mse_dps2 / *e.floor_mse_dps2, 1.5) << a;
  }
  // Never worse than raw, on any recording and axis. On the STIM300, whose static errors are
  // tiny, the recordings at rest leave raw at the floor, and ours with them.
  for (const RecordingEvaluation& r : results) {
    // Above the calibration's band (vibration, broadband) raw's error is the sensor's own
    // low-pass, which ours keeps: there the stage's scale correction can meet raw's scale error
    // by chance (a gyro reading 0.1 % high hides 0.1 % of its 200 Hz attenuation), so ours is
    // raw's within 0.5 %.
    const bool above_band = r.name.find("vibration") != std::string::npos ||
                            r.name.find("broadband") != std::string::npos;
    // The known limit of the default (the lead filter the identity, docs/model.md): on the
    // STIM300's three-phase sines raw's misalignment, fed by the other axes' phase-shifted rates,
    // cancels part of the sensor's lag by chance; ours removes the misalignment and keeps the
    // lag, so there it is above raw (measured 1.48 at 1 Hz, 1.04 at 10 Hz), at the sensor's own
    // lag error.
    const bool three_phase_sine =
        preset == "stim300" && r.name.find("heldout-sine") != std::string::npos;
    // Elsewhere on the STIM300, whose static errors are tiny, the same chance leaves raw within
    // a few per cent of ours either way (measured: at most 3.4 % above, on the ramp's y).
    const double bound = three_phase_sine      ? 1.6
                         : preset == "stim300" ? 1.05
                         : above_band          ? 1.005
                                               : 1.0;
    for (const AxisEvaluation& a : r.axes) {
      EXPECT_LE(a.all.model_mse_dps2, bound * a.all.raw_mse_dps2) << r.name << " " << a.axis;
      if (preset == "mpu6000") {  // large scale, bias and coupling errors: below raw everywhere
        EXPECT_LT(a.all.model_mse_dps2, a.all.raw_mse_dps2) << r.name << " " << a.axis;
      }
    }
  }
  // The dynamics (issue 23): the sensor's low-pass identified within 3 % of the preset's (262 /
  // 256 Hz, second order); the default lead filter (error at most raw's at every frequency) meets
  // every contract on it: no gain above raw's, no more overshoot, no later settling.
  const double cutoff_hz = preset == "mpu6000" ? 256.0 : 262.0;
  for (std::size_t a = 0; a < 3; ++a) {
    const model::SensorDynamics& d = file.model.lead.sensor[a];
    EXPECT_EQ(d.order, 2) << a;
    EXPECT_NEAR(d.cutoff_hz, cutoff_hz, 0.03 * cutoff_hz) << a;
    const std::span<const double> taps(file.model.lead.coefficients[a].data(),
                                       static_cast<std::size_t>(file.model.lead.taps));
    const model::training::LeadResponse truth =
        model::training::lead_response({2, cutoff_hz, 2000.0}, taps);
    EXPECT_TRUE(truth.meets_contracts) << a;
    EXPECT_LE(truth.max_gain_db, 0.5) << a;
    EXPECT_LE(truth.compensated.overshoot_percent, truth.raw.overshoot_percent + 2.0) << a;
  }
  // The lag at 10 Hz: raw 1.1 to 2.3 sample periods (the low-pass and, on mpu6000, the coupling
  // with the phase-shifted other axes); ours no more than the sensor's own (1.62 / 1.66 samples).
  for (const ScenarioRecording& r : held) {
    if (r.name != "heldout-sine-10hz") continue;
    std::vector<std::vector<double>> raw;
    for (std::size_t a = 0; a < 3; ++a) raw.push_back(r.recording.raw_dps(a));
    const double sample_rate_hz = 1.0 / (r.recording.time_s[1] - r.recording.time_s[0]);
    auto out = compensate_axes(model, raw, r.recording.temp_degC, acc_columns(r.recording));
    ASSERT_TRUE(out.ok()) << out.error().message();
    for (std::size_t a = 0; a < 3; ++a) {
      const auto lag = sine_delay(r.recording.ref_dps(a), out.value()[a], 10.0, sample_rate_hz);
      ASSERT_TRUE(lag.has_value());
      std::printf("%s lag at 10 Hz, axis %zu: %.2f samples\n", preset.c_str(), a,
                  lag->delay_samples);
      EXPECT_LT(std::abs(lag->delay_samples), 1.75) << a;
    }
  }
}

// K(T) (the linear stage's scale temperature slope): trained on the calibration run with and
// without it (the default, which fits it when it validates, against it forced off), scored on a
// thermal ramp with motion (sines of 0.5 R at 1 Hz, phases 0, 2 pi / 3,
// 4 pi / 3, while the chamber ramps T_ref - 20 -> T_ref + 20 degC at 40 degC/min, 60 s): with it
// ours is no worse on any axis (the figures are printed; docs/model.md quotes them).
TEST_P(OursV2Accuracy, ScaleTemperatureSlopeOnAThermalRampWithMotion) {
  const std::string preset = GetParam();
  const std::vector<ScenarioRecording> calibration = simulated("calibration", 3);
  ASSERT_EQ(calibration.size(), 1u);
  const protocol::Recording& cal = calibration[0].recording;
  const std::vector<ConditionInput> train = {{"calibration", &cal, 0, cal.size(), 0, 0, true}};
  SimulateRequest request;
  request.scenario = "profile";
  request.preset = preset;
  request.seed = 7;
  request.seconds = 60.0;
  const double r = preset == "mpu6000" ? 160.0 : 200.0;
  const auto sine = [r](double phase_rad) {
    return "{kind = \"sine\", amplitude_dps = " + std::to_string(0.5 * r) +
           ", frequency_hz = 1.0, phase_rad = " + std::to_string(phase_rad) + "}";
  };
  request.profile_x = sine(0.0);
  request.profile_y = sine(2.0943951023931957);
  request.profile_z = sine(4.1887902047863905);
  request.temperature = "{kind = \"ramp\", from_degC = 5.0, to_degC = 45.0, degC_per_min = 40.0}";
  auto held = simulate_request(request);
  ASSERT_TRUE(held.ok()) << held.error().message();
  const protocol::Recording& h = held.value().recordings.at(0).recording;
  const std::vector<ConditionInput> test = {{"thermal-motion", &h, 0, 0, 0, h.size()}};
  std::array<std::vector<RecordingEvaluation>, 2> results;
  for (const bool with : {false, true}) {
    GyroModelTrainingOptions options;
    if (!with) options.scale_temperature = false;  // with: the default
    auto trained = train_gyro_model_file(train, options);
    ASSERT_TRUE(trained.ok()) << trained.error().message();
    const model::LinearStage& st = trained.value().file.model.linear;
    std::printf("%s K(T) %s: g = %.3e, %.3e, %.3e /degC\n", preset.c_str(),
                with ? "default" : "off", st.scale_temp_per_degC[0], st.scale_temp_per_degC[1],
                st.scale_temp_per_degC[2]);
    AnyModelFile model;
    model.gyro = trained.value().file;
    auto evaluated = evaluate_model_file(model, test);
    ASSERT_TRUE(evaluated.ok()) << evaluated.error().message();
    results[with ? 1 : 0] = evaluated.value();
  }
  for (std::size_t a = 0; a < 3; ++a) {
    const AxisEvaluation& off = results[0].at(0).axes.at(a);
    const AxisEvaluation& on = results[1].at(0).axes.at(a);
    std::printf(
        "%s thermal ramp with motion, axis %zu: ours %.4g default, %.4g without K(T), raw %.4g "
        "(deg/s)^2, floor %.4g; with / without %.3f\n",
        preset.c_str(), a, on.all.model_mse_dps2, off.all.model_mse_dps2, on.all.raw_mse_dps2,
        *on.floor_mse_dps2, on.all.model_mse_dps2 / off.all.model_mse_dps2);
    EXPECT_LE(on.all.model_mse_dps2, 1.01 * off.all.model_mse_dps2) << a;
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, OursV2Accuracy, ::testing::Values("mpu6000", "stim300"));

}  // namespace
}  // namespace gyrogate::calib
