#include "model/training/gyro_training.hpp"

#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "model/gyro_compensator.hpp"
#include "model/model_file.hpp"
#include "tests/model/test_data.hpp"

namespace gyrogate::model::training {
namespace {

using Row = std::array<double, 3>;

// The truth: a three-axis MEMS-like gyro, bias linear in temperature around 25 degC, full 3x3
// scale-and-misalignment matrix, quadratic non-linearity.
LinearStage truth() {
  LinearStage s = LinearStage::identity(3);
  s.bias_degree = 1;
  s.reference_temp_degC = 25.0;
  s.bias_dps[0] = {0.5, 0.01, 0.0, 0.0};
  s.bias_dps[1] = {-0.3, -0.02, 0.0, 0.0};
  s.bias_dps[2] = {0.1, 0.005, 0.0, 0.0};
  s.scale_matrix = {{{1.02, 0.015, -0.004}, {-0.01, 0.97, 0.02}, {0.006, -0.012, 1.01}}};
  s.quadratic_per_dps = {1e-4, -5e-5, 2e-4};
  return s;
}

// Columns of one synthetic recording.
struct Columns {
  std::array<std::vector<double>, 3> raw, ref;
  std::vector<double> temp;

  GyroSeries series() const {
    GyroSeries s;
    for (int a = 0; a < 3; ++a) {
      s.raw_dps[a] = raw[a];
      s.reference_dps[a] = ref[a];
    }
    s.temp_degC = temp;
    return s;
  }
};

// n samples: raw rates moving independently on each axis (a random walk kept in +-limit deg/s),
// temperature ramping 10 -> 40 degC; reference = truth(raw, T) + extra(raw) + noise.
template <typename Extra>
Columns recording(int n, double limit, double noise, std::uint64_t seed, Extra extra) {
  testing::Gaussian g(seed);
  const LinearStage t = truth();
  Columns c;
  Row raw{g.uniform(-limit, limit), g.uniform(-limit, limit), g.uniform(-limit, limit)};
  for (int k = 0; k < n; ++k) {
    for (double& v : raw) {
      v += 0.05 * limit * g();
      if (v > limit) v = 2 * limit - v;
      if (v < -limit) v = -2 * limit - v;
    }
    const double temp = 10.0 + 30.0 * k / (n - 1);
    const Row w = t.evaluate(raw, temp);
    const Row e = extra(raw);
    for (int a = 0; a < 3; ++a) {
      c.raw[a].push_back(raw[a]);
      c.ref[a].push_back(w[a] + e[a] + noise * g());
    }
    c.temp.push_back(temp);
  }
  return c;
}

// The raw rates that stage t maps to w at temp_degC (what the gyro senses of w), by iterating
// raw <- raw + (w - t(raw)).
Row sensed_for(const LinearStage& t, const Row& w, double temp_degC) {
  Row raw = w;
  for (int it = 0; it < 30; ++it) {
    const Row out = t.evaluate(raw, temp_degC);
    for (int a = 0; a < 3; ++a) raw[a] += w[a] - out[a];
  }
  return raw;
}

Row no_extra(const Row&) { return {0.0, 0.0, 0.0}; }

// What the linear stage cannot represent, on x: a saturating coupling with y's rate.
Row coupling_extra(const Row& raw) { return {0.2 * std::tanh(raw[1] / 15.0), 0.0, 0.0}; }

GyroTrainOptions quick_options() {
  GyroTrainOptions o;
  o.search.pso.iterations = 10;
  return o;
}

TEST(GyroTraining, RecoversAKnownLinearStageAndDropsNetworksThatOnlyLearnNoise) {
  const Columns c = recording(20000, 100.0, 0.01, 3, no_extra);
  const GyroSeries s = c.series();
  auto r = train_gyro_model(std::span(&s, 1), quick_options());
  ASSERT_TRUE(r.ok()) << r.error().message();
  const LinearStage& got = r.value().file.model.linear;
  const LinearStage t = truth();
  EXPECT_EQ(got.bias_degree, 1);  // the temperature spans 30 degC
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(got.scale_matrix[i][j], t.scale_matrix[i][j], 2e-5);
    // The bias is the stage's raw output at rest around T_ref (the mean training temperature).
    EXPECT_NEAR(got.bias_at(i, 25.0), t.bias_at(i, 25.0), 2e-3) << i;
    EXPECT_NEAR(got.bias_at(i, 40.0) - got.bias_at(i, 10.0),
                t.bias_at(i, 40.0) - t.bias_at(i, 10.0), 2e-3)
        << i;
    EXPECT_NEAR(got.quadratic_per_dps[i], t.quadratic_per_dps[i], 1e-6) << i;
  }
  // White noise only is left: no network beats the linear stage by 2 % on held-out rows.
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(r.value().residual[i].has_value());
    EXPECT_FALSE(r.value().residual[i]->kept) << i;
    EXPECT_FALSE(r.value().file.model.residual[i].has_value()) << i;
    EXPECT_NEAR(r.value().training_error[i].mse, 1e-4, 1e-5) << i;  // the noise, 0.01^2
  }
  EXPECT_FALSE(r.value().file.trained_only_on_constant_rates);
  EXPECT_EQ(r.value().file.training.samples, 20000u);
  EXPECT_EQ(r.value().file.training.method, "ours-v2");
}

