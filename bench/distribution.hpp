// A summary of a distribution of durations in nanoseconds: count, p50, p99, p99.9, max, mean,
// min, as gateway_bench reports every latency and response time.
//
// from_samples() is exact (nearest-rank percentiles of the sorted values; negative values are
// kept as they are). from_histogram() reads a gateway::LatencyHistogram, whose percentiles are
// bucket upper edges, at most 1.6 % above the true value; it has no mean or min (0 there).
// Plain values; any thread.
#pragma once

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "gateway/latency_histogram.hpp"

namespace gyrogate::bench {

struct Distribution {
  std::uint64_t count = 0;
  std::int64_t p50_ns = 0;
  std::int64_t p99_ns = 0;
  std::int64_t p999_ns = 0;
  std::int64_t max_ns = 0;
  std::int64_t min_ns = 0;
  double mean_ns = 0.0;
  bool exact = true;  // false: from a histogram (bucket edges; no mean, no min)

  [[nodiscard]] static Distribution from_samples(std::vector<std::int64_t> values_ns);
  [[nodiscard]] static Distribution from_histogram(const gateway::LatencyHistogram& h);
};

// {"count", "p50_us", "p99_us", "p999_us", "max_us", "mean_us", "min_us"} in microseconds
// (3 decimals); mean and min only when exact.
[[nodiscard]] nlohmann::json to_json(const Distribution& d);

}  // namespace gyrogate::bench
