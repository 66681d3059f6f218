// Cost of building one CAN rate frame (protocol::encode_rate_frame) with the layout the gateway
// uses when the config's [can] section is left at its defaults (config::can_layout of a default
// CanSettings: ids 0x181.., int24 rates at 2^-14 deg/s, 8-byte frames). items_per_second is
// frames/s; the gateway sends one per published sample, 2000 frames/s at a STIM300's top rate.
// BM_DecodeRateFrame is the reverse (what gyrogate-view and the tests do with each frame).
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "config/settings.hpp"
#include "protocol/can_layout.hpp"

namespace {

using gyrogate::protocol::CanFrameBytes;
using gyrogate::protocol::CanLayout;

constexpr std::size_t kRates = 1024;  // a power of two: the index wraps with a mask

// Rates spread over the signal's range, a few of them beyond it (clamped, saturated bit set).
std::vector<double> rates_dps() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> rate(-520.0, 520.0);
  std::vector<double> r(kRates);
  for (double& v : r) v = rate(rng);
  return r;
}

void BM_EncodeRateFrame(benchmark::State& state) {
  const CanLayout layout = gyrogate::config::can_layout(gyrogate::config::CanSettings{});
  const std::vector<double> rates = rates_dps();
  std::size_t i = 0;
  std::uint8_t counter = 0;
  for (auto _ : state) {
    const CanFrameBytes frame = gyrogate::protocol::encode_rate_frame(
        layout, rates[i], rates[(i + 1) & (kRates - 1)], counter, 0x03);
    benchmark::DoNotOptimize(frame);
    i = (i + 1) & (kRates - 1);
    ++counter;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_EncodeRateFrame);

void BM_DecodeRateFrame(benchmark::State& state) {
  const CanLayout layout = gyrogate::config::can_layout(gyrogate::config::CanSettings{});
  const std::vector<double> rates = rates_dps();
  std::vector<CanFrameBytes> frames;
  frames.reserve(kRates);
  for (std::size_t k = 0; k < kRates; ++k) {
    frames.push_back(gyrogate::protocol::encode_rate_frame(
        layout, rates[k], rates[(k + 1) & (kRates - 1)], static_cast<std::uint8_t>(k), 0x03));
  }
  std::size_t i = 0;
  for (auto _ : state) {
    auto values = gyrogate::protocol::decode_rate_frame(layout, frames[i]);
    benchmark::DoNotOptimize(values);
    i = (i + 1) & (kRates - 1);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_DecodeRateFrame);

}  // namespace

BENCHMARK_MAIN();