TEST(GyroTraining, TheResidualNetworkRemovesAKnownNonLinearity) {
  const Columns c = recording(20000, 50.0, 0.002, 4, coupling_extra);
  const GyroSeries s = c.series();
  auto r = train_gyro_model(std::span(&s, 1), quick_options());
  ASSERT_TRUE(r.ok()) << r.error().message();
  const GyroTrainReport& rep = r.value();
  ASSERT_TRUE(rep.file.model.residual[0].has_value());
  // Forward selection found the input that matters, y's rate, and not z's. (In the additive
  // network, ElmSpec::input_group, x's own rate joins it: a function of x alone beside the one of
  // y costs the fit little, and its short search found 2 % more on the hold-out.)
  EXPECT_EQ(rep.file.model.residual[0]->inputs.rate_taps[1], 1);
  EXPECT_EQ(rep.file.model.residual[0]->inputs.rate_taps[2], 0);
  EXPECT_FALSE(rep.file.model.residual[0]->inputs.temperature);
  EXPECT_FALSE(rep.file.model.residual[1].has_value());  // y and z: noise only
  EXPECT_FALSE(rep.file.model.residual[2].has_value());
  // On x the linear stage leaves the non-linear part of the tanh coupling (MSE 2.2e-3
  // (deg/s)^2); the network takes it to 2.5e-5 (the noise is 4e-6).
  EXPECT_GT(rep.linear_training_error[0].mse, 1e-3);
  EXPECT_LT(rep.training_error[0].mse, 0.02 * rep.linear_training_error[0].mse)
      << rep.training_error[0].mse << " against " << rep.linear_training_error[0].mse;

  // Held out: a new recording of the same gyro, through the compensator.
  const Columns test = recording(5000, 45.0, 0.002, 99, coupling_extra);
  GyroCompensator comp(std::make_shared<const GyroModel>(rep.file.model));
  double sq = 0.0, lin_sq = 0.0;
  int inside = 0;
  for (std::size_t k = 0; k < test.temp.size(); ++k) {
    const Row raw{test.raw[0][k], test.raw[1][k], test.raw[2][k]};
    const GyroOutput out = comp.correct(raw, test.temp[k]);
    inside += out.in_envelope ? 1 : 0;
    const double lin = rep.file.model.linear.evaluate(raw, test.temp[k])[0];
    sq += std::pow(out.rate_dps[0] - test.ref[0][k], 2);
    lin_sq += std::pow(lin - test.ref[0][k], 2);
  }
  EXPECT_EQ(inside, 5000);
  EXPECT_LT(sq, 0.05 * lin_sq) << sq / 5000 << " against " << lin_sq / 5000;
}

