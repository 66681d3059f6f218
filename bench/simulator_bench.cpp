// Throughput of the gyro simulator and of the recording CSV format.
#include <benchmark/benchmark.h>

#include <sstream>

#include "calib/sim/gyro_presets.hpp"
#include "calib/sim/simulator.hpp"
#include "protocol/recording_csv.hpp"

namespace {

using gyrogate::calib::paper_moving_profile;
using gyrogate::calib::simulate;

void BM_SimulateMovingPaperPreset(benchmark::State& state) {
  const auto params = gyrogate::calib::gyro_preset("paper").value();
  const auto profile = paper_moving_profile();
  const auto samples = static_cast<std::size_t>(state.range(0));
  for (auto _ : state) {
    auto recording = simulate(profile, params, 2000.0, samples, 1);
    benchmark::DoNotOptimize(recording);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_SimulateMovingPaperPreset)->Arg(20000);

void BM_PaperScenario(benchmark::State& state) {
  for (auto _ : state) {
    auto scenario = gyrogate::calib::paper_scenario(1);
    benchmark::DoNotOptimize(scenario);
  }
}
BENCHMARK(BM_PaperScenario);

gyrogate::protocol::Recording sample_recording() {
  return simulate(paper_moving_profile(), gyrogate::calib::gyro_preset("paper").value(), 2000.0,
                  20000, 1)
      .value();
}

void BM_WriteRecordingCsv(benchmark::State& state) {
  const auto recording = sample_recording();
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::ostringstream out;
    auto error = gyrogate::protocol::write_recording(out, recording, "bench.csv");
    benchmark::DoNotOptimize(error);
    bytes = out.str().size();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(recording.size()));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_WriteRecordingCsv);

void BM_ReadRecordingCsv(benchmark::State& state) {
  const auto recording = sample_recording();
  std::ostringstream out;
  (void)gyrogate::protocol::write_recording(out, recording, "bench.csv");
  const std::string text = out.str();
  for (auto _ : state) {
    std::istringstream in(text);
    auto result = gyrogate::protocol::read_recording(in, "bench.csv");
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(recording.size()));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_ReadRecordingCsv);

}  // namespace

BENCHMARK_MAIN();
