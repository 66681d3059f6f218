#include "model/axis_compensator.hpp"
#include "model/training/elm_training.hpp"

#include <atomic>
#include <cstdlib>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "model/training/dataset.hpp"
#include "tests/model/test_data.hpp"
#include "tests/support/allocation_counter.hpp"

namespace gyrogate::model {
namespace {

std::vector<double> series(int n, std::uint64_t seed) {
  testing::Gaussian g(seed);
  std::vector<double> v(n);
  for (int i = 0; i < n; ++i) v[i] = 2.0 * std::sin(0.01 * i) + 0.05 * g();
  return v;
}

std::shared_ptr<const ElmModel> model_for(const InputLayout& layout, const std::vector<double>& raw,
                                          const std::vector<double>& temp) {
  std::vector<double> ref(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) ref[i] = 2.0 * std::sin(0.01 * i);
  const training::AxisSeries s{raw, temp, ref};
  const training::Dataset d = training::make_dataset(std::span(&s, 1), layout).value();
  training::ElmSpec spec;
  spec.hidden_neurons = 16;
  spec.ridge = 1e-8;
  return std::make_shared<const ElmModel>(training::train_elm(d, layout, spec).value());
}

TEST(AxisCompensator, BypassReturnsTheInput) {
  AxisCompensator c;
  EXPECT_TRUE(c.is_bypass());
  EXPECT_EQ(c.correct(-20.125), -20.125);
  AxisCompensator null_model{nullptr};
  EXPECT_EQ(null_model.correct(3.5, 40.0), 3.5);
}

TEST(AxisCompensator, StreamEqualsBatchPredictionWithDelayLineAndTemperature) {
  const std::vector<double> raw = series(600, 1);
  std::vector<double> temp(raw.size());
  for (std::size_t i = 0; i < temp.size(); ++i) temp[i] = 25.0 + 0.01 * static_cast<double>(i);
  InputLayout layout;
  layout.delay_taps = 5;
  layout.temperature = true;
  const auto model = model_for(layout, raw, temp);
  const training::AxisSeries s{raw, temp, {}};
  const training::Dataset d = training::make_dataset(std::span(&s, 1), layout, false).value();
  // The compensator sees exactly the dataset's rows: same inputs, same arithmetic.
  const auto row_prediction = [&](const training::Dataset& data, Eigen::Index i) {
    const Eigen::VectorXd row = data.inputs.row(i).transpose();
    return model->predict_one(std::span<const double>(row.data(), row.size()));
  };
  AxisCompensator c(model);
  for (std::size_t i = 0; i < raw.size(); ++i) {
    ASSERT_EQ(c.correct(raw[i], temp[i]), row_prediction(d, static_cast<Eigen::Index>(i))) << i;
  }
  // After reset the delay line restarts from the next sample, like a new recording.
  c.reset();
  const training::AxisSeries tail{std::span(raw).subspan(100), std::span(temp).subspan(100), {}};
  const training::Dataset dt = training::make_dataset(std::span(&tail, 1), layout, false).value();
  EXPECT_EQ(c.correct(raw[100], temp[100]), row_prediction(dt, 0));
  EXPECT_EQ(c.correct(raw[101], temp[101]), row_prediction(dt, 1));
  EXPECT_NE(row_prediction(dt, 1), row_prediction(d, 101));  // the history differs
}

TEST(AxisCompensator, CorrectsTowardsTheReference) {
  const std::vector<double> raw = series(2000, 2);
  const auto model = model_for(InputLayout{}, raw, {});
  AxisCompensator c(model);
  double raw_err = 0, cor_err = 0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const double ref = 2.0 * std::sin(0.01 * static_cast<double>(i));
    cor_err += std::abs(c.correct(raw[i]) - ref);
    raw_err += std::abs(raw[i] - ref);
  }
  // A one-input static map cannot remove white noise: it must not make it worse either.
  EXPECT_LT(cor_err, 1.05 * raw_err);
}

#if defined(GYROGATE_COUNTS_ALLOCATIONS)
TEST(AxisCompensator, HotPathMakesNoHeapAllocation) {
  const std::vector<double> raw = series(300, 3);
  InputLayout layout;
  layout.delay_taps = 16;
  AxisCompensator c(model_for(layout, raw, {}));
  double sink = 0;
  const long before = gyrogate::testing::allocation_count();
  for (int i = 0; i < 10000; ++i) sink += c.correct(raw[static_cast<std::size_t>(i % 300)]);
  EXPECT_EQ(gyrogate::testing::allocation_count() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
  // The counter works: an allocation is seen (through a volatile pointer, so that the compiler
  // cannot drop the malloc/free pair).
  void* volatile p = std::malloc(64);
  EXPECT_EQ(gyrogate::testing::allocation_count() - before, 1);
  std::free(p);
}
#endif

}  // namespace
}  // namespace gyrogate::model
