// cross_arch_data: makes the inputs of tests/model/cross_arch_test.cpp on x86-64 (the release
// build, target cross_arch_data, not built by default):
//
//   build/release/tests/cross_arch_data tests/model/data/cross_arch
//
// writes there a three-axis recording of a simulated gyro (recording.csv: 2 s at 2 kHz the
// models never saw), a schema-2 model trained by train_gyro_model ("ours v2": lead filter,
// linear stage, residual ELMs, envelope; model-xyz-v2.json) and three schema-1 per-axis ELMs
// (model-xyz-v1.json), both on a training run of another seed. Then
//
//   GYROGATE_WRITE_CROSS_ARCH_OUTPUTS=1 build/release/tests/model_tests --gtest_filter='CrossArch*'
//
// stores x86-64's outputs. The gyro: per axis a scale factor, cross-axis coupling, a bias that
// drifts with the temperature, a quadratic and a saturating (tanh) error, a first-order lag of
// 1 ms and white noise (a fixed mt19937_64 sequence); the reference turns every axis through
// plateaus (the first 60 %) and then sines of its own. Deterministic: the same files on every run.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "model/model_file.hpp"
#include "model/training/dataset.hpp"
#include "model/training/elm_training.hpp"
#include "model/training/gyro_training.hpp"

namespace {

using namespace gyrogate;

struct Run {
  std::vector<double> time_s, temp_degC;
  std::array<std::vector<double>, 3> raw_dps, ref_dps;
};

Run simulate(std::uint64_t seed, std::size_t samples, double phase) {
  constexpr double kRateHz = 2000.0;
  constexpr double kPi = 3.14159265358979323846;
  std::mt19937_64 engine(seed);
  const auto gaussian = [&engine] {
    const double u1 = (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = static_cast<double>(engine() >> 11) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  };
  const std::array<std::array<double, 3>, 3> k = {
      {{1.012, 0.004, -0.003}, {0.002, 0.991, 0.005}, {-0.004, 0.003, 1.006}}};
  const std::array<double, 3> bias0 = {0.21, -0.14, 0.09}, bias_per_degC = {0.011, -0.007, 0.015};
  const std::array<double, 3> quadratic = {1.5e-4, -0.9e-4, 0.6e-4}, wobble = {0.08, 0.05, 0.11};
  const double lag = std::exp(-1.0 / (kRateHz * 0.001));
  Run run;
  std::array<double, 3> lagged{};
  for (std::size_t i = 0; i < samples; ++i) {
    const double t = static_cast<double>(i) / kRateHz;
    const double temp = 20.0 + 8.0 * static_cast<double>(i) / static_cast<double>(samples) +
                        0.5 * std::sin(0.7 * t + phase);
    // The first 60 %: plateaus of 0.25 s (the rows the linear stage is fitted on), each axis
    // its own sequence; then sines of different frequencies per axis.
    std::array<double, 3> ref{};
    const bool steady = i < samples * 6 / 10;
    const auto segment = static_cast<int>(t * 4.0);
    for (int a = 0; a < 3; ++a) {
      ref[a] = steady ? 10.0 * ((segment * (3 + 2 * a) + 5 * a) % 9) - 40.0
                      : 35.0 * std::sin(2.0 * kPi * (1.3 + 0.4 * a) * t + phase + a);
    }
    run.time_s.push_back(t);
    run.temp_degC.push_back(temp);
    for (int a = 0; a < 3; ++a) {
      double sensed = bias0[a] + bias_per_degC[a] * (temp - 25.0) + quadratic[a] * ref[a] * ref[a] +
                      wobble[a] * std::tanh(ref[a] / 20.0);
      for (int b = 0; b < 3; ++b) sensed += k[a][b] * ref[b];
      lagged[a] = i == 0 ? sensed : lag * lagged[a] + (1.0 - lag) * sensed;
      run.raw_dps[a].push_back(lagged[a] + 0.02 * gaussian());
      run.ref_dps[a].push_back(ref[a]);
    }
  }
  return run;
}

bool write_recording(const std::string& path, const Run& run) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "time_s,raw_x_dps,raw_y_dps,raw_z_dps,temp_degc,ref_x_dps,ref_y_dps,ref_z_dps\n");
  for (std::size_t i = 0; i < run.time_s.size(); ++i) {
    std::fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", run.time_s[i],
                 run.raw_dps[0][i], run.raw_dps[1][i], run.raw_dps[2][i], run.temp_degC[i],
                 run.ref_dps[0][i], run.ref_dps[1][i], run.ref_dps[2][i]);
  }
  return std::fclose(f) == 0;
}

bool write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  return out.good();
}

int fail(const std::string& message) {
  std::fprintf(stderr, "cross_arch_data: %s\n", message.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return fail("usage: cross_arch_data OUT_DIR");
  const std::string dir = argv[1];
  const Run training = simulate(11, 40'000, 0.0);  // 20 s
  const Run test = simulate(23, 4'000, 1.7);       // 2 s, another seed and phase

  model::training::GyroSeries series;
  for (int a = 0; a < 3; ++a) {
    series.raw_dps[a] = training.raw_dps[a];
    series.reference_dps[a] = training.ref_dps[a];
  }
  series.temp_degC = training.temp_degC;
  model::training::GyroTrainOptions options;
  options.axes = 3;
  auto v2 = model::training::train_gyro_model(
      std::span<const model::training::GyroSeries>(&series, 1), options);
  if (!v2.ok()) return fail("train_gyro_model: " + v2.error().message());

  model::AxisModelFile v1;
  const char* const names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    model::InputLayout layout;
    layout.delay_taps = 2;
    layout.temperature = true;
    const model::training::AxisSeries axis{training.raw_dps[a], training.temp_degC,
                                           training.ref_dps[a]};
    auto data = model::training::make_dataset(
        std::span<const model::training::AxisSeries>(&axis, 1), layout);
    if (!data.ok()) return fail("make_dataset: " + data.error().message());
    model::training::ElmSpec spec;
    spec.hidden_neurons = 20;
    spec.seed = 3 + static_cast<std::uint64_t>(a);
    spec.activation = model::Activation::improved(1.5, 0.05, 1.0);
    spec.residual = true;
    auto elm = model::training::train_elm(data.value(), layout, spec);
    if (!elm.ok()) return fail("train_elm: " + elm.error().message());
    model::AxisModel m;
    m.axis = names[a];
    m.elm = std::move(elm).value();
    m.training.method = "cross-arch-elm";
    v1.axes.push_back(std::move(m));
  }

  if (!write_recording(dir + "/recording.csv", test)) return fail("cannot write recording.csv");
  if (!write_text(dir + "/model-xyz-v2.json", model::to_json(v2.value().file)) ||
      !write_text(dir + "/model-xyz-v1.json", model::to_json(v1))) {
    return fail("cannot write the model files in " + dir);
  }
  std::printf("wrote %s/{recording.csv,model-xyz-v2.json,model-xyz-v1.json}\n", dir.c_str());
  return 0;
}
