// Schema 2 of the model file: one GyroModel per file (model/model_file.hpp).
#include <functional>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "model/gyro_compensator.hpp"
#include "model/model_file.hpp"
#include "model/training/elm_training.hpp"
#include "tests/model/test_data.hpp"

namespace gyrogate::model {
namespace {

using Json = nlohmann::ordered_json;
using Row = std::array<double, 3>;

GyroModelFile sample_file() {
  GyroModelFile f;
  f.axis_names = {"x", "y", "z"};
  GyroModel& m = f.model;
  m.linear = LinearStage::identity(3);
  m.linear.bias_degree = 1;
  m.linear.reference_temp_degC = 22.5;
  m.linear.bias_dps[0] = {0.1, 0.003, 0.0, 0.0};
  m.linear.bias_dps[2] = {-0.2, 0.001, 0.0, 0.0};
  m.linear.scale_matrix = {{{1.0123, 0.0045, -0.001}, {0.002, 0.987, 0.0}, {0.0, 0.01, 1.1}}};
  m.linear.quadratic_per_dps = {1e-4, 0.0, -3e-5};
  // A residual on y seeing x's and y's raw rates (1 and 2 taps) and the temperature.
  ResidualElm r;
  r.inputs.rate_taps = {1, 2, 0};
  r.inputs.temperature = true;
  testing::Gaussian g(3);
  training::Dataset d;
  d.inputs.resize(200, r.inputs.dimension());
  d.targets.resize(200);
  for (int i = 0; i < 200; ++i) {
    d.inputs.row(i) << g.uniform(-30, 30), g.uniform(-30, 30), g.uniform(-30, 30),
        g.uniform(15, 35);
    d.targets(i) = 0.01 * std::sin(d.inputs(i, 0) / 10.0);
  }
  training::ElmSpec spec;
  spec.hidden_neurons = 5;
  spec.activation = Activation::improved(1.5, 0.3, 1.0);
  r.elm = training::train_elm(d, r.inputs.flat_layout(), spec).value();
  m.residual[1] = std::move(r);
  m.envelope.axes = 3;
  m.envelope.has_temperature = true;
  m.envelope.rate_range_dps = {SeenRange{-30.1, 30.2}, SeenRange{-29.9, 30.0}, SeenRange{-1, 1}};
  m.envelope.temp_range_degC = {15.0, 35.0};
  f.trained_only_on_constant_rates = true;
  f.training.method = "ours-v2";
  f.training.samples = 200;
  f.training.mse_dps2 = 1.25e-6;
  f.training.notes = "test";
  return f;
}

TEST(GyroModelFile, RoundTripIsBitExactAndDeterministic) {
  const GyroModelFile f = sample_file();
  ASSERT_TRUE(f.model.validate().ok()) << f.model.validate().error().message();
  const std::string text = to_json(f);
  const auto back = parse_gyro_model_file(text);
  ASSERT_TRUE(back.ok()) << back.error().message();
  const GyroModelFile& b = back.value();
  EXPECT_EQ(to_json(b), text);
  EXPECT_EQ(b.axis_names, f.axis_names);
  EXPECT_EQ(b.model.linear, f.model.linear);
  EXPECT_EQ(b.model.envelope, f.model.envelope);
  EXPECT_TRUE(b.trained_only_on_constant_rates);
  EXPECT_EQ(b.training, f.training);
  EXPECT_FALSE(b.model.residual[0].has_value());
  ASSERT_TRUE(b.model.residual[1].has_value());
  EXPECT_EQ(b.model.residual[1]->inputs, f.model.residual[1]->inputs);
  EXPECT_EQ(b.model.residual[1]->elm.input_weights, f.model.residual[1]->elm.input_weights);
  // The loaded model computes the same bits.
  const std::vector<Row> history = {{5.0, -7.0, 0.5}, {4.5, -6.5, 0.4}};
  const GyroOutput a = f.model.evaluate(history, 20.0), c = b.model.evaluate(history, 20.0);
  EXPECT_EQ(a.rate_dps, c.rate_dps);
  EXPECT_TRUE(c.in_envelope);
  // The documented shape: the top-level keys and the gyro's keys in order.
  const Json j = Json::parse(text);
  EXPECT_EQ(j["schema_version"], 2);
  std::vector<std::string> keys;
  for (const auto& [k, v] : j["gyro"].items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"axes", "linear", "residuals", "envelope",
                                            "trained_only_on_constant_rates", "training"}));
  EXPECT_EQ(j["gyro"]["linear"]["scale_matrix"][0][0], 1.0123);
  EXPECT_EQ(j["gyro"]["residuals"][0]["axis"], "y");
}

