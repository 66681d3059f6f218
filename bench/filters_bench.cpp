// Cost of the two filtering baselines on the paper's sizes: wavelet denoising of a 20 000-sample
// recording (db4, level 5, universal soft threshold) and the scalar Kalman filter over 1e6
// samples.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "calib/baselines/kalman_filter.hpp"
#include "calib/baselines/wavelet_denoise.hpp"

namespace {

std::vector<double> noisy(std::size_t n, double value, double sigma) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<double> x(n);
  for (double& v : x) v = value + noise(rng);
  return x;
}

void BM_WaveletDenoise(benchmark::State& state) {
  const std::vector<double> x = noisy(static_cast<std::size_t>(state.range(0)), -1.0, 0.05);
  for (auto _ : state) {
    auto out = gyrogate::calib::wavelet_denoise(x);
    if (!out.ok()) state.SkipWithError(out.error().message().c_str());
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_WaveletDenoise)->Arg(2201)->Arg(20000)->Unit(benchmark::kMicrosecond);

void BM_KalmanSeries(benchmark::State& state) {
  const std::vector<double> x = noisy(static_cast<std::size_t>(state.range(0)), -20.0, 0.05);
  const auto noise = gyrogate::calib::make_kalman_noise(2.5e-9, 2.5e-3).value();
  for (auto _ : state) {
    auto out = gyrogate::calib::kalman_filter_series(x, noise);
    if (!out.ok()) state.SkipWithError(out.error().message().c_str());
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_KalmanSeries)->Arg(1'000'000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