// Acceleration-dependent errors (model/residual_inputs.hpp): x's bias follows the specific
// force along y (g-sensitivity, 0.1 deg/s/g) and the square of z's (vibration rectification,
// 0.05 deg/s/g^2), which no linear stage of the rates represents. Forward selection offers the
// three accelerations (each spans 4 g) and keeps those that matter.
TEST(GyroTraining, TheResidualLearnsAccelerationErrorsFromTheAccelerometer) {
  Columns c = recording(20000, 50.0, 0.002, 6, no_extra);
  testing::Gaussian g(61);
  std::array<std::vector<double>, 3> acc;
  Row a{0.0, 0.0, 1.0};
  for (std::size_t k = 0; k < c.temp.size(); ++k) {
    for (double& v : a) {
      v += 0.1 * g();
      if (v > 2.0) v = 4.0 - v;
      if (v < -2.0) v = -4.0 - v;
    }
    for (int i = 0; i < 3; ++i) acc[i].push_back(a[i]);
    // The raw rate carries the error; the reference is the truth.
    c.raw[0][k] += 0.1 * a[1] + 0.05 * a[2] * a[2];
  }
  GyroSeries s = c.series();
  s.acc_g = {acc[0], acc[1], acc[2]};
  auto r = train_gyro_model(std::span(&s, 1), quick_options());
  ASSERT_TRUE(r.ok()) << r.error().message();
  const GyroTrainReport& rep = r.value();
  // The linear part, 0.1 deg/s/g along y, is the linear stage's acceleration sensitivity (as a
  // correction: -0.1); what is not linear, the rectification along z, the network's.
  const LinearStage& lin = rep.file.model.linear;
  ASSERT_TRUE(lin.uses_acceleration()) << rep.file.training.notes;
  EXPECT_NEAR(lin.acc_sensitivity_dps_per_g[0][1], -0.1, 0.01) << rep.file.training.notes;
  ASSERT_TRUE(rep.file.model.residual[0].has_value()) << rep.file.training.notes;
  const ResidualInputs& in = rep.file.model.residual[0]->inputs;
  EXPECT_TRUE(in.acceleration[2]) << rep.file.training.notes;
  EXPECT_TRUE(rep.file.model.envelope.has_acceleration);
  // The linear stage leaves what 0.05 a_z^2 has beyond its best line in a_z (a_z a reflected
  // random walk in [-2, 2] g: a few 1e-3 (deg/s)^2); the network takes it below 5 % of that.
  EXPECT_GT(rep.linear_training_error[0].mse, 1e-3);
  EXPECT_LT(rep.training_error[0].mse, 0.05 * rep.linear_training_error[0].mse)
      << rep.training_error[0].mse << " against " << rep.linear_training_error[0].mse;
  // Without the accelerometer the same data leave x above the linear stage's level with H.
  GyroSeries blind = s;
  blind.acc_g = {};
  auto b = train_gyro_model(std::span(&blind, 1), quick_options());
  ASSERT_TRUE(b.ok()) << b.error().message();
  EXPECT_GT(b.value().training_error[0].mse, 0.5 * rep.linear_training_error[0].mse);
  // The model file keeps the inputs.
  auto back = parse_gyro_model_file(to_json(rep.file));
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back.value().model.residual[0]->inputs, in);
}

