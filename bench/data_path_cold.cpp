// data_path_cold: the data path's processing time per frame with cold caches, two axes against
// three, in one process (docs/performance.md, "Three axes against two"). Not a Google Benchmark
// program: what it measures is the pass after the caches were emptied, which a benchmark loop
// that repeats the same work cannot show.
//
// Two DataPaths as gateway_bench's axes scenario configures them (two axes: the STIM300 datagram
// read without z, the x-y bench model; three: the STIM300 preset, the x-y-z model, the z frame
// after each rate frame; models loaded by gateway::ModelStore from files, as the daemon does),
// fed the same frames one at a time, alternately (which one goes first swaps every frame).
// Before each frame the caches are filled with other data (--evict-kb bytes written), or the
// thread sleeps (--sleep-us), or nothing (warm). Each frame's on_bytes() call is timed
// (CLOCK_MONOTONIC). Output: p50, p90, p99 and mean in ns per configuration, and the ratios.
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/clock_ns.hpp"
#include "bench/gateway_scenarios.hpp"
#include "bench/gyro_feeder.hpp"
#include "gateway/data_path.hpp"
#include "gateway/model_store.hpp"
#include "protocol/frame_presets.hpp"

namespace {

using namespace gyrogate;

// What the gateway does with a frame on a host without CAN: counts it as dropped.
struct CountingOutput final : gateway::DataPathOutput {
  std::atomic<std::uint64_t> dropped{0};
  void send_frame(const protocol::CanFrameBytes&) override {
    dropped.fetch_add(1, std::memory_order_relaxed);
  }
  void on_sample(const gateway::CompensatedSample&) override {}
};

gateway::DataPath make_path(const protocol::FrameLayout& frame, const std::filesystem::path& model,
                            bool z_frame = true) {
  gateway::DataPathOptions o;
  o.frame = frame;
  o.can = protocol::default_can_layout();
  o.z_frame = z_frame;
  auto p = gateway::DataPath::create(o);
  if (!p) {
    std::fprintf(stderr, "data_path_cold: %s\n", p.error().message().c_str());
    std::exit(1);
  }
  gateway::ModelStore store;
  if (Status s = store.load(model, gateway::rate_axes_of(frame)); !s) {
    std::fprintf(stderr, "data_path_cold: %s\n", s.error().message().c_str());
    std::exit(1);
  }
  gateway::DataPath path = std::move(p).value();
  gateway::PathModels models{
      {store.compensator("x"), store.compensator("y"), store.compensator("z")},
      store.gyro_compensator()};
  path.swap_models(models, true);
  return path;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"data_path_cold: the data path's cold processing time, two axes against three"};
  std::uint32_t frames = 20000;
  std::size_t evict_kb = 2048;
  std::uint32_t sleep_us = 0;
  std::string dir = "/tmp";
  std::string only;
  bool no_z_frame = false, no_z_model = false;
  app.add_option("--frames", frames, "frames per configuration");
  app.add_option("--evict-kb", evict_kb, "KiB written before each frame (0: none)");
  app.add_option("--sleep-us", sleep_us, "sleep before each frame (0: none)");
  app.add_option("--dir", dir, "where the model files are written");
  app.add_option("--only", only, "run one configuration (two or three; for a profiler)")
      ->check(CLI::IsMember({"two", "three"}));
  app.add_flag("--no-z-frame", no_z_frame,
               "three axes without the z frame (what its encoding costs)");
  app.add_flag("--no-z-model", no_z_model, "three axes, z uncompensated (what its model costs)");
  CLI11_PARSE(app, argc, argv);

  const std::filesystem::path xy = std::filesystem::path(dir) / "data_path_cold-xy.json";
  const std::filesystem::path xyz = std::filesystem::path(dir) / "data_path_cold-xyz.json";
  if (!bench::write_bench_model(xy, false) || !bench::write_bench_model(xyz, true)) {
    std::fprintf(stderr, "data_path_cold: cannot write the model files in %s\n", dir.c_str());
    return 1;
  }
  protocol::FrameLayout two_layout = protocol::stim300_rate_layout();
  std::erase_if(two_layout.fields, [](const protocol::FrameField& f) {
    return f.role == protocol::FrameFieldRole::kRateZ;
  });
  gateway::DataPath two = make_path(two_layout, xy);
  gateway::DataPath three =
      make_path(protocol::stim300_rate_layout(), no_z_model ? xy : xyz, !no_z_frame);
  const std::vector<std::uint8_t> stream = bench::stim300_stream(0, frames);
  std::vector<std::uint8_t> evict(evict_kb * 1024);
  CountingOutput out2, out3;
  std::vector<double> t2, t3;
  t2.reserve(frames);
  t3.reserve(frames);
  const auto cool = [&](std::uint32_t i) {
    if (!evict.empty()) {
      for (std::size_t k = 0; k < evict.size(); k += 64)
        evict[k] = static_cast<std::uint8_t>(i + k);
    }
    if (sleep_us != 0) {
      const timespec t{0, static_cast<long>(sleep_us) * 1000};
      ::nanosleep(&t, nullptr);
    }
  };
  const auto run = [&](gateway::DataPath& p, CountingOutput& o, std::span<const std::uint8_t> f) {
    if (!only.empty() && (only == "two") != (&p == &two)) return 0.0;
    const std::int64_t start = bench::monotonic_ns();
    p.on_bytes(f, o);
    return static_cast<double>(bench::monotonic_ns() - start);
  };
  for (std::uint32_t i = 0; i < frames; ++i) {
    const auto f =
        std::span(stream).subspan(i * bench::kStim300FrameBytes, bench::kStim300FrameBytes);
    const bool two_first = i % 2 == 0;
    cool(i);
    (two_first ? t2 : t3).push_back(two_first ? run(two, out2, f) : run(three, out3, f));
    cool(i);
    (two_first ? t3 : t2).push_back(two_first ? run(three, out3, f) : run(two, out2, f));
  }
  if (only.empty() &&
      (two.rate_frames_published() != frames || three.rate_frames_published() != frames)) {
    std::fprintf(stderr, "data_path_cold: frames lost (%llu, %llu of %u)\n",
                 static_cast<unsigned long long>(two.rate_frames_published()),
                 static_cast<unsigned long long>(three.rate_frames_published()), frames);
    return 1;
  }
  const double p50_2 = percentile(t2, 0.5), p50_3 = percentile(t3, 0.5);
  const double p90_2 = percentile(t2, 0.9), p90_3 = percentile(t3, 0.9);
  const double p99_2 = percentile(t2, 0.99), p99_3 = percentile(t3, 0.99);
  const double m2 = mean(t2), m3 = mean(t3);
  std::printf("frames %u, evict %zu KiB, sleep %u us\n", frames, evict_kb, sleep_us);
  std::printf("            p50      p90      p99     mean  [ns]\n");
  std::printf("two   %8.0f %8.0f %8.0f %8.0f\n", p50_2, p90_2, p99_2, m2);
  std::printf("three %8.0f %8.0f %8.0f %8.0f\n", p50_3, p90_3, p99_3, m3);
  std::printf("ratio %8.3f %8.3f %8.3f %8.3f\n", p50_3 / p50_2, p90_3 / p90_2, p99_3 / p99_2,
              m3 / m2);
  return 0;
}
