#include "model/model_file.hpp"
#include "model/training/elm_training.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/model/test_data.hpp"

namespace gyrogate::model {
namespace {

using Json = nlohmann::ordered_json;

ModelFile sample_file() {
  const Dataset d =
      testing::one_input([](double x) { return 0.97 * x - 0.003; }, 60, -20.0, 0.0, 0.002, 5);
  ElmSpec spec;
  spec.hidden_neurons = 4;
  spec.activation = Activation::improved(9.2817, 3.6410, -0.9325);
  spec.seed = 0xFFFFFFFFFFFFFFF1ull;  // the whole uint64 range survives JSON
  spec.residual = true;
  AxisModel x{"x", train_elm(d, InputLayout{}, spec).value(), {}};
  x.training.method = "improved-elm";
  x.training.samples = 60;
  x.training.mse_dps2 = 1.0 / 3.0;
  x.training.mae_dps = 5e-324;  // smallest subnormal
  x.training.fitness_mse_dps2 = 1e300;
  x.training.convergence_mse_dps2 = {0.1, 0.01, -0.0};
  x.training.notes = "unit test";
  return ModelFile{{x, AxisModel{"y", std::nullopt, {}}}};
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(ModelFile, RoundTripIsBitExact) {
  const ModelFile original = sample_file();
  const std::string text = to_json(original);
  auto loaded = parse_model_file(text);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  const ModelFile& f = loaded.value();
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
  auto r = parse_model_file(j.dump());
  EXPECT_FALSE(r.ok());
  return r.ok() ? Error{} : r.error();
}

TEST(ModelFile, RejectsWhatIsNotAModelFile) {
  auto r = parse_model_file("{\"format\": ");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().what.find("not valid JSON"), std::string::npos);
  EXPECT_EQ(parse_model_file("[1, 2]").error().what, "must be a JSON object");
  EXPECT_EQ(rejection([](Json& j) { j["format"] = "other"; }).where, "format");
  const Error v = rejection([](Json& j) { j["schema_version"] = 2; });
  EXPECT_EQ(v.where, "schema_version");
  EXPECT_NE(v.what.find("not supported"), std::string::npos);
  EXPECT_EQ(rejection([](Json& j) { j.erase("axes"); }).message(), "axes: missing");
  EXPECT_EQ(rejection([](Json& j) { j["axes"] = Json::array(); }).where, "axes");
  EXPECT_EQ(rejection([](Json& j) { j["extra"] = 1; }).message(), "extra: unknown key");
}

TEST(ModelFile, RejectsMalformedAxes) {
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

TEST(ModelFile, RejectsNonFiniteWeights) {
  // JSON has no NaN or infinity: a writer that tried gives null, a huge literal overflows.
  EXPECT_EQ(rejection([](Json& j) {
              j["axes"][0]["output_weights"][1] = std::numeric_limits<double>::quiet_NaN();
            }).message(),
            "axes[0].output_weights[1]: must be a number");
  std::string text = to_json(sample_file());
  const std::string key = "\"output_bias\": ";
  const auto at = text.find(key) + key.size();
  text.replace(at, text.find(',', at) - at, "1e999");
  auto r = parse_model_file(text);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().what.find("not valid JSON"), std::string::npos) << r.error().message();
}

TEST(ModelFile, TruncatedFileIsRejected) {
  const std::string text = to_json(sample_file());
  for (std::size_t cut : {std::size_t{0}, text.size() / 3, text.size() / 2, text.size() - 3}) {
    EXPECT_FALSE(parse_model_file(text.substr(0, cut)).ok()) << cut;
  }
}

}  // namespace
}  // namespace gyrogate::model