TEST(GyroTraining, RecordsTheEnvelopeAndFallsBackToTheLinearStageOutsideIt) {
  const Columns c = recording(20000, 50.0, 0.002, 4, coupling_extra);
  const GyroSeries s = c.series();
  auto r = train_gyro_model(std::span(&s, 1), quick_options());
  ASSERT_TRUE(r.ok()) << r.error().message();
  const GyroModel& m = r.value().file.model;
  // The envelope: each axis' raw range and the temperature range of the training rows.
  for (int a = 0; a < 3; ++a) {
    const auto [lo, hi] = std::minmax_element(c.raw[a].begin(), c.raw[a].end());
    EXPECT_EQ(m.envelope.rate_range_dps[a].lo, *lo);
    EXPECT_EQ(m.envelope.rate_range_dps[a].hi, *hi);
  }
  EXPECT_TRUE(m.envelope.has_temperature);
  EXPECT_EQ(m.envelope.temp_range_degC.lo, 10.0);
  EXPECT_EQ(m.envelope.temp_range_degC.hi, 40.0);
  ASSERT_TRUE(m.residual[0].has_value());
  GyroCompensator comp(std::make_shared<const GyroModel>(m));
  // Inside: the output is the truth with the coupling (y = 30 deg/s: 0.2 tanh(2) = 0.19 deg/s),
  // which the linear stage alone misses by 0.02 deg/s.
  const Row probe{10.0, 30.0, 0.0};
  const GyroOutput in = comp.correct(probe, 25.0);
  EXPECT_TRUE(in.in_envelope);
  const double want = truth().evaluate(probe, 25.0)[0] + coupling_extra(probe)[0];
  EXPECT_NEAR(in.rate_dps[0], want, 0.005);
  EXPECT_GT(std::abs(m.linear.evaluate(probe, 25.0)[0] - want), 0.015);
  // Outside (x at 120 deg/s; temperature at 70 degC): the linear stage alone, and said so.
  for (const auto& [row, temp] :
       {std::pair{Row{120.0, 30.0, 0.0}, 25.0}, std::pair{Row{10.0, 30.0, 0.0}, 70.0}}) {
    comp.reset();
    const GyroOutput out = comp.correct(row, temp);
    EXPECT_FALSE(out.in_envelope);
    EXPECT_EQ(out.rate_dps, m.linear.evaluate(row, temp));
  }
}

TEST(GyroTraining, AModelOfConstantRatesOnlySaysSo) {
  // Each axis alone at -50, 0 and +50 deg/s, constant temperature: enough for the linear stage
  // (degree 0), but no motion.
  std::vector<Columns> runs;
  const LinearStage t = truth();
  testing::Gaussian g(7);
  for (int axis = 0; axis < 3; ++axis) {
    for (double rate : {-50.0, 0.0, 50.0}) {
      Columns c;
      Row w{0.0, 0.0, 0.0};
      w[axis] = rate;
      for (int k = 0; k < 400; ++k) {
        const Row raw = sensed_for(t, w, 25.0);
        for (int a = 0; a < 3; ++a) {
          c.raw[a].push_back(raw[a] + 0.01 * g());
          c.ref[a].push_back(w[a]);
        }
        c.temp.push_back(25.0);
      }
      runs.push_back(std::move(c));
    }
  }
  std::vector<GyroSeries> series;
  for (const Columns& c : runs) series.push_back(c.series());
  auto r = train_gyro_model(series, quick_options());
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_TRUE(r.value().file.trained_only_on_constant_rates);
  EXPECT_EQ(r.value().file.model.linear.bias_degree, 0);
  EXPECT_NEAR(r.value().file.model.linear.scale_matrix[0][1], t.scale_matrix[0][1], 1e-3);
  // The schema-2 file says it too.
  auto back = parse_gyro_model_file(to_json(r.value().file));
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_TRUE(back.value().trained_only_on_constant_rates);
}

