// A fixed-size histogram of durations in nanoseconds, for the gateway's own processing time
// (serial read returned -> last CAN write of that read returned) and for the benchmarks.
//
// Buckets: values below 128 ns each have their own bucket; above, every power of two is split
// into 64 equal sub-buckets, so a reported percentile is within 1/64 (1.6 %) of the true value
// (it reports the bucket's upper edge, never less than the true value). Covers 0 to 2^40 ns
// (18 min); larger values land in the last bucket. record() is O(1), allocation-free, no
// clock; not thread-safe (one writer; copy it to read elsewhere).
#pragma once

#include <array>
#include <cstdint>

namespace gyrogate::gateway {

class LatencyHistogram {
 public:
  void record(std::uint64_t ns) noexcept;
  void clear() noexcept { *this = LatencyHistogram{}; }

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::uint64_t max_ns() const noexcept { return max_; }
  // The smallest bucket edge that at least q (in [0, 1]) of the values are at or below; 0 when
  // empty. percentile(1.0) is max_ns().
  [[nodiscard]] std::uint64_t percentile_ns(double q) const noexcept;

  void merge(const LatencyHistogram& other) noexcept;

 private:
  static constexpr int kSubBits = 6;                    // 64 sub-buckets per octave
  static constexpr int kLinear = 2 << kSubBits;         // 128 exact buckets
  static constexpr int kOctaves = 40 - (kSubBits + 1);  // 2^7 .. 2^40
  static constexpr int kBuckets = kLinear + kOctaves * (1 << kSubBits);

  static int bucket_of(std::uint64_t ns) noexcept;
  static std::uint64_t upper_edge(int bucket) noexcept;

  std::array<std::uint64_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  std::uint64_t max_ = 0;
};

}  // namespace gyrogate::gateway
