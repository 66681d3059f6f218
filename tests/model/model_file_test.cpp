#include "model/model_file.hpp"
#include "model/training/elm_training.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/model/test_data.hpp"

namespace gyrogate::model {
namespace {

using Json = nlohmann::ordered_json;

AxisModelFile sample_file() {
  const training::Dataset d =
      testing::one_input([](double x) { return 0.97 * x - 0.003; }, 60, -20.0, 0.0, 0.002, 5);
  training::ElmSpec spec;
  spec.hidden_neurons = 4;
  spec.activation = Activation::improved(9.2817, 3.6410, -0.9325);
  spec.seed = 0xFFFFFFFFFFFFFFF1ull;  // the whole uint64 range survives JSON
  spec.residual = true;
  AxisModel x{"x", training::train_elm(d, InputLayout{}, spec).value(), {}};
  x.training.method = "improved-elm";
  x.training.samples = 60;
  x.training.mse_dps2 = 1.0 / 3.0;
  x.training.mae_dps = 5e-324;  // smallest subnormal
  x.training.fitness_mse_dps2 = 1e300;
  x.training.convergence_mse_dps2 = {0.1, 0.01, -0.0};
  x.training.notes = "unit test";
  return AxisModelFile{{x, AxisModel{"y", std::nullopt, {}}}};
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(AxisModelFile, RoundTripIsBitExact) {
  const AxisModelFile original = sample_file();
  const std::string text = to_json(original);
  auto loaded = parse_axis_model_file(text);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  const AxisModelFile& f = loaded.value();
  ASSERT_EQ(f.axes.size(), 2u);
  const ElmModel& a = *original.axes[0].elm;
  const ElmModel& b = *f.axes[0].elm;
  EXPECT_EQ(b.layout, a.layout);
  EXPECT_EQ(b.activation.kind, a.activation.kind);
  EXPECT_TRUE(same_bits(b.activation.a, a.activation.a));
  EXPECT_TRUE(same_bits(b.activation.c, a.activation.c));
  for (Eigen::Index i = 0; i < a.output_weights.size(); ++i) {
    EXPECT_TRUE(same_bits(b.output_weights(i), a.output_weights(i)));
    EXPECT_TRUE(same_bits(b.input_weights(i, 0), a.input_weights(i, 0)));
    EXPECT_TRUE(same_bits(b.hidden_biases(i), a.hidden_biases(i)));
  }
  EXPECT_TRUE(same_bits(b.output_bias, a.output_bias));
  EXPECT_TRUE(same_bits(b.normalisation.target_scale, a.normalisation.target_scale));
  EXPECT_EQ(b.seed, a.seed);
  EXPECT_TRUE(b.residual);
  EXPECT_EQ(f.axes[0].training, original.axes[0].training);
  EXPECT_TRUE(std::signbit(f.axes[0].training.convergence_mse_dps2[2]));
  EXPECT_FALSE(f.axes[1].elm.has_value());
  EXPECT_EQ(f.find("y"), &f.axes[1]);
  EXPECT_EQ(f.find("z"), nullptr);
  // Saving again gives the same bytes.
  EXPECT_EQ(to_json(f), text);
}

// Applies `edit` to the JSON of the sample file and returns the loader's error.
template <typename Edit>
Error rejection(Edit edit) {
  Json j = Json::parse(to_json(sample_file()));
  edit(j);
  auto r = parse_axis_model_file(j.dump());
  EXPECT_FALSE(r.ok());
  return r.ok() ? Error{} : r.error();
}

TEST(AxisModelFile, RejectsWhatIsNotAModelFile) {
  auto r = parse_axis_model_file("{\"format\": ");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().what.find("not valid JSON"), std::string::npos);
  EXPECT_EQ(parse_axis_model_file("[1, 2]").error().what, "must be a JSON object");
  EXPECT_EQ(rejection([](Json& j) { j["format"] = "other"; }).where, "format");
  const Error v = rejection([](Json& j) { j["schema_version"] = 2; });
  EXPECT_EQ(v.where, "schema_version");
  EXPECT_NE(v.what.find("not supported"), std::string::npos);
  EXPECT_EQ(rejection([](Json& j) { j.erase("axes"); }).message(), "axes: missing");
  EXPECT_EQ(rejection([](Json& j) { j["axes"] = Json::array(); }).where, "axes");
  EXPECT_EQ(rejection([](Json& j) { j["extra"] = 1; }).message(), "extra: unknown key");
}

TEST(AxisModelFile, RejectsMalformedAxes) {
  EXPECT_EQ(rejection([](Json& j) { j["axes"][1]["axis"] = "x"; }).message(),
            "axes[1].axis: axis 'x' appears twice");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["kind"] = "svr"; }).where, "axes[0].kind");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["activation"]["kind"] = "relu"; }).where,
            "axes[0].activation.kind");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["activation"]["a"] = "9"; }).message(),
            "axes[0].activation.a: must be a number");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["output_weights"][2] = nullptr; }).message(),
            "axes[0].output_weights[2]: must be a number");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["hidden_biases"].erase(0); }).where,
            "axes[0].hidden_biases");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["input_weights"][3].push_back(1.0); }).where,
            "axes[0].input_weights[3]");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["input_weights"].erase(0); }).where,
            "axes[0].input_weights");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["input"]["delay_taps"] = 0; }).where,
            "axes[0].input.delay_taps");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["input"]["delay_taps"] = 1ull << 40; }).where,
            "axes[0].input.delay_taps");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["input"]["temperature"] = true; }).where,
            "axes[0].normalisation.input_offset");  // layout needs two inputs now
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["normalisation"]["input_scale"][0] = 0.0; }).where,
            "axes[0].normalisation.input_scale");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["seed"] = -1; }).where, "axes[0].seed");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["output_weights"] = Json::array(); }).where,
            "axes[0].output_weights");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["trainig"] = Json::object(); }).message(),
            "axes[0].trainig: unknown key");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["training"].erase("notes"); }).message(),
            "axes[0].training.notes: missing");
  EXPECT_EQ(rejection([](Json& j) { j["axes"][0]["has_output_bias"] = false; }).where,
            "axes[0].output_bias");
}