// K(T): the optional linear.scale_temp_per_degC round-trips; a file without it (every file
// before it) loads with g = 0 and is written as it was.
TEST(GyroModelFile, TheScaleTemperatureSlopeRoundTripsAndIsOptional) {
  GyroModelFile f = sample_file();
  const std::string before = to_json(f);
  EXPECT_EQ(before.find("scale_temp_per_degC"), std::string::npos);
  auto plain = parse_gyro_model_file(before);
  ASSERT_TRUE(plain.ok()) << plain.error().message();
  EXPECT_EQ(plain.value().model.linear.scale_temp_per_degC, (std::array<double, 3>{0, 0, 0}));
  f.model.linear.scale_temp_per_degC = {-9.8e-5, 6.1e-5, 0.0};
  ASSERT_TRUE(f.model.validate().ok());
  const std::string text = to_json(f);
  const auto back = parse_gyro_model_file(text);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back.value().model.linear, f.model.linear);
  EXPECT_EQ(to_json(back.value()), text);
  const Json j = Json::parse(text);
  EXPECT_EQ(j["gyro"]["linear"]["scale_temp_per_degC"][0], -9.8e-5);
  std::vector<std::string> keys;
  for (const auto& [k, v] : j["gyro"]["linear"].items()) keys.push_back(k);
  EXPECT_EQ(keys.back(), "scale_temp_per_degC");
  // The loaded model computes the same bits, away from T_ref.
  const std::vector<Row> history = {{5.0, -7.0, 0.5}, {4.5, -6.5, 0.4}};
  EXPECT_EQ(f.model.evaluate(history, 31.0).rate_dps,
            back.value().model.evaluate(history, 31.0).rate_dps);
  EXPECT_NE(f.model.evaluate(history, 31.0).rate_dps,
            plain.value().model.evaluate(history, 31.0).rate_dps);
  // Errors name the path.
  Json bad = j;
  bad["gyro"]["linear"]["scale_temp_per_degC"] = {1e-5, 2e-5};
  auto short_one = parse_gyro_model_file(bad.dump());
  ASSERT_FALSE(short_one.ok());
  EXPECT_EQ(short_one.error().where, "gyro.linear.scale_temp_per_degC");
  bad["gyro"]["linear"]["scale_temp_per_degC"] = {1e-5, "warm", 0.0};
  auto text_one = parse_gyro_model_file(bad.dump());
  ASSERT_FALSE(text_one.ok());
  EXPECT_EQ(text_one.error().where.rfind("gyro.linear.scale_temp_per_degC", 0), 0u)
      << text_one.error().message();
}

