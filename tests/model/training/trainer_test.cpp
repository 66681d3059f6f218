#include "model/training/trainer.hpp"

#include <gtest/gtest.h>

#include "model/model_file.hpp"
#include "tests/model/test_data.hpp"

namespace gyrogate::model::training {
namespace {

Dataset gyro_like(int n, std::uint64_t seed) {
  testing::Gaussian g(seed);
  Dataset d;
  d.inputs.resize(n, 1);
  d.targets.resize(n);
  for (int i = 0; i < n; ++i) {
    const double rate = (i % 3 == 0) ? 0.0 : (i % 3 == 1 ? -1.0 : -20.0);
    d.inputs(i, 0) = 0.98 * rate + 0.003 + 0.002 * g();
    d.targets(i) = rate;
  }
  return d;
}

std::string train_to_file(const Dataset& d, const TrainOptions& o) {
  auto r = train_axis(d, o);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message());
  return to_json(AxisModelFile{{AxisModel{"x", r.value().model, r.value().summary}}});
}

TEST(Trainer, SameSeedAndDataGiveAByteIdenticalModelFile) {
  const Dataset d = gyro_like(300, 1);
  TrainOptions o;
  o.search.pso.iterations = 20;
  o.refine = RefineOptions{};
  const std::string a = train_to_file(d, o);
  const std::string b = train_to_file(d, o);
  EXPECT_EQ(a, b);
  o.search.pso.seed = 2;
  EXPECT_NE(train_to_file(d, o), a);
}

TEST(Trainer, SummaryDescribesTheTraining) {
  const Dataset d = gyro_like(300, 2);
  TrainOptions o;
  o.search.pso.iterations = 10;
  auto r = train_axis(d, o);
  ASSERT_TRUE(r.ok());
  const TrainingSummary& s = r.value().summary;
  EXPECT_EQ(s.method, "improved-elm");
  EXPECT_EQ(s.samples, 300u);
  EXPECT_EQ(s.convergence_mse_dps2.size(), 11u);
  EXPECT_EQ(s.mse_dps2, r.value().training_error.mse);
  EXPECT_LT(s.mse_dps2, 1e-4);  // bias and scale removed, noise (4e-6) left
  EXPECT_NE(s.notes.find("training-set MSE"), std::string::npos);
  EXPECT_FALSE(r.value().refine.has_value());
}

}  // namespace
}  // namespace gyrogate::model::training
