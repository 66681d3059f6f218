#include "model/gyro_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "model/gyro_compensator.hpp"
#include "model/training/elm_training.hpp"
#include "tests/model/test_data.hpp"
#include "tests/support/allocation_counter.hpp"

namespace gyrogate::model {
namespace {

using Row = std::array<double, 3>;

LinearStage stage() {
  LinearStage s = LinearStage::identity(3);
  s.bias_degree = 1;
  s.bias_dps[0] = {0.5, 0.01, 0.0, 0.0};
  s.scale_matrix = {{{1.02, 0.015, 0.0}, {-0.01, 0.97, 0.02}, {0.0, 0.0, 1.01}}};
  s.quadratic_per_dps = {1e-4, 0.0, 0.0};
  return s;
}

// The part the linear stage cannot represent, of axis x: a coupling with y's rate that
// saturates, and a dependence on x's previous sample.
double unmodelled(double x_now, double x_prev, double y_now) {
  return 0.05 * std::tanh(y_now / 20.0) + 0.01 * (x_now - x_prev);
}

// Residual ELM of axis x on x (2 taps), y (1 tap) and temperature, trained on the unmodelled
// part over rates in [-50, 50] deg/s.
ResidualElm residual_x() {
  ResidualElm r;
  r.inputs.rate_taps = {2, 1, 0};
  r.inputs.temperature = true;
  testing::Gaussian g(5);
  training::Dataset d;
  const int n = 3000;
  d.inputs.resize(n, r.inputs.dimension());
  d.targets.resize(n);
  for (int i = 0; i < n; ++i) {
    const double x = g.uniform(-50, 50), xp = x + g.uniform(-2, 2), y = g.uniform(-50, 50);
    d.inputs.row(i) << x, xp, y, g.uniform(10, 40);
    d.targets(i) = unmodelled(x, xp, y);
  }
  training::ElmSpec spec;
  spec.hidden_neurons = 20;
  spec.activation = Activation::improved(1.0, 0.0, 1.0);
  spec.ridge = 1e-10;
  r.elm = training::train_elm(d, r.inputs.flat_layout(), spec).value();
  return r;
}

GyroModel model() {
  GyroModel m;
  m.linear = stage();
  m.residual[0] = residual_x();
  m.envelope.axes = 3;
  m.envelope.has_temperature = true;
  const double lo[3] = {-50, -50, -50}, hi[3] = {50, 50, 50};
  m.envelope.start(lo, 10.0);
  m.envelope.extend(hi, 40.0);
  return m;
}

TEST(GyroModel, InsideTheEnvelopeAddsTheResidualToTheLinearStage) {
  const GyroModel m = model();
  ASSERT_TRUE(m.validate().ok()) << m.validate().error().message();
  EXPECT_EQ(m.history_rows(), 2);
  const std::vector<Row> history = {{20.0, 30.0, -5.0}, {19.0, 29.0, -5.5}};
  const GyroOutput out = m.evaluate(history, 25.0);
  EXPECT_TRUE(out.in_envelope);
  const auto lin = m.linear.evaluate(history[0], 25.0);
  const double inputs[4] = {20.0, 19.0, 30.0, 25.0};
  EXPECT_EQ(out.rate_dps[0], lin[0] + m.residual[0]->elm.predict_one(inputs));
  EXPECT_EQ(out.rate_dps[1], lin[1]);  // no residual on y and z
  EXPECT_EQ(out.rate_dps[2], lin[2]);
  // The network learned the unmodelled part (0.0553 deg/s here) to within 20 % (it is at 8 %
  // with this L = 20 network and seed).
  const double truth = unmodelled(20.0, 19.0, 30.0);
  EXPECT_NEAR(out.rate_dps[0] - lin[0], truth, 0.2 * truth);
}

TEST(GyroModel, OutsideTheEnvelopeFallsBackToTheLinearStageAndSaysSo) {
  const GyroModel m = model();
  // x at 80 deg/s (seen: +-50, margin 5 deg/s), and a temperature of 60 degC (seen 10..40).
  for (const auto& [row, temp] :
       {std::pair{Row{80.0, 0.0, 0.0}, 25.0}, std::pair{Row{10.0, 0.0, 0.0}, 60.0}}) {
    const std::vector<Row> history = {row, row};
    const GyroOutput out = m.evaluate(history, temp);
    EXPECT_FALSE(out.in_envelope);
    EXPECT_EQ(out.rate_dps, m.linear.evaluate(row, temp));
  }
}

// history: the delay line GyroCompensator keeps, newest first; the first sample fills it.
void push_newest(std::vector<Row>& history, const Row& now, bool first) {
  if (first) {
    std::fill(history.begin(), history.end(), now);
  } else {
    std::rotate(history.rbegin(), history.rbegin() + 1, history.rend());
    history[0] = now;
  }
}

// The compensator runs the residuals packed (model/residual_kernel.hpp): equal to evaluate() to
// rounding, so compared with a bound of 1e-12 deg/s (rates of tens of deg/s, residual 0.05).
void expect_same_rates(const GyroOutput& packed, const GyroOutput& reference) {
  EXPECT_EQ(packed.in_envelope, reference.in_envelope);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(packed.rate_dps[i], reference.rate_dps[i], 1e-12);
}

TEST(GyroCompensator, FeedsTheDelayLineNewestFirst) {
  auto m = std::make_shared<const GyroModel>(model());
  GyroCompensator c(m);
  const Row a{10.0, 1.0, 0.0}, b{12.0, 2.0, 0.0};
  // First sample: the delay line repeats it.
  const std::vector<Row> first = {a, a};
  expect_same_rates(c.correct(a, 25.0), m->evaluate(first, 25.0));
  const std::vector<Row> second = {b, a};
  expect_same_rates(c.correct(b, 25.0), m->evaluate(second, 25.0));
  c.reset();
  const std::vector<Row> again = {b, b};
  expect_same_rates(c.correct(b, 25.0), m->evaluate(again, 25.0));
}

// Residuals on every axis, with different inputs (taps, temperature or not) and activations: the
// packed pass gives evaluate()'s output on a random stream, inside and outside the envelope.
TEST(GyroCompensator, PackedResidualsMatchEvaluate) {
  GyroModel m = model();
  ResidualElm y = residual_x();
  y.elm.activation = Activation::improved(3.0, 0.4, -2.0);
  m.residual[1] = y;
  ResidualElm z;
  z.inputs.rate_taps = {0, 3, 1};
  z.inputs.temperature = false;
  testing::Gaussian g(12);
  training::Dataset d;
  d.inputs.resize(500, 4);
  d.targets.resize(500);
  for (int i = 0; i < 500; ++i) {
    d.inputs.row(i) << g.uniform(-50, 50), g.uniform(-50, 50), g.uniform(-50, 50),
        g.uniform(-50, 50);
    d.targets(i) = 0.1 * std::sin(d.inputs(i, 0) / 10.0) + 0.02 * d.inputs(i, 3);
  }
  training::ElmSpec spec;
  spec.hidden_neurons = 13;
  spec.activation = Activation::improved(0.7, 1.5, 4.0);
  z.elm = training::train_elm(d, z.inputs.flat_layout(), spec).value();
  m.residual[2] = z;
  ASSERT_TRUE(m.validate().ok()) << m.validate().error().message();
  auto shared = std::make_shared<const GyroModel>(m);
  GyroCompensator c(shared);
  std::vector<Row> history(static_cast<std::size_t>(m.history_rows()));
  int inside = 0;
  for (int n = 0; n < 400; ++n) {
    const Row now{g.uniform(-60, 60), g.uniform(-55, 55), g.uniform(-50, 50)};
    push_newest(history, now, n == 0);
    const GyroOutput reference = m.evaluate(history, 25.0);
    inside += reference.in_envelope ? 1 : 0;
    expect_same_rates(c.correct(now, 25.0), reference);
  }
  EXPECT_GT(inside, 100);
  EXPECT_LT(inside, 400);
}

// A lead filter longer than the residuals' taps: the compensator's doubled ring gives evaluate()'s
// history on every sample, over many turns of the ring.
TEST(GyroCompensator, TheLeadFilterSeesTheSameHistoryAsEvaluate) {
  GyroModel m = model();
  m.lead = LeadFilter::identity(3);
  m.lead.taps = 20;
  testing::Gaussian g(21);
  for (int a = 0; a < 3; ++a) {
    double sum = 0.0;
    for (int k = 1; k < 20; ++k) {
      m.lead.coefficients[a][k] = g.uniform(-0.2, 0.2);
      sum += m.lead.coefficients[a][k];
    }
    m.lead.coefficients[a][0] = 1.0 - sum;
  }
  ASSERT_TRUE(m.validate().ok()) << m.validate().error().message();
  EXPECT_EQ(m.history_rows(), 20);
  GyroCompensator c(std::make_shared<const GyroModel>(m));
  std::vector<Row> history(20);
  for (int n = 0; n < 500; ++n) {
    const Row now{g.uniform(-40, 40), g.uniform(-40, 40), g.uniform(-40, 40)};
    push_newest(history, now, n == 0);
    const GyroOutput reference = m.evaluate(history, 25.0);
    // Once the history moves, the lead's output differs from the raw rates: not vacuous.
    if (n > 0) {
      EXPECT_NE(reference.rate_dps[1], m.linear.evaluate(now, 25.0)[1]);
    }
    expect_same_rates(c.correct(now, 25.0), reference);
  }
}

// K(T) (the linear stage's scale temperature slope) with a lead filter and residuals, the
// temperature changing every sample: the compensator gives evaluate()'s bits, and evaluate()
// is the lead filter, then LinearStage::evaluate, then the residual.
TEST(GyroCompensator, TheScaleTemperatureSlopeIsAppliedAsTheLinearStageDoes) {
  GyroModel m = model();
  m.linear.scale_temp_per_degC = {-1e-4, 6e-5, -8e-5};
  m.lead = LeadFilter::identity(3);
  m.lead.taps = 4;
  for (auto& c : m.lead.coefficients) {
    c[0] = 1.6;
    c[1] = -0.3;
    c[2] = -0.2;
    c[3] = -0.1;
  }
  ASSERT_TRUE(m.validate().ok()) << m.validate().error().message();
  GyroModel without = m;
  without.linear.scale_temp_per_degC = {0.0, 0.0, 0.0};
  GyroCompensator c(std::make_shared<const GyroModel>(m));
  testing::Gaussian g(31);
  std::vector<Row> history(static_cast<std::size_t>(m.history_rows()));
  int differ = 0;
  for (int n = 0; n < 300; ++n) {
    const Row now{g.uniform(-45, 45), g.uniform(-45, 45), g.uniform(-45, 45)};
    const double temp = g.uniform(12.0, 38.0);
    push_newest(history, now, n == 0);
    const GyroOutput reference = m.evaluate(history, temp);
    expect_same_rates(c.correct(now, temp), reference);
    const auto linear = m.linear.evaluate(m.lead.apply(history), temp);
    EXPECT_EQ(reference.rate_dps[2], linear[2]);  // z has no residual
    differ += reference.rate_dps[1] != without.evaluate(history, temp).rate_dps[1] ? 1 : 0;
  }
  EXPECT_GT(differ, 250);  // not vacuous: the slope changes the output
}

TEST(GyroCompensator, WithoutAModelPassesTheRawRates) {
  GyroCompensator c;
  const GyroOutput out = c.correct(Row{1.5, -2.5, 3.5}, 25.0);
  EXPECT_EQ(out.rate_dps, (Row{1.5, -2.5, 3.5}));
  EXPECT_FALSE(out.in_envelope);
}

TEST(GyroModel, ValidationNamesTheField) {
  GyroModel m = model();
  m.residual[0]->inputs.rate_taps = {2, 2, 0};  // the ELM has 3 rate inputs
  EXPECT_EQ(m.validate().error().where, "residual[0].elm.input");
  m = model();
  m.envelope.axes = 2;
  EXPECT_EQ(m.validate().error().where, "envelope.axes");
  m = model();
  m.linear.scale_matrix[0][1] = std::nan("");
  EXPECT_EQ(m.validate().error().where, "linear.scale_matrix[0][1]");
  m = model();
  m.lead = LeadFilter::identity(2);
  m.lead.taps = 2;
  m.lead.coefficients[0] = {2.0, -1.0};
  m.lead.coefficients[1] = {1.0, 0.0};
  EXPECT_EQ(m.validate().error().where, "lead.axes");
  m.lead.axes = 3;
  m.lead.coefficients[2] = {0.5, 0.0};
  EXPECT_EQ(m.validate().error().where, "lead.coefficients[2]");
  m = model();
  m.residual[0]->inputs.rate_taps = {2, 1, 17};
  EXPECT_EQ(m.validate().error().where, "residual[0].inputs.rate_taps[2]");
}

#if defined(GYROGATE_COUNTS_ALLOCATIONS)
TEST(GyroCompensator, AllocatesNothingPerSample) {
  GyroModel m = model();
  m.lead = LeadFilter::identity(3);  // the longest lead filter: the whole delay line in use
  m.lead.taps = LeadFilter::kMaxTaps;
  for (auto& c : m.lead.coefficients) {
    c.fill(0.0);
    c[0] = 2.0;
    c[LeadFilter::kMaxTaps - 1] = -1.0;
  }
  ASSERT_TRUE(m.validate().ok()) << m.validate().error().message();
  GyroCompensator c(std::make_shared<const GyroModel>(m));
  testing::Gaussian g(9);
  std::vector<Row> raw(300);
  for (Row& r : raw) r = {g.uniform(-60, 60), g.uniform(-60, 60), g.uniform(-60, 60)};
  double sink = 0.0;
  int outside = 0;
  const long before = gyrogate::testing::allocation_count();
  for (int i = 0; i < 10000; ++i) {
    const GyroOutput out = c.correct(raw[static_cast<std::size_t>(i % 300)], 25.0);
    sink += out.rate_dps[0];
    outside += out.in_envelope ? 0 : 1;
  }
  EXPECT_EQ(gyrogate::testing::allocation_count() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_GT(outside, 0);  // both paths ran
  EXPECT_LT(outside, 10000);
  void* volatile p = std::malloc(64);  // the counter works
  EXPECT_EQ(gyrogate::testing::allocation_count() - before, 1);
  std::free(p);
}
#endif

}  // namespace
}  // namespace gyrogate::model
