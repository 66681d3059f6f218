// Min/max decimation of a long series for a plot: the envelope of the noise survives with a
// bounded number of points. Pure; any thread.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace gyrogate::calib {

// Indices (ascending) of the samples kept when `values` is drawn with at most max_points points:
// all of them if values.size() <= max_points, else the index of the minimum and of the maximum
// (in time order; one index when they coincide) of each of max_points / 2 consecutive buckets of
// near-equal length, so the envelope of the noise survives. max_points < 2 counts as 2.
[[nodiscard]] std::vector<std::size_t> decimate_min_max(std::span<const double> values,
                                                        std::size_t max_points);

}  // namespace gyrogate::calib
