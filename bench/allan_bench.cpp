// Overlapping Allan deviation of 10 million samples (83 minutes at 2 kHz), octave cluster times.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "calib/allan/allan_variance.hpp"

namespace {

constexpr std::size_t kSamples = 10'000'000;
constexpr double kSampleRateHz = 2000.0;

// White noise plus a bias, generated once (the Box-Muller pairs from a fixed seed).
const std::vector<double>& Series() {
  static const std::vector<double> series = [] {
    std::vector<double> x(kSamples);
    std::mt19937_64 engine(20240917);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    for (std::size_t i = 0; i + 1 < kSamples; i += 2) {
      const double r = std::sqrt(-2.0 * std::log1p(-uniform(engine)));
      const double phi = 2.0 * std::numbers::pi * uniform(engine);
      x[i] = 0.3 + 0.01 * r * std::cos(phi);
      x[i + 1] = 0.3 + 0.01 * r * std::sin(phi);
    }
    return x;
  }();
  return series;
}

// The fastest repetition: on a shared machine the others measure the neighbours too.
double Fastest(const std::vector<double>& times) {
  return *std::min_element(times.begin(), times.end());
}

void BM_AllanOctave10M(benchmark::State& state) {
  const std::vector<double>& x = Series();
  gyrogate::calib::AllanOptions options;
  options.spacing = gyrogate::calib::ClusterSpacing::kOctave;
  options.threads = static_cast<unsigned>(state.range(0));
  std::size_t points = 0;
  for (auto _ : state) {
    auto curve = gyrogate::calib::compute_allan_deviation(x, kSampleRateHz, options);
    if (!curve.ok()) {
      state.SkipWithError(curve.error().message().c_str());
      return;
    }
    points = curve.value().points.size();
    benchmark::DoNotOptimize(curve.value().points.data());
  }
  state.counters["cluster_times"] = static_cast<double>(points);
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(kSamples), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_AllanOctave10M)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("min", Fastest);

void BM_AllanLog10M(benchmark::State& state) {
  const std::vector<double>& x = Series();
  gyrogate::calib::AllanOptions options;
  options.spacing = gyrogate::calib::ClusterSpacing::kLogarithmic;
  options.points_per_decade = 10;
  options.threads = static_cast<unsigned>(state.range(0));
  for (auto _ : state) {
    auto curve = gyrogate::calib::compute_allan_deviation(x, kSampleRateHz, options);
    if (!curve.ok()) {
      state.SkipWithError(curve.error().message().c_str());
      return;
    }
    benchmark::DoNotOptimize(curve.value().points.data());
  }
}
BENCHMARK(BM_AllanLog10M)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("min", Fastest);

}  // namespace

BENCHMARK_MAIN();
