#include "gateway/latency_histogram.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace gyrogate::gateway {

int LatencyHistogram::bucket_of(std::uint64_t ns) noexcept {
  if (ns < static_cast<std::uint64_t>(kLinear)) return static_cast<int>(ns);
  const int msb = 63 - std::countl_zero(ns);  // >= kSubBits + 1
  const int octave = msb - (kSubBits + 1);
  if (octave >= kOctaves) return kBuckets - 1;
  const auto sub = static_cast<int>((ns >> (msb - kSubBits)) & ((1U << kSubBits) - 1));
  return kLinear + octave * (1 << kSubBits) + sub;
}

std::uint64_t LatencyHistogram::upper_edge(int bucket) noexcept {
  if (bucket < kLinear) return static_cast<std::uint64_t>(bucket);
  const int octave = (bucket - kLinear) >> kSubBits;
  const int sub = (bucket - kLinear) & ((1 << kSubBits) - 1);
  const int msb = octave + kSubBits + 1;
  const std::uint64_t base = std::uint64_t{1} << msb;
  const std::uint64_t step = std::uint64_t{1} << (msb - kSubBits);
  return base + (static_cast<std::uint64_t>(sub) + 1) * step - 1;
}

void LatencyHistogram::record(std::uint64_t ns) noexcept {
  ++buckets_[static_cast<std::size_t>(bucket_of(ns))];
  ++count_;
  max_ = std::max(max_, ns);
}

std::uint64_t LatencyHistogram::percentile_ns(double q) const noexcept {
  if (count_ == 0) return 0;
  if (q >= 1.0) return max_;
  const auto rank = static_cast<std::uint64_t>(std::ceil(std::max(q, 0.0) * count_));
  std::uint64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += buckets_[static_cast<std::size_t>(b)];
    if (seen >= std::max<std::uint64_t>(rank, 1)) return std::min(upper_edge(b), max_);
  }
  return max_;
}

void LatencyHistogram::merge(const LatencyHistogram& other) noexcept {
  for (std::size_t i = 0; i < buckets_.size(); ++i) buckets_[i] += other.buckets_[i];
  count_ += other.count_;
  max_ = std::max(max_, other.max_);
}

}  // namespace gyrogate::gateway
