// Model micro-benchmarks: per-sample inference and paper-preset training.
//   build/release/bench/model_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "model/compensator.hpp"
#include "model/elm.hpp"
#include "model/training/dataset.hpp"
#include "model/training/elm_training.hpp"
#include "model/training/trainer.hpp"

namespace gm = gyrogate::model;

namespace {

// The paper's training set shape: constant-rate recordings (0, -1, -20 deg/s) of a gyro with
// bias, scale error and white noise; `per_rate` samples of each.
gm::Dataset paper_like(int per_rate, int delay_taps, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> noise(0.0, 0.003);
  std::vector<gm::AxisSeries> series;
  static std::vector<std::vector<double>> storage;
  storage.clear();
  for (double rate : {0.0, -1.0, -20.0}) {
    std::vector<double> raw(per_rate), ref(per_rate, rate);
    for (double& r : raw) r = 0.985 * rate + 0.004 + noise(g);
    storage.push_back(std::move(raw));
    storage.push_back(std::move(ref));
  }
  for (std::size_t i = 0; i < storage.size(); i += 2) {
    series.push_back({storage[i], {}, storage[i + 1]});
  }
  gm::InputLayout layout;
  layout.delay_taps = delay_taps;
  return gm::make_dataset(series, layout).value();
}

void BM_Inference(benchmark::State& state) {
  const int hidden = static_cast<int>(state.range(0));
  const int taps = static_cast<int>(state.range(1));
  const gm::Dataset d = paper_like(200, taps, 1);
  gm::ElmSpec spec;
  spec.hidden_neurons = hidden;
  spec.activation = gm::Activation::improved(2.0, 0.5, 1.0);
  spec.ridge = 1e-8;
  gm::InputLayout layout;
  layout.delay_taps = taps;
  gm::Compensator c(std::make_shared<const gm::ElmModel>(gm::train_elm(d, layout, spec).value()));
  double raw = -20.0;
  for (auto _ : state) {
    raw += 1e-6;
    benchmark::DoNotOptimize(c.correct(raw));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Inference)->Args({20, 1})->Args({64, 16})->ArgNames({"L", "k"});

void BM_TrainPaperPreset(benchmark::State& state) {
  const gm::Dataset d = paper_like(static_cast<int>(state.range(0)) / 3, 1, 2);
  gm::TrainOptions o;  // the paper preset: swarm 20, 100 iterations, training-set MSE
  for (auto _ : state) {
    auto r = gm::train_axis(d, o);
    if (!r) state.SkipWithError(r.error().message().c_str());
    benchmark::DoNotOptimize(r);
  }
  state.counters["samples"] = static_cast<double>(d.size());
}
BENCHMARK(BM_TrainPaperPreset)->Arg(300)->Arg(30000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
