#include "gateway/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace gyrogate::gateway {
namespace {

TEST(LatencyHistogramTest, SmallValuesAreExact) {
  LatencyHistogram h;
  for (std::uint64_t v = 1; v <= 100; ++v) h.record(v);
  EXPECT_EQ(h.count(), 100U);
  EXPECT_EQ(h.percentile_ns(0.5), 50U);
  EXPECT_EQ(h.percentile_ns(0.99), 99U);
  EXPECT_EQ(h.percentile_ns(1.0), 100U);
  EXPECT_EQ(h.max_ns(), 100U);
}

TEST(LatencyHistogramTest, PercentilesAreWithinOneSixtyFourthAboveTheTrueValue) {
  std::mt19937_64 rng(3);
  std::lognormal_distribution<double> d(9.0, 1.5);  // around 8 us, long tail
  std::vector<std::uint64_t> values;
  LatencyHistogram h;
  for (int i = 0; i < 100000; ++i) {
    const auto v = static_cast<std::uint64_t>(d(rng));
    values.push_back(v);
    h.record(v);
  }
  std::sort(values.begin(), values.end());
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const auto exact = values[static_cast<std::size_t>(std::ceil(q * values.size())) - 1];
    const auto got = h.percentile_ns(q);
    EXPECT_GE(got, exact) << q;
    EXPECT_LE(static_cast<double>(got), exact * (1.0 + 1.0 / 64) + 1) << q;
  }
  EXPECT_EQ(h.percentile_ns(1.0), values.back());
}

TEST(LatencyHistogramTest, MergeAddsCounts) {
  LatencyHistogram a, b;
  a.record(10);
  b.record(1'000'000);
  a.merge(b);
  EXPECT_EQ(a.count(), 2U);
  EXPECT_EQ(a.max_ns(), 1'000'000U);
  EXPECT_EQ(a.percentile_ns(0.5), 10U);
  LatencyHistogram empty;
  EXPECT_EQ(empty.percentile_ns(0.5), 0U);
}

}  // namespace
}  // namespace gyrogate::gateway
