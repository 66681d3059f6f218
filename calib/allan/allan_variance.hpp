// Overlapping Allan deviation of a gyro rate series (IEEE Std 952-1997, Annex C).
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "base/expected.hpp"

namespace gyrogate::calib {

// How the cluster sizes m (samples per cluster, tau = m / fs) are chosen.
enum class ClusterSpacing {
  kOctave,       // m = 1, 2, 4, 8, ... up to the longest cluster time
  kLogarithmic,  // m = round(10^(i / points_per_decade)), i = 0, 1, ..., duplicates removed
  kList,         // the cluster times given in AllanOptions::cluster_times_s
};

struct AllanOptions {
  ClusterSpacing spacing = ClusterSpacing::kOctave;
  // kLogarithmic only: cluster times per decade of tau; must be >= 1.
  int points_per_decade = 10;
  // kList only: the cluster times in s, each rounded to the nearest whole number of samples
  // (the point then reports the tau it used). Must be non-empty, finite and >= 1 / fs.
  std::vector<double> cluster_times_s;
  // kOctave and kLogarithmic: the longest cluster time asked for, in s. Unset: the longest the
  // recording allows, half its length. Set: the recording must last at least 2 * max_tau_s
  // (N >= 2 * floor(max_tau_s * fs) samples), else an error names both lengths. Either way a
  // cluster of exactly N / 2 samples (one term) gives no point.
  std::optional<double> max_tau_s;
  // Worker threads (the calling thread counts as one). 0: default_allan_threads(). At most 64, and
  // short series use fewer than asked for (one per 65536 samples), since starting a thread then
  // costs more than it saves.
  unsigned threads = 0;
};

// One cluster time of the curve.
struct AllanPoint {
  double tau_s = 0.0;            // cluster time m / fs
  std::size_t cluster_size = 0;  // m, samples per cluster
  double adev_dps = 0.0;         // overlapping Allan deviation, in the unit of the input (deg/s)
  // Non-overlapping clusters that fit in the recording: floor(N / m), >= 2.
  std::size_t independent_clusters = 0;
  // Terms of the overlapping sum: L - 2m = N + 1 - 2m, >= 2 (points of one term are not made:
  // a single second difference has no spread to speak of).
  std::size_t overlapping_terms = 0;
  // Error bar: the usual percentage error of an Allan deviation estimated from K independent
  // clusters, 1 / sqrt(2 (K - 1)) with K = independent_clusters (IEEE Std 952 Annex C.3, as a
  // fraction, not per cent). It is the error of the non-overlapping estimator, so it is a
  // conservative (wider) bar for this overlapping estimate.
  double relative_error = 0.0;

  [[nodiscard]] double avar_dps2() const { return adev_dps * adev_dps; }  // (deg/s)^2
  [[nodiscard]] double adev_low_dps() const { return adev_dps * (1.0 - relative_error); }
  [[nodiscard]] double adev_high_dps() const { return adev_dps * (1.0 + relative_error); }
};

struct AllanCurve {
  double sample_rate_hz = 0.0;
  std::size_t sample_count = 0;    // N, samples of the rate series
  std::vector<AllanPoint> points;  // strictly ascending tau_s
};

// The overlapping Allan deviation of `rate_dps` (N samples at `sample_rate_hz`):
//   theta_k = sum_{i<k} rate_i / fs  (k = 0..N, L = N + 1 points),
//   sigma^2(tau) = sum_{k=0}^{L-2m-1} (theta_{k+2m} - 2 theta_{k+m} + theta_k)^2
//                  / (2 tau^2 (L - 2m)),  tau = m / fs.
// The rate is integrated about the mean of its first 4096 samples (sigma^2 does not depend on a
// constant offset) with the running sum chained in long double, so a large bias or 10^7
// samples do not cost precision.
// Errors (Error::where names the argument): a series of fewer than 3 samples, a NaN or infinite
// sample (its index is named), sample_rate_hz not finite and > 0, a bad option, or a series
// shorter than the longest cluster time asked for (both lengths are named).
// Cost: one pass over the series per cluster time, split across `options.threads` threads;
// memory: one double per sample. Thread-safe: no shared state; the function starts and joins
// its own threads before returning.
[[nodiscard]] Expected<AllanCurve> compute_allan_deviation(std::span<const double> rate_dps,
                                                           double sample_rate_hz,
                                                           const AllanOptions& options = {});

// Cluster sizes 1, 2, 4, ... <= max_cluster_size (empty if max_cluster_size == 0).
[[nodiscard]] std::vector<std::size_t> octave_cluster_sizes(std::size_t max_cluster_size);

// Cluster sizes round(10^(i / points_per_decade)) <= max_cluster_size for i = 0, 1, ...,
// ascending, duplicates removed (so the first decade holds fewer than points_per_decade).
// points_per_decade must be >= 1.
[[nodiscard]] std::vector<std::size_t> log_cluster_sizes(std::size_t max_cluster_size,
                                                         int points_per_decade);

// std::thread::hardware_concurrency() (1 if unknown), capped at 4: the sum streams memory, and
// beyond a few cores the memory bus, not the arithmetic, sets the speed (measured on 2 cores:
// 2 threads take about 0.6 times as long as 1).
[[nodiscard]] unsigned default_allan_threads();

}  // namespace gyrogate::calib