// A sensor with lag: each axis a first-order low-pass (time constant 2 samples) of what it
// senses (the truth's inverse of rates about each axis in turn: a chirp, then three constant
// rates), plus white noise of 0.01 deg/s.
// The lead filter undoes most of the lag; without it the stage keeps it all.
TEST(GyroTraining, TheLeadFilterUndoesTheSensorsLag) {
  const LinearStage t = truth();
  testing::Gaussian g(11);
  Columns c;
  const int n = 27'000;
  const double alpha = std::exp(-1.0 / 2.0);
  Row state{};
  for (int k = 0; k < n; ++k) {
    const double time_s = k / 2000.0;
    const int axis = k / 9000;  // 4.5 s about each axis
    const double local_s = time_s - axis * 4.5;
    Row w{0.0, 0.0, 0.0};
    // First a chirp 0.5 -> 30 Hz of 40 deg/s over 3 s, tapered in and out over 0.1 s; then
    // -40, 0 and +40 deg/s for 0.5 s each (the stage's steady rows), each reached from the
    // previous level through 50 ms of raised cosine (as a table accelerates), back to rest at
    // the end. A sensor's lag at an instantaneous step is no filter's to undo.
    const auto taper = [](double x) { return x >= 1.0 ? 1.0 : 0.5 - 0.5 * std::cos(M_PI * x); };
    if (local_s < 3.0) {
      w[axis] = 40.0 * std::sin(2.0 * M_PI * (0.5 + 4.9 * local_s) * local_s) *
                taper(local_s / 0.1) * taper((3.0 - local_s) / 0.1);
    } else {
      const double levels[] = {0.0, -40.0, 0.0, 40.0, 0.0};
      const int i = std::min(static_cast<int>((local_s - 3.0) / 0.5), 2);
      const double into_s = local_s - 3.0 - 0.5 * i;
      const double to = levels[i + 1], from = levels[i];
      w[axis] = from + (to - from) * taper(into_s / 0.05);
      if (i == 2 && into_s > 0.45) w[axis] = to + (levels[4] - to) * taper((into_s - 0.45) / 0.05);
    }
    const double temp = 10.0 + 30.0 * k / (n - 1);
    // What the sensor senses, then the sensor's lag.
    const Row sensed = sensed_for(t, w, temp);
    for (int a = 0; a < 3; ++a) {
      state[a] = k == 0 ? sensed[a] : alpha * state[a] + (1.0 - alpha) * sensed[a];
      c.raw[a].push_back(state[a] + 0.01 * g());
      c.ref[a].push_back(w[a]);
    }
    c.temp.push_back(temp);
  }
  const GyroSeries s = c.series();
  GyroTrainOptions with = quick_options(), without = quick_options(), strict = quick_options();
  with.residuals = without.residuals = strict.residuals = false;
  without.lead_taps = 1;
  // The default error bound (never farther than raw at any frequency) leaves the identity; 1.2
  // lets the lead filter work.
  with.lead_contracts.max_error_over_raw = 1.2;
  auto identity = train_gyro_model(std::span(&s, 1), strict);
  ASSERT_TRUE(identity.ok()) << identity.error().message();
  EXPECT_TRUE(identity.value().file.model.lead.is_identity());
  EXPECT_EQ(identity.value().file.model.lead.sensor[0].order, 1);  // the exponential lag's family
  auto lead = train_gyro_model(std::span(&s, 1), with);
  auto none = train_gyro_model(std::span(&s, 1), without);
  ASSERT_TRUE(lead.ok()) << lead.error().message();
  ASSERT_TRUE(none.ok()) << none.error().message();
  ASSERT_TRUE(lead.value().lead.has_value());
  EXPECT_FALSE(none.value().lead.has_value());
  EXPECT_TRUE(none.value().file.model.lead.is_identity());
  EXPECT_EQ(lead.value().file.model.lead.taps, 32);
  for (int a = 0; a < 3; ++a) {
    EXPECT_TRUE(lead.value().lead->kept[a]) << a;
    EXPECT_LE(lead.value().lead->noise_gain[a], 1.0 + 1e-9) << a;
    // The lag of a 40 deg/s chirp to 30 Hz through 1 ms: an MSE of 1.17 (deg/s)^2 without the
    // filter; with it what the contracts leave (+0.5 dB at most, the step's overshoot, the
    // white-noise gain at most 1, the error at most 1.2 times raw's at any frequency).
    std::printf("axis %d: training MSE without the lead filter %.4g, with it %.4g\n", a,
                none.value().training_error[a].mse, lead.value().training_error[a].mse);
    EXPECT_GT(none.value().training_error[a].mse, 1.0) << a;
    EXPECT_LT(lead.value().training_error[a].mse, 0.5 * none.value().training_error[a].mse) << a;
  }
  EXPECT_NE(lead.value().file.training.notes.find("lead filter: 32 taps"), std::string::npos);
  // Each axis turned at one stretch of the temperature ramp: -40 and +40 deg/s at two different
  // temperatures cannot tell K from its temperature slope, so K(T) is left out (a K(T) of the
  // noise would also spoil the lead filter's target).
  EXPECT_NE(lead.value().file.training.notes.find("K(T) left out"), std::string::npos)
      << lead.value().file.training.notes;
  EXPECT_EQ(lead.value().file.model.linear.scale_temp_per_degC, (std::array<double, 3>{0, 0, 0}));
  // A short moving recording (too few rows to validate a lead filter) trains without one.
  GyroSeries shortened = s;
  shortened.end = 500;
  auto small = train_gyro_model(std::span(&shortened, 1), with);
  ASSERT_TRUE(small.ok()) << small.error().message();
  EXPECT_FALSE(small.value().lead.has_value());
}