// The linear stage's acceleration sensitivity H and f0 (model/linear_stage.hpp): absent from a
// stage without them (files as before), round-tripped bit for bit, applied by evaluate() and by
// the compensator only to a sample with accelerations, and the two keys go together.
TEST(GyroModelFile, TheAccelerationSensitivityRoundTripsIsOptionalAndNeedsAccelerations) {
  GyroModelFile f = sample_file();
  EXPECT_EQ(to_json(f).find("acc_sensitivity_dps_per_g"), std::string::npos);
  f.model.linear.acc_sensitivity_dps_per_g = {
      {{-0.1, 0.04, -0.06}, {0.0, -0.09, 0.05}, {0.05, 0.0, -0.08}}};
  f.model.linear.acc_reference_g = {0.0, 0.0, 1.0};
  ASSERT_TRUE(f.model.validate().ok());
  const std::string text = to_json(f);
  const auto back = parse_gyro_model_file(text);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back.value().model.linear, f.model.linear);
  EXPECT_EQ(to_json(back.value()), text);

  // Tilted 90 deg about x (f = 0, 1, 0 g): H (f - f0) = (0.04 + 0.06, -0.09 - 0.05, 0 + 0.08).
  const std::vector<Row> history = {{5.0, -7.0, 0.5}, {4.5, -6.5, 0.4}};
  SensorContext tilted;
  tilted.temp_degC = 22.5;
  tilted.has_acc = true;
  tilted.acc_g = {0.0, 1.0, 0.0};
  SensorContext level = tilted;
  level.acc_g = {0.0, 0.0, 1.0};
  SensorContext without = tilted;
  without.has_acc = false;
  const Row at_level = back.value().model.evaluate(history, level).rate_dps;
  const Row at_tilt = back.value().model.evaluate(history, tilted).rate_dps;
  EXPECT_EQ(back.value().model.evaluate(history, without).rate_dps, at_level);
  const Row expected = {0.10, -0.14, 0.08};
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(at_tilt[a] - at_level[a], expected[a], 1e-12) << a;
  GyroCompensator c(std::make_shared<const GyroModel>(back.value().model));
  const Row raw = history[0];
  const Row compensated = c.correct(raw, tilted).rate_dps;
  GyroCompensator level_c(std::make_shared<const GyroModel>(back.value().model));
  const Row compensated_level = level_c.correct(raw, level).rate_dps;
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(compensated[a] - compensated_level[a], expected[a], 1e-12) << a;
  }

  // The two keys go together; a row of H has three entries (x, y, z of the accelerometer).
  Json bad = Json::parse(text);
  bad["gyro"]["linear"].erase("acc_sensitivity_dps_per_g");
  auto alone = parse_gyro_model_file(bad.dump());
  ASSERT_FALSE(alone.ok());
  EXPECT_EQ(alone.error().where, "gyro.linear.acc_sensitivity_dps_per_g");
  bad = Json::parse(text);
  bad["gyro"]["linear"]["acc_sensitivity_dps_per_g"][1] = {0.1, 0.2};
  auto short_row = parse_gyro_model_file(bad.dump());
  ASSERT_FALSE(short_row.ok());
  EXPECT_EQ(short_row.error().where, "gyro.linear.acc_sensitivity_dps_per_g[1]")
      << short_row.error().message();
}

TEST(GyroModelFile, ALeadFilterRoundTripsAndAFileWithoutOneHasTheIdentity) {
  GyroModelFile f = sample_file();
  f.model.lead = LeadFilter::identity(3);
  f.model.lead.taps = 3;
  f.model.lead.coefficients[0] = {1.75, -0.5, -0.25};
  f.model.lead.coefficients[1] = {1.5, -0.5, 0.0};
  f.model.lead.coefficients[2] = {1.0, 0.0, 0.0};
  ASSERT_TRUE(f.model.validate().ok()) << f.model.validate().error().message();
  EXPECT_EQ(f.model.history_rows(), 3);
  const std::string text = to_json(f);
  const Json j = Json::parse(text);
  EXPECT_EQ(j["gyro"]["lead"]["taps"], 3);
  EXPECT_EQ(j["gyro"]["lead"]["coefficients"][0], (std::vector<double>{1.75, -0.5, -0.25}));
  const auto back = parse_gyro_model_file(text);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back.value().model.lead, f.model.lead);
  EXPECT_EQ(to_json(back.value()), text);
  // The lead runs before the linear stage: x's input is 1.75 * 5 - 0.5 * 4.5 - 0.25 * 4.
  const std::vector<Row> history = {{5.0, -7.0, 0.5}, {4.5, -6.5, 0.4}, {4.0, -6.0, 0.3}};
  const Row deconvolved{5.5, -7.25, 0.5};
  const GyroOutput out = back.value().model.evaluate(history, 20.0);
  const Row lin = f.model.linear.evaluate(deconvolved, 20.0);
  EXPECT_NEAR(out.rate_dps[0], lin[0], 1e-12);  // no residual on x
  EXPECT_NEAR(out.rate_dps[2], lin[2], 1e-12);
  // Without the key (every file before the lead filter): the identity.
  const auto plain = parse_gyro_model_file(to_json(sample_file()));
  ASSERT_TRUE(plain.ok());
  EXPECT_TRUE(plain.value().model.lead.is_identity());
  EXPECT_EQ(Json::parse(to_json(sample_file()))["gyro"].count("lead"), 0U);
  // A lead whose coefficients do not sum to 1 is refused, by path.
  Json bad = j;
  bad["gyro"]["lead"]["coefficients"][1] = {1.5, -0.5, 0.5};
  const auto refused = parse_gyro_model_file(bad.dump());
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().where, "gyro.lead.coefficients[1]");
  bad = j;
  bad["gyro"]["lead"]["taps"] = 33;
  EXPECT_EQ(parse_gyro_model_file(bad.dump()).error().where, "gyro.lead.taps");
}

