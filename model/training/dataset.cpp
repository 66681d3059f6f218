#include "model/training/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace gyrogate::model::training {

namespace {

std::string series_name(std::size_t i) { return "series[" + std::to_string(i) + "]"; }

}  // namespace

Expected<Dataset> make_dataset(std::span<const AxisSeries> series, const InputLayout& layout,
                               bool need_targets) {
  if (auto status = layout.validate(); !status) return status.error();
  Eigen::Index rows = 0;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const AxisSeries& s = series[i];
    const std::size_t n = s.raw_dps.size();
    const std::size_t end = std::min(s.end, n);
    if (s.begin > end) {
      return Error{series_name(i), "range start " + std::to_string(s.begin) +
                                       " is beyond its end " + std::to_string(end)};
    }
    if (layout.temperature && s.temp_degC.size() != n) {
      return Error{series_name(i), "the layout uses temperature but the series has " +
                                       std::to_string(s.temp_degC.size()) + " temperatures for " +
                                       std::to_string(n) + " samples"};
    }
    if (need_targets && s.reference_dps.size() != n) {
      return Error{series_name(i),
                   "needs a reference rate per sample: " + std::to_string(s.reference_dps.size()) +
                       " for " + std::to_string(n) + " samples"};
    }
    rows += static_cast<Eigen::Index>(end - s.begin);
  }
  if (rows == 0) return Error{"series", "no samples selected"};

  Dataset data;
  data.inputs.resize(rows, layout.dimension());
  if (need_targets) data.targets.resize(rows);
  Eigen::Index row = 0;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const AxisSeries& s = series[i];
    const std::size_t end = std::min(s.end, s.raw_dps.size());
    for (std::size_t n = s.begin; n < end; ++n, ++row) {
      for (int tap = 0; tap < layout.delay_taps; ++tap) {
        const std::size_t source = n >= static_cast<std::size_t>(tap) ? n - tap : 0;
        data.inputs(row, tap) = s.raw_dps[source];
      }
      if (layout.temperature) data.inputs(row, layout.delay_taps) = s.temp_degC[n];
      if (need_targets) data.targets(row) = s.reference_dps[n];
      if (!data.inputs.row(row).allFinite() ||
          (need_targets && !std::isfinite(data.targets(row)))) {
        return Error{series_name(i) + ".sample[" + std::to_string(n) + "]", "not a finite number"};
      }
    }
  }
  return data;
}

}  // namespace gyrogate::model::training