// The paper's turntable runs: every axis at the same constant rate (0, -1, -20 deg/s), 100
// samples each. The rates cannot separate the axes, so K is diagonal; the file says the model has
// seen constant rates only; with three rates the quadratic term stays.
TEST(GyroTraining, SameRatesOnEveryAxisGiveADiagonalStage) {
  LinearStage t = truth();
  t.bias_degree = 0;
  t.scale_matrix = {{{1.02, 0.0, 0.0}, {0.0, 0.97, 0.0}, {0.0, 0.0, 1.01}}};
  std::vector<Columns> runs;
  testing::Gaussian g(8);
  for (double rate : {0.0, -1.0, -20.0}) {
    Columns c;
    for (int k = 0; k < 100; ++k) {
      const Row raw = sensed_for(t, Row{rate, rate, rate}, 25.0);
      for (int a = 0; a < 3; ++a) {
        c.raw[a].push_back(raw[a] + 0.002 * g());
        c.ref[a].push_back(rate);
      }
      c.temp.push_back(25.0);
    }
    runs.push_back(std::move(c));
  }
  std::vector<GyroSeries> series;
  for (const Columns& c : runs) series.push_back(c.series());
  auto r = train_gyro_model(series, quick_options());
  ASSERT_TRUE(r.ok()) << r.error().message();
  const GyroModelFile& f = r.value().file;
  EXPECT_TRUE(f.trained_only_on_constant_rates);
  EXPECT_NE(f.training.notes.find("diagonal"), std::string::npos) << f.training.notes;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i != j) {
        EXPECT_EQ(f.model.linear.scale_matrix[i][j], 0.0);
      }
    }
    // At the training rates the stage maps raw onto the turntable rate (noise 0.002 deg/s).
    const Row raw{runs[2].raw[0][0], runs[2].raw[1][0], runs[2].raw[2][0]};
    EXPECT_NEAR(f.model.linear.evaluate(raw, 25.0)[i], -20.0, 0.01) << i;
  }
  EXPECT_EQ(r.value().file.model.envelope.rate_range_dps[0].hi,
            *std::max_element(runs[0].raw[0].begin(), runs[0].raw[0].end()));
}