TEST(AxisModelFile, RejectsNonFiniteWeights) {
  // JSON has no NaN or infinity: a writer that tried gives null, a huge literal overflows.
  EXPECT_EQ(rejection([](Json& j) {
              j["axes"][0]["output_weights"][1] = std::numeric_limits<double>::quiet_NaN();
            }).message(),
            "axes[0].output_weights[1]: must be a number");
  std::string text = to_json(sample_file());
  const std::string key = "\"output_bias\": ";
  const auto at = text.find(key) + key.size();
  text.replace(at, text.find(',', at) - at, "1e999");
  auto r = parse_axis_model_file(text);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().what.find("not valid JSON"), std::string::npos) << r.error().message();
}

TEST(AxisModelFile, TruncatedFileIsRejected) {
  const std::string text = to_json(sample_file());
  for (std::size_t cut : {std::size_t{0}, text.size() / 3, text.size() / 2, text.size() - 3}) {
    EXPECT_FALSE(parse_axis_model_file(text.substr(0, cut)).ok()) << cut;
  }
}

// The committed schema-1 file (tests/model/data/schema1_model.json, written before schema 2
// existed) loads into the values it holds, applies as before, and saves to the same bytes.
TEST(AxisModelFile, CommittedSchemaOneFileLoadsAsBefore) {
  std::ifstream in(std::string(GYROGATE_SOURCE_DIR) + "/tests/model/data/schema1_model.json");
  ASSERT_TRUE(in) << "fixture missing";
  std::stringstream text;
  text << in.rdbuf();
  const auto file = parse_axis_model_file(text.str());
  ASSERT_TRUE(file.ok()) << file.error().message();
  ASSERT_EQ(file.value().axes.size(), 2u);
  const AxisModel& x = file.value().axes[0];
  EXPECT_EQ(x.axis, "x");
  ASSERT_TRUE(x.elm.has_value());
  const ElmModel& m = *x.elm;
  EXPECT_EQ(m.layout, (InputLayout{1, true}));
  EXPECT_EQ(m.activation.kind, ActivationKind::kImproved);
  EXPECT_EQ(m.activation.a, 2.5);
  EXPECT_EQ(m.activation.b, 0.25);
  EXPECT_EQ(m.activation.c, -1.5);
  EXPECT_EQ(m.normalisation.input_offset(1), 25.0);
  EXPECT_EQ(m.normalisation.input_scale(0), 10.5);
  EXPECT_EQ(m.normalisation.target_offset, -10.2);
  EXPECT_EQ(m.normalisation.target_scale, 10.3);
  EXPECT_EQ(m.input_weights(1, 0), -0.35);
  EXPECT_EQ(m.input_weights(0, 1), -0.1);
  EXPECT_EQ(m.hidden_biases(1), 0.9);
  EXPECT_EQ(m.output_weights(0), -0.7);
  EXPECT_EQ(m.output_bias, 0.05);
  EXPECT_FALSE(m.residual);
  EXPECT_EQ(m.seed, 7u);
  EXPECT_EQ(m.ridge, 1e-8);
  EXPECT_EQ(x.training.samples, 300u);
  EXPECT_EQ(x.training.convergence_mse_dps2, (std::vector<double>{0.002, 1.6e-6}));
  EXPECT_FALSE(file.value().axes[1].elm.has_value());
  // The output by the documented equation (docs/formats.md), computed here independently.
  const double raw = -12.0, temp = 31.0;
  const double xn[2] = {(raw + 10.0) / 10.5, (temp - 25.0) / 15.0};
  double y = 0.05;
  const double w[2][2] = {{0.8, -0.1}, {-0.35, 0.6}}, bh[2] = {0.1, 0.9}, beta[2] = {-0.7, 0.2};
  for (int i = 0; i < 2; ++i) {
    const double z = w[i][0] * xn[0] + w[i][1] * xn[1] + bh[i];
    y += beta[i] * (-1.5 / (1.0 + std::exp(-2.5 * (z - 0.25))));
  }
  const double inputs[2] = {raw, temp};
  EXPECT_NEAR(m.predict_one(inputs), y * 10.3 - 10.2, 1e-12);
  EXPECT_EQ(to_json(file.value()), text.str());
}

}  // namespace
}  // namespace gyrogate::model
