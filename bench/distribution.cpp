#include "bench/distribution.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace gyrogate::bench {

namespace {

// Nearest rank: the smallest value that at least q of the values are at or below.
std::int64_t rank(const std::vector<std::int64_t>& sorted, double q) {
  const auto n = sorted.size();
  auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(n)));
  k = std::clamp<std::size_t>(k, 1, n);
  return sorted[k - 1];
}

double us(double ns) { return std::round(ns) / 1000.0; }

}  // namespace

Distribution Distribution::from_samples(std::vector<std::int64_t> values_ns) {
  Distribution d;
  d.count = values_ns.size();
  if (values_ns.empty()) return d;
  std::sort(values_ns.begin(), values_ns.end());
  d.p50_ns = rank(values_ns, 0.5);
  d.p99_ns = rank(values_ns, 0.99);
  d.p999_ns = rank(values_ns, 0.999);
  d.max_ns = values_ns.back();
  d.min_ns = values_ns.front();
  d.mean_ns = std::accumulate(values_ns.begin(), values_ns.end(), 0.0) /
              static_cast<double>(values_ns.size());
  return d;
}

Distribution Distribution::from_histogram(const gateway::LatencyHistogram& h) {
  Distribution d;
  d.exact = false;
  d.count = h.count();
  d.p50_ns = static_cast<std::int64_t>(h.percentile_ns(0.5));
  d.p99_ns = static_cast<std::int64_t>(h.percentile_ns(0.99));
  d.p999_ns = static_cast<std::int64_t>(h.percentile_ns(0.999));
  d.max_ns = static_cast<std::int64_t>(h.max_ns());
  return d;
}

nlohmann::json to_json(const Distribution& d) {
  nlohmann::json j = {{"count", d.count},
                      {"p50_us", us(static_cast<double>(d.p50_ns))},
                      {"p99_us", us(static_cast<double>(d.p99_ns))},
                      {"p999_us", us(static_cast<double>(d.p999_ns))},
                      {"max_us", us(static_cast<double>(d.max_ns))}};
  if (d.exact) {
    j["mean_us"] = us(d.mean_ns);
    j["min_us"] = us(static_cast<double>(d.min_ns));
  }
  return j;
}

}  // namespace gyrogate::bench
