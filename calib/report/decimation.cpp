#include "calib/report/decimation.hpp"

#include <algorithm>

namespace gyrogate::calib {

std::vector<std::size_t> decimate_min_max(std::span<const double> values, std::size_t max_points) {
  const std::size_t n = values.size();
  std::vector<std::size_t> keep;
  max_points = std::max<std::size_t>(max_points, 2);
  if (n <= max_points) {
    keep.resize(n);
    for (std::size_t i = 0; i < n; ++i) keep[i] = i;
    return keep;
  }
  const std::size_t buckets = max_points / 2;
  keep.reserve(2 * buckets);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t begin = b * n / buckets;
    const std::size_t end = (b + 1) * n / buckets;
    std::size_t lo = begin, hi = begin;
    for (std::size_t i = begin + 1; i < end; ++i) {
      if (values[i] < values[lo]) lo = i;
      if (values[i] > values[hi]) hi = i;
    }
    keep.push_back(std::min(lo, hi));
    if (lo != hi) keep.push_back(std::max(lo, hi));
  }
  return keep;
}

}  // namespace gyrogate::calib