// A sensor that lags (its raw rates are the reference 4 samples late): the rate steps' edges
// are not steady and stay out of the linear stage's fit, which recovers the static stage exactly
// (fitted through the edges it would absorb part of the lag).
TEST(GyroTraining, TheLinearStageIsFittedOnSteadyRows) {
  const std::array<std::array<double, 3>, 3> sensing = {
      {{1.01, 0.008, 0.0}, {-0.006, 0.99, 0.004}, {0.002, 0.0, 1.02}}};
  const Row bias{0.3, -0.2, 0.1};
  testing::Gaussian g(21);
  Columns c;
  std::vector<Row> ref;
  for (int step = 0; step < 60; ++step) {
    Row level{};
    level[step % 3] = g.uniform(-100, 100);  // about one axis at a time
    level[(step + 1) % 3] = g.uniform(-20, 20);
    for (int k = 0; k < 200; ++k) ref.push_back(level);
  }
  constexpr std::size_t kLag = 4;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const Row& w = ref[k >= kLag ? k - kLag : 0];
    for (int a = 0; a < 3; ++a) {
      double raw = bias[a] + 0.001 * g();
      for (int j = 0; j < 3; ++j) raw += sensing[a][j] * w[j];
      c.raw[a].push_back(raw);
      c.ref[a].push_back(ref[k][a]);
    }
    c.temp.push_back(25.0);
  }
  const GyroSeries s = c.series();
  GyroTrainOptions o = quick_options();
  o.residuals = false;
  auto r = train_gyro_model(std::span(&s, 1), o);
  ASSERT_TRUE(r.ok()) << r.error().message();
  const LinearStage& st = r.value().file.model.linear;
  // K is the inverse of the sensing matrix: K A = I.
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double ka = 0.0;
      for (int m = 0; m < 3; ++m) ka += st.scale_matrix[i][m] * sensing[m][j];
      EXPECT_NEAR(ka, i == j ? 1.0 : 0.0, 2e-5) << i << j;
    }
    EXPECT_NEAR(st.bias_at(i, 25.0), bias[i], 1e-3) << i;
  }
}

TEST(GyroTraining, TheTrainedModelFileRoundTrips) {
  const Columns c = recording(8000, 50.0, 0.002, 5, coupling_extra);
  const GyroSeries s = c.series();
  auto r = train_gyro_model(std::span(&s, 1), quick_options());
  ASSERT_TRUE(r.ok()) << r.error().message();
  const std::string json = to_json(r.value().file);
  auto back = parse_gyro_model_file(json);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(to_json(back.value()), json);
  EXPECT_EQ(back.value().axis_names, (std::vector<std::string>{"x", "y", "z"}));
  GyroCompensator a(std::make_shared<const GyroModel>(r.value().file.model));
  GyroCompensator b(std::make_shared<const GyroModel>(back.value().model));
  for (std::size_t k = 0; k < 500; ++k) {
    const Row raw{c.raw[0][k], c.raw[1][k], c.raw[2][k]};
    EXPECT_EQ(a.correct(raw, c.temp[k]).rate_dps, b.correct(raw, c.temp[k]).rate_dps);
  }
}

TEST(GyroTraining, ErrorsNameTheSeriesAndTheStage) {
  const Columns c = recording(200, 50.0, 0.002, 5, no_extra);
  GyroSeries s = c.series();
  s.temp_degC = s.temp_degC.first(100);
  auto r = train_gyro_model(std::span(&s, 1), quick_options());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "series 0");
  // Only x turns: the stage's y and z columns are not determined.
  Columns flat = c;
  for (int a = 1; a < 3; ++a) std::fill(flat.raw[a].begin(), flat.raw[a].end(), 0.0);
  s = flat.series();
  r = train_gyro_model(std::span(&s, 1), quick_options());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "linear stage: samples");
  GyroTrainOptions bad = quick_options();
  bad.rate_taps = 17;
  EXPECT_EQ(train_gyro_model(std::span(&s, 1), bad).error().where, "rate_taps");
}

}  // namespace
}  // namespace gyrogate::model::training