Error rejection(const std::function<void(Json&)>& edit) {
  Json j = Json::parse(to_json(sample_file()));
  edit(j);
  const auto r = parse_gyro_model_file(j.dump());
  EXPECT_FALSE(r.ok());
  return r.ok() ? Error{} : r.error();
}

TEST(GyroModelFile, ErrorsNameTheJsonPath) {
  EXPECT_EQ(rejection([](Json& j) { j["schema_version"] = 1; }).where, "schema_version");
  EXPECT_EQ(rejection([](Json& j) {
              j["gyro"]["linear"]["scale_matrix"][1] = {1.0, 2.0};
            }).where,
            "gyro.linear.scale_matrix[1]");
  EXPECT_EQ(rejection([](Json& j) { j["gyro"]["linear"]["bias_dps"][2][1] = "hot"; }).where,
            "gyro.linear.bias_dps[2][1]");
  EXPECT_EQ(rejection([](Json& j) { j["gyro"]["linear"]["bias_degree"] = 4; }).where,
            "gyro.linear.bias_degree");
  EXPECT_EQ(rejection([](Json& j) { j["gyro"]["residuals"][0]["axis"] = "w"; }).where,
            "gyro.residuals[0].axis");
  EXPECT_EQ(rejection([](Json& j) {
              j["gyro"]["residuals"][0]["inputs"]["rate_taps"] = {1, 2};
            }).where,
            "gyro.residuals[0].inputs.rate_taps");
  EXPECT_EQ(rejection([](Json& j) { j["gyro"]["residuals"][0]["input_weights"][0] = {1.0}; }).where,
            "gyro.residuals[0].input_weights[0]");
  EXPECT_EQ(rejection([](Json& j) { j["gyro"]["residuals"][0]["residual"] = true; }).where,
            "gyro.residuals[0].residual");
  EXPECT_EQ(rejection([](Json& j) {
              j["gyro"]["envelope"]["rate_range_dps"][2] = {2.0, 1.0};
            }).where,
            "gyro.envelope.rate_range_dps[2]");
  EXPECT_EQ(rejection([](Json& j) { j["gyro"]["envelope"]["margin_fraction"] = -1; }).where,
            "gyro.envelope.margin_fraction");
  EXPECT_EQ(rejection([](Json& j) { j["gyro"].erase("trained_only_on_constant_rates"); }).message(),
            "gyro.trained_only_on_constant_rates: missing");
  EXPECT_EQ(rejection([](Json& j) { j["gyro"]["extra"] = 1; }).message(),
            "gyro.extra: unknown key");
  EXPECT_EQ(rejection([](Json& j) { j["gyro"]["axes"] = {"x", "x", "z"}; }).where, "gyro.axes[1]");
  EXPECT_EQ(rejection([](Json& j) {
              j["gyro"]["axes"] = {"x", "y"};
            }).where,
            "gyro.linear.bias_dps");
}

TEST(GyroModelFile, SchemaOneReaderRejectsSchemaTwo) {
  const auto r = parse_axis_model_file(to_json(sample_file()));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "schema_version");
}

}  // namespace
}  // namespace gyrogate::model
