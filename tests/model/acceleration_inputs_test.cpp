// The residual inputs beyond the raw rates (model/residual_inputs.hpp): the accelerations and the
// temperature's rate of change (model/temperature_rate.hpp), through GyroModel, the packed
// GyroCompensator, the envelope and the model file.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "model/gyro_compensator.hpp"
#include "model/gyro_model.hpp"
#include "model/model_file.hpp"
#include "model/temperature_rate.hpp"
#include "model/training/elm_training.hpp"
#include "tests/model/test_data.hpp"

namespace gyrogate::model {
namespace {

using Row = std::array<double, 3>;

TEST(TemperatureRate, FollowsARampAfterAFewTimeConstantsAndIsZeroAtRest) {
  const TemperatureRateFilter f{10.0, 100.0};
  ASSERT_TRUE(f.validate().ok());
  TemperatureRateEstimator e(f);
  EXPECT_EQ(e.update(25.0), 0.0);  // the first sample: no rate yet
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(e.update(25.0), 0.0);
  // 2 degC/min = 1/30 degC/s for 60 s (6 time constants): within e^-6 of the slope.
  double rate = 0.0;
  for (int i = 1; i <= 6000; ++i) rate = e.update(25.0 + i / 100.0 / 30.0);
  EXPECT_NEAR(rate, 2.0, 2.0 * std::exp(-6.0) * 1.01);
  EXPECT_GT(rate, 1.99);
  // Cooling: the sign follows.
  for (int i = 1; i <= 6000; ++i) rate = e.update(27.0 - i / 100.0 / 60.0);
  EXPECT_NEAR(rate, -1.0, 0.01);
  e.reset();
  EXPECT_EQ(e.update(40.0), 0.0);
}

TEST(TemperatureRate, ValidationNamesTheField) {
  EXPECT_EQ(TemperatureRateFilter({0.0, 2000.0}).validate().error().where, "time_constant_s");
  EXPECT_EQ(TemperatureRateFilter({10.0, 0.0}).validate().error().where, "sample_rate_hz");
  EXPECT_EQ(TemperatureRateFilter({1e-4, 2000.0}).validate().error().where, "time_constant_s");
}

TEST(ResidualInputs, GathersRatesThenTheTemperatureRateThenAccelerationsThenTheTemperature) {
  ResidualInputs in;
  in.rate_taps = {2, 0, 1};
  in.temperature = true;
  in.temperature_rate = true;
  in.acceleration = {true, false, true};
  ASSERT_TRUE(in.validate(3).ok());
  EXPECT_EQ(in.dimension(), 7);
  EXPECT_EQ(in.flat_layout(), (InputLayout{6, true}));
  const std::vector<Row> history = {{1.0, 2.0, 3.0}, {4.0, 5.0, 6.0}};
  SensorContext c{30.0, -1.5, {0.1, 0.2, 0.97}, true};
  double out[7] = {};
  in.gather(history, c, out);
  EXPECT_EQ(std::vector<double>(out, out + 7),
            (std::vector<double>{1.0, 4.0, 3.0, -1.5, 0.1, 0.97, 30.0}));
  const std::vector<std::string> names = {"x", "y", "z"};
  EXPECT_EQ(in.describe(names), "x (2 taps), z, dT/dt, acc_x, acc_z, T");
  // An acceleration alone is a valid residual; the temperature alone is not.
  ResidualInputs acc_only;
  acc_only.rate_taps = {0, 0, 0};
  acc_only.acceleration = {false, true, false};
  EXPECT_TRUE(acc_only.validate(3).ok());
  ResidualInputs temp_only;
  temp_only.rate_taps = {0, 0, 0};
  temp_only.temperature = true;
  EXPECT_FALSE(temp_only.validate(3).ok());
}

// g-sensitivity the linear stage cannot represent: a bias quadratic in the acceleration along y
// (vibration rectification) and linear in z, and one following the temperature rate.
double acc_error(double acc_y_g, double acc_z_g, double rate_degC_per_min) {
  return 0.08 * acc_y_g * acc_y_g - 0.05 * acc_z_g + 0.01 * rate_degC_per_min;
}

ResidualElm acc_residual() {
  ResidualElm r;
  r.inputs.rate_taps = {1, 0, 0};
  r.inputs.temperature_rate = true;
  r.inputs.acceleration = {false, true, true};
  testing::Gaussian g(21);
  training::Dataset d;
  const int n = 3000;
  d.inputs.resize(n, r.inputs.dimension());
  d.targets.resize(n);
  for (int i = 0; i < n; ++i) {
    const double x = g.uniform(-50, 50), rate = g.uniform(-3, 3), ay = g.uniform(-2, 2),
                 az = g.uniform(-2, 2);
    d.inputs.row(i) << x, rate, ay, az;
    d.targets(i) = acc_error(ay, az, rate);
  }
  training::ElmSpec spec;
  spec.hidden_neurons = 30;
  spec.activation = Activation::improved(1.0, 0.0, 1.0);
  spec.ridge = 1e-10;
  r.elm = training::train_elm(d, r.inputs.flat_layout(), spec).value();
  return r;
}

GyroModel acc_model() {
  GyroModel m;
  m.linear = LinearStage::identity(3);
  m.residual[0] = acc_residual();
  m.envelope.axes = 3;
  m.envelope.has_temperature = true;
  m.envelope.has_temp_rate = true;
  m.envelope.has_acceleration = true;
  const Row lo = {-50, -50, -50}, hi = {50, 50, 50};
  m.envelope.start(lo, SensorContext{10.0, -3.0, {-2.0, -2.0, -2.0}, true});
  m.envelope.extend(hi, SensorContext{40.0, 3.0, {2.0, 2.0, 2.0}, true});
  m.temperature_rate = {5.0, 100.0};
  return m;
}

TEST(AccelerationInputs, TheResidualLearnsTheAccelerationErrorAndIsSkippedWithoutAccelerations) {
  const GyroModel m = acc_model();
  ASSERT_TRUE(m.validate().ok()) << m.validate().error().message();
  EXPECT_TRUE(m.needs_acceleration());
  EXPECT_TRUE(m.needs_temperature_rate());
  const std::vector<Row> history = {{20.0, 1.0, 0.0}};
  const SensorContext c{25.0, 1.0, {0.0, 1.5, -1.0}, true};
  const GyroOutput out = m.evaluate(history, c);
  ASSERT_TRUE(out.in_envelope);
  // The network learned the error (0.24 deg/s here) to within 15 % (9.5 % with this L = 30
  // network and seed): the inputs reach it in the order it was trained on.
  const double truth = acc_error(1.5, -1.0, 1.0);
  EXPECT_NEAR(out.rate_dps[0] - 20.0, truth, 0.15 * truth);
  // The same sample without accelerations: the residual is skipped, and the output says so.
  SensorContext no_acc = c;
  no_acc.has_acc = false;
  const GyroOutput skipped = m.evaluate(history, no_acc);
  EXPECT_FALSE(skipped.in_envelope);
  EXPECT_EQ(skipped.rate_dps[0], 20.0);
  // Outside the accelerations seen (+-2 g, margin 0.2 g): the linear stage alone.
  SensorContext far = c;
  far.acc_g[1] = 2.5;
  EXPECT_FALSE(m.evaluate(history, far).in_envelope);
  // The temperature rate too (+-3 degC/min seen, margin 1).
  SensorContext fast = c;
  fast.temp_rate_degC_per_min = 4.5;
  EXPECT_FALSE(m.evaluate(history, fast).in_envelope);
}

TEST(AccelerationInputs, TheCompensatorEstimatesTheTemperatureRateAndMatchesEvaluate) {
  const auto m = std::make_shared<const GyroModel>(acc_model());
  GyroCompensator c(m);
  TemperatureRateEstimator reference_rate(m->temperature_rate);
  testing::Gaussian g(4);
  int inside = 0;
  for (int n = 0; n < 3000; ++n) {
    const double temp = 25.0 + 0.02 * n / 100.0;  // 1.2 degC/min
    SensorContext ctx{temp, 99.0, {g.uniform(-1, 1), g.uniform(-2, 2), g.uniform(-2, 2)}, true};
    const Row now{g.uniform(-40, 40), g.uniform(-40, 40), g.uniform(-40, 40)};
    const GyroOutput packed = c.correct(now, ctx);  // ignores ctx's rate of 99
    ctx.temp_rate_degC_per_min = reference_rate.update(temp);
    const std::vector<Row> history = {now};
    const GyroOutput reference = m->evaluate(history, ctx);
    EXPECT_EQ(packed.in_envelope, reference.in_envelope);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(packed.rate_dps[i], reference.rate_dps[i], 1e-12);
    }
    inside += reference.in_envelope ? 1 : 0;
  }
  EXPECT_EQ(inside, 3000);
}

TEST(AccelerationInputs, TheModelFileRoundTripsTheNewInputsAndReadsFilesWithoutThem) {
  GyroModelFile f;
  f.axis_names = {"x", "y", "z"};
  f.model = acc_model();
  f.training.method = "ours-v2";
  f.training.samples = 3000;
  const std::string text = to_json(f);
  EXPECT_NE(text.find("\"acceleration\""), std::string::npos);
  EXPECT_NE(text.find("\"temperature_rate\""), std::string::npos);
  EXPECT_NE(text.find("\"acc_range_g\""), std::string::npos);
  auto back = parse_gyro_model_file(text);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(to_json(back.value()), text);
  EXPECT_EQ(back.value().model.residual[0]->inputs, f.model.residual[0]->inputs);
  EXPECT_EQ(back.value().model.envelope, f.model.envelope);
  EXPECT_EQ(back.value().model.temperature_rate, f.model.temperature_rate);
  // A model without the new inputs writes none of the new keys.
  GyroModelFile plain = f;
  plain.model.residual = {};
  plain.model.envelope.has_acceleration = false;
  plain.model.envelope.has_temp_rate = false;
  plain.model.envelope.acc_range_g = {};
  plain.model.envelope.temp_rate_range_degC_per_min = {};
  const std::string plain_text = to_json(plain);
  EXPECT_EQ(plain_text.find("acc_range_g"), std::string::npos);
  EXPECT_EQ(plain_text.find("temperature_rate"), std::string::npos);
  // A residual taking accelerations needs their ranges in the envelope; the error names it.
  GyroModel broken = acc_model();
  broken.envelope.has_acceleration = false;
  ASSERT_FALSE(broken.validate().ok());
  EXPECT_EQ(broken.validate().error().where, "envelope.acceleration");
  // An acceleration list of the wrong size is named by its path.
  std::string bad = text;
  const auto at = bad.find("\"acceleration\": [");
  ASSERT_NE(at, std::string::npos);
  bad.replace(at, std::string("\"acceleration\": [").size(), "\"acceleration\": [ true,");
  auto refused = parse_gyro_model_file(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().where.find("acceleration"), std::string::npos)
      << refused.error().message();
}

}  // namespace
}  // namespace gyrogate::model
