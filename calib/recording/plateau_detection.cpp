#include "calib/recording/plateau_detection.hpp"

#include "base/axes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace gyrogate::calib {

std::vector<Plateau> detect_plateaus(std::span<const double> time_s,
                                     const std::array<std::span<const double>, 3>& rate_dps,
                                     double sample_rate_hz, const PlateauOptions& options) {
  std::vector<Plateau> out;
  const std::size_t n = time_s.size();
  const std::size_t block = std::max<std::size_t>(
      8, static_cast<std::size_t>(std::llround(options.block_s * sample_rate_hz)));
  const std::size_t blocks = n / block;
  if (blocks == 0) return out;
  std::array<std::vector<double>, 3> mean;
  std::array<double, 3> tol{};
  for (std::size_t a = 0; a < 3; ++a) {
    if (rate_dps[a].empty()) continue;
    std::vector<double> sds;
    for (std::size_t b = 0; b < blocks; ++b) {
      double m = 0.0, v = 0.0;
      for (std::size_t i = b * block; i < (b + 1) * block; ++i) m += rate_dps[a][i];
      m /= static_cast<double>(block);
      for (std::size_t i = b * block; i < (b + 1) * block; ++i) {
        v += (rate_dps[a][i] - m) * (rate_dps[a][i] - m);
      }
      mean[a].push_back(m);
      sds.push_back(std::sqrt(v / static_cast<double>(block - 1)));
    }
    std::nth_element(sds.begin(), sds.begin() + static_cast<std::ptrdiff_t>(sds.size() / 2),
                     sds.end());
    const double sem = sds[sds.size() / 2] / std::sqrt(static_cast<double>(block));
    tol[a] = std::max(options.min_step_dps, 5.0 * sem);
  }
  const double t0 = time_s.front();
  auto close = [&](std::size_t first, std::size_t end_block) {
    const std::size_t begin = first * block;
    const std::size_t end = end_block == blocks ? n : end_block * block;
    Plateau p;
    p.start_s = time_s[begin] - t0;
    p.end_s = time_s[end - 1] - t0;
    p.samples = end - begin;
    if (p.end_s - p.start_s < options.min_duration_s) return;
    for (std::size_t a = 0; a < 3; ++a) {
      if (rate_dps[a].empty()) continue;
      long double s = 0.0L;
      for (std::size_t i = begin; i < end; ++i) s += rate_dps[a][i];
      p.mean_dps[a] = static_cast<double>(s / static_cast<long double>(end - begin));
    }
    out.push_back(p);
  };
  std::size_t first = 0;
  std::array<double, 3> sum{};
  for (std::size_t b = 0; b < blocks; ++b) {
    bool joins = b > first;
    for (std::size_t a = 0; a < 3 && joins; ++a) {
      if (rate_dps[a].empty()) continue;
      const double running = sum[a] / static_cast<double>(b - first);
      joins = std::abs(mean[a][b] - running) <= tol[a];
    }
    if (b > first && !joins) {
      close(first, b);
      first = b;
      sum = {};
    }
    for (std::size_t a = 0; a < 3; ++a) {
      if (!rate_dps[a].empty()) sum[a] += mean[a][b];
    }
  }
  close(first, blocks);
  return out;
}

std::string plateaus_as_plan(const std::vector<Plateau>& plateaus, double settle_s,
                             const std::string& source) {
  std::string text = "# Plateaus detected in " + source + ": " + std::to_string(plateaus.size()) +
                     ".\n# The rates are the measured raw means: replace each by the turntable's "
                     "rate, then\n# give this file to --plan.\n";
  char line[160];
  std::snprintf(line, sizeof line, "settle_s = %g\n", settle_s);
  text += line;
  for (const Plateau& p : plateaus) {
    std::snprintf(line, sizeof line, "\n[[segment]]\nstart_s = %.3f\nend_s = %.3f\n", p.start_s,
                  p.end_s);
    text += line;
    for (std::size_t a = 0; a < 3; ++a) {
      if (!p.mean_dps[a]) continue;
      std::snprintf(line, sizeof line, "%s_dps = %.4f  # measured raw mean, %zu samples\n",
                    axis_name(a).data(), *p.mean_dps[a], p.samples);
      text += line;
    }
  }
  return text;
}

}  // namespace gyrogate::calib
