// Model micro-benchmarks: per-sample inference (one axis, and a three-axis gyro model) and
// paper-preset training.
//   build/release/bench/model_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "model/axis_compensator.hpp"
#include "model/elm.hpp"
#include "model/gyro_compensator.hpp"
#include "model/gyro_model.hpp"
#include "model/training/dataset.hpp"
#include "model/training/elm_training.hpp"
#include "model/training/trainer.hpp"

namespace gm = gyrogate::model;

namespace {

// The paper's training set shape: constant-rate recordings (0, -1, -20 deg/s) of a gyro with
// bias, scale error and white noise; `per_rate` samples of each.
gm::training::Dataset paper_like(int per_rate, int delay_taps, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> noise(0.0, 0.003);
  std::vector<gm::training::AxisSeries> series;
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
  return gm::training::make_dataset(series, layout).value();
}

void BM_Inference(benchmark::State& state) {
  const int hidden = static_cast<int>(state.range(0));
  const int taps = static_cast<int>(state.range(1));
  const gm::training::Dataset d = paper_like(200, taps, 1);
  gm::training::ElmSpec spec;
  spec.hidden_neurons = hidden;
  spec.activation = gm::Activation::improved(2.0, 0.5, 1.0);
  spec.ridge = 1e-8;
  gm::InputLayout layout;
  layout.delay_taps = taps;
  gm::AxisCompensator c(
      std::make_shared<const gm::ElmModel>(gm::training::train_elm(d, layout, spec).value()));
  double raw = -20.0;
  for (auto _ : state) {
    raw += 1e-6;
    benchmark::DoNotOptimize(c.correct(raw));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Inference)->Args({20, 1})->Args({64, 16})->ArgNames({"L", "k"});

// A three-axis GyroModel as issue 15 sizes it: a linear stage (bias linear in temperature, full
// 3x3 matrix, quadratic) and on every axis a residual ELM of L neurons on the three raw rates and
// the temperature (hidden = 0: no residuals), behind a lead filter of lead_taps taps (1: none;
// `gyrocal train` fits 32 by default); with `acceleration` each network also takes the three
// accelerations and the temperature rate (issue 27's inputs: 8 inputs a network), and the linear
// stage has its acceleration sensitivity H. The samples
// stay inside the envelope, so all three networks run.
std::shared_ptr<const gm::GyroModel> three_axis_model(int hidden, int lead_taps,
                                                      bool acceleration = false) {
  gm::GyroModel m;
  m.lead = gm::LeadFilter::identity(3);
  m.lead.taps = lead_taps;
  for (int a = 0; a < 3 && lead_taps > 1; ++a) {
    auto& c = m.lead.coefficients[static_cast<std::size_t>(a)];
    c[0] = 1.5;  // a lead shape: +0.5 now, -0.5 spread over the other taps
    for (int k = 1; k < lead_taps; ++k) c[static_cast<std::size_t>(k)] = -0.5 / (lead_taps - 1);
  }
  m.linear = gm::LinearStage::identity(3);
  m.linear.bias_degree = 1;
  m.linear.bias_dps[0] = {0.1, 0.002, 0.0, 0.0};
  m.linear.scale_matrix = {{{1.01, 0.01, 0.0}, {-0.01, 0.99, 0.005}, {0.002, 0.0, 1.02}}};
  m.linear.quadratic_per_dps = {1e-4, -1e-4, 5e-5};
  m.linear.scale_temp_per_degC = {-1e-4, 6e-5, 8e-5};  // K(T), as a model fitted over temperature
  if (acceleration) {  // and the acceleration sensitivity H, as the mpu6000's calibration fits
    m.linear.acc_sensitivity_dps_per_g = {
        {{-0.07, 0.058, -0.039}, {-0.027, -0.057, 0.056}, {0.064, -0.013, -0.076}}};
    m.linear.acc_reference_g = {0.0, 0.0, 1.0};
  }
  std::mt19937_64 g(4);
  std::uniform_real_distribution<double> rate(-50.0, 50.0), temp(10.0, 40.0);
  for (int axis = 0; axis < 3 && hidden > 0; ++axis) {
    gm::ResidualElm r;
    r.inputs.rate_taps = {1, 1, 1};
    r.inputs.temperature = true;
    r.inputs.temperature_rate = acceleration;
    r.inputs.acceleration = {acceleration, acceleration, acceleration};
    gm::training::Dataset d;
    d.inputs.resize(2000, r.inputs.dimension());
    d.targets.resize(2000);
    std::uniform_real_distribution<double> acc(-2.0, 2.0);
    for (int i = 0; i < 2000; ++i) {
      if (acceleration) {
        d.inputs.row(i) << rate(g), rate(g), rate(g), acc(g), acc(g), acc(g), acc(g), temp(g);
      } else {
        d.inputs.row(i) << rate(g), rate(g), rate(g), temp(g);
      }
      d.targets(i) = 0.01 * std::tanh(d.inputs(i, (axis + 1) % 3) / 20.0);
    }
    gm::training::ElmSpec spec;
    spec.hidden_neurons = hidden;
    spec.activation = gm::Activation::improved(2.0, 0.5, 1.0);
    spec.ridge = 1e-8;
    r.elm = gm::training::train_elm(d, r.inputs.flat_layout(), spec).value();
    m.residual[static_cast<std::size_t>(axis)] = std::move(r);
  }
  m.envelope.axes = 3;
  m.envelope.has_temperature = true;
  const double lo[3] = {-50, -50, -50}, hi[3] = {50, 50, 50};
  m.envelope.start(lo, gm::SensorContext{10.0, -2.0, {-2.0, -2.0, -2.0}, true});
  m.envelope.extend(hi, gm::SensorContext{40.0, 2.0, {2.0, 2.0, 2.0}, true});
  m.envelope.has_acceleration = acceleration;
  m.envelope.has_temp_rate = acceleration;
  return std::make_shared<const gm::GyroModel>(std::move(m));
}

// ns per three-axis sample (all three axes corrected): issue 15's goal is <= 150 ns at L = 20.
// L = 0: the linear stage and the envelope alone (no residuals); lead: the lead filter's taps.
void BM_GyroModelInference(benchmark::State& state) {
  gm::GyroCompensator c(
      three_axis_model(static_cast<int>(state.range(0)), static_cast<int>(state.range(1))));
  double raw[3] = {-20.0, 5.0, 12.0};
  for (auto _ : state) {
    raw[0] += 1e-6;
    raw[1] -= 1e-6;
    const gm::GyroOutput out = c.correct(raw, 25.0);
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GyroModelInference)
    ->Args({0, 1})
    ->Args({20, 1})
    ->Args({0, 32})
    ->Args({20, 32})
    ->ArgNames({"L", "lead"});

// The same with the accelerations and the temperature rate as inputs of every network (issue 27:
// <= 200 ns at L = 20 with the 32-tap lead filter), the sample's context as the gateway gives it.
void BM_GyroModelInferenceWithAccelerations(benchmark::State& state) {
  gm::GyroCompensator c(three_axis_model(static_cast<int>(state.range(0)),
                                         static_cast<int>(state.range(1)), /*acceleration=*/true));
  double raw[3] = {-20.0, 5.0, 12.0};
  gm::SensorContext context{25.0, 0.0, {0.01, -0.02, 0.98}, true};
  for (auto _ : state) {
    raw[0] += 1e-6;
    raw[1] -= 1e-6;
    context.acc_g[2] += 1e-9;
    const gm::GyroOutput out = c.correct(raw, context);
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GyroModelInferenceWithAccelerations)
    ->Args({20, 1})
    ->Args({20, 32})
    ->ArgNames({"L", "lead"});

void BM_TrainPaperPreset(benchmark::State& state) {
  const gm::training::Dataset d = paper_like(static_cast<int>(state.range(0)) / 3, 1, 2);
  gm::training::TrainOptions o;  // the paper preset: swarm 20, 100 iterations, training-set MSE
  for (auto _ : state) {
    auto r = gm::training::train_axis(d, o);
    if (!r) state.SkipWithError(r.error().message().c_str());
    benchmark::DoNotOptimize(r);
  }
  state.counters["samples"] = static_cast<double>(d.size());
}
BENCHMARK(BM_TrainPaperPreset)->Arg(300)->Arg(30000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
