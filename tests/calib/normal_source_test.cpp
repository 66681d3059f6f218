#include "calib/sim/normal_source.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>

namespace gyrogate::calib {
namespace {

TEST(NormalSource, SameSeedSameSequence) {
  NormalSource a(5), b(5), c(6);
  int differing = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.normal();
    ASSERT_EQ(x, b.normal());
    if (x != c.normal()) ++differing;
  }
  EXPECT_EQ(differing, 1000);
}

TEST(NormalSource, UniformIsMt19937_64ShiftedTo53Bits) {
  NormalSource source(42);
  std::mt19937_64 engine(42);
  for (int i = 0; i < 100; ++i) {
    const double u = source.uniform();
    EXPECT_EQ(u, static_cast<double>(engine() >> 11) / 9007199254740992.0);
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

TEST(NormalSource, StandardNormalMoments) {
  NormalSource source(2024);
  constexpr int n = 400000;
  double sum = 0.0, squares = 0.0, fourth = 0.0;
  int beyond_2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = source.normal();
    sum += x;
    squares += x * x;
    fourth += x * x * x * x;
    if (std::abs(x) > 2.0) ++beyond_2;
  }
  EXPECT_NEAR(sum / n, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(squares / n, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(fourth / n, 3.0, 0.05);                             // Gaussian kurtosis
  EXPECT_NEAR(static_cast<double>(beyond_2) / n, 0.0455, 0.002);  // P(|x| > 2)
}

TEST(DeriveSeed, DistinctStreamsAndSeedsGiveDistinctSubSeeds) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    for (std::uint64_t stream = 0; stream < 50; ++stream) seen.insert(derive_seed(seed, stream));
  }
  EXPECT_EQ(seen.size(), 2500u);
  EXPECT_EQ(derive_seed(1, 2), derive_seed(1, 2));
}

}  // namespace
}  // namespace gyrogate::calib
