#include "calib/baselines/wavelet_denoise.hpp"

#include <gsl/gsl_errno.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <string>
#include <utility>

namespace gyrogate::calib {
namespace {

// Normal-distribution consistency constant of the median absolute value: for d ~ N(0, s^2),
// median(|d|) = 0.6745 s.
constexpr double kMadToSigma = 0.6745;

bool valid_daubechies_k(int k) { return k >= 4 && k <= 20 && k % 2 == 0; }

Error k_error(int k, std::string where) {
  return Error{std::move(where),
               "Daubechies member k must be even, 4..20 (GSL numbering, k/2 "
               "vanishing moments; db4 is k = 8), got " +
                   std::to_string(k)};
}

Error gsl_error(const char* call, int code) {
  return Error{call, std::string("GSL error ") + std::to_string(code) + ": " + gsl_strerror(code)};
}

bool is_power_of_two(std::size_t n) { return n != 0 && (n & (n - 1)) == 0; }

double median_of(std::vector<double> values) {
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const double lower =
      *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

// Half-sample symmetric extension of x to `padded` samples, split between both ends.
std::vector<double> mirror_pad(std::span<const double> x, std::size_t padded, std::size_t* left) {
  const std::size_t n = x.size();
  const std::size_t pad = padded - n;  // < n, because padded < 2n
  const std::size_t pad_left = pad / 2;
  const std::size_t pad_right = pad - pad_left;
  std::vector<double> out;
  out.reserve(padded);
  for (std::size_t i = 0; i < pad_left; ++i) out.push_back(x[pad_left - 1 - i]);
  out.insert(out.end(), x.begin(), x.end());
  for (std::size_t i = 0; i < pad_right; ++i) out.push_back(x[n - 1 - i]);
  *left = pad_left;
  return out;
}

}  // namespace

void disable_gsl_abort_on_error() {
  static std::once_flag once;
  std::call_once(once, [] { gsl_set_error_handler_off(); });
}

std::string_view to_string(ThresholdMode mode) {
  switch (mode) {
    case ThresholdMode::kSoft:
      return "soft";
    case ThresholdMode::kHard:
      return "hard";
  }
  return "unknown";
}

std::string_view to_string(ThresholdRule rule) {
  switch (rule) {
    case ThresholdRule::kUniversal:
      return "universal (sigma*sqrt(2 ln n), sigma = MAD(finest details)/0.6745)";
    case ThresholdRule::kFixed:
      return "fixed";
  }
  return "unknown";
}

double soft_threshold(double x, double t) {
  const double magnitude = std::abs(x) - t;
  return magnitude > 0.0 ? std::copysign(magnitude, x) : 0.0;
}

double hard_threshold(double x, double t) { return std::abs(x) > t ? x : 0.0; }

int max_decomposition_level(std::size_t n, int daubechies_k) {
  if (daubechies_k < 2) return 0;
  const std::size_t filter_span = static_cast<std::size_t>(daubechies_k - 1);
  int level = 0;
  // Largest L with filter_span * 2^L <= n.
  while ((filter_span << (level + 1)) <= n) ++level;
  return level;
}

std::size_t next_power_of_two(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

// ---------------------------------------------------------------------------------------------
// WaveletTransform

void WaveletTransform::WaveletDeleter::operator()(gsl_wavelet* w) const { gsl_wavelet_free(w); }
void WaveletTransform::WorkspaceDeleter::operator()(gsl_wavelet_workspace* w) const {
  gsl_wavelet_workspace_free(w);
}

WaveletTransform::WaveletTransform(int k, std::size_t length,
                                   std::unique_ptr<gsl_wavelet, WaveletDeleter> w,
                                   std::unique_ptr<gsl_wavelet_workspace, WorkspaceDeleter> work)
    : k_(k), length_(length), wavelet_(std::move(w)), workspace_(std::move(work)) {}

WaveletTransform::WaveletTransform(WaveletTransform&&) noexcept = default;
WaveletTransform& WaveletTransform::operator=(WaveletTransform&&) noexcept = default;
WaveletTransform::~WaveletTransform() = default;

Expected<WaveletTransform> WaveletTransform::create(int daubechies_k, std::size_t length) {
  disable_gsl_abort_on_error();
  if (!valid_daubechies_k(daubechies_k)) return k_error(daubechies_k, "daubechies_k");
  if (length < 2 || !is_power_of_two(length)) {
    return Error{"length", "must be a power of two >= 2, got " + std::to_string(length)};
  }
  std::unique_ptr<gsl_wavelet, WaveletDeleter> w(
      gsl_wavelet_alloc(gsl_wavelet_daubechies, static_cast<std::size_t>(daubechies_k)));
  if (!w) {
    return Error{"gsl_wavelet_alloc", "failed for Daubechies k = " + std::to_string(daubechies_k)};
  }
  std::unique_ptr<gsl_wavelet_workspace, WorkspaceDeleter> work(
      gsl_wavelet_workspace_alloc(length));
  if (!work) {
    return Error{"gsl_wavelet_workspace_alloc",
                 "failed for length " + std::to_string(length) + " (out of memory?)"};
  }
  return WaveletTransform(daubechies_k, length, std::move(w), std::move(work));
}

Status WaveletTransform::forward(std::span<double> data) {
  if (!wavelet_ || data.size() != length_) {
    return Error{"data", "length " + std::to_string(data.size()) +
                             " does not match the transform's " + std::to_string(length_)};
  }
  const int rc =
      gsl_wavelet_transform_forward(wavelet_.get(), data.data(), 1, data.size(), workspace_.get());
  if (rc != GSL_SUCCESS) return gsl_error("gsl_wavelet_transform_forward", rc);
  return Done{};
}

Status WaveletTransform::inverse(std::span<double> data) {
  if (!wavelet_ || data.size() != length_) {
    return Error{"data", "length " + std::to_string(data.size()) +
                             " does not match the transform's " + std::to_string(length_)};
  }
  const int rc =
      gsl_wavelet_transform_inverse(wavelet_.get(), data.data(), 1, data.size(), workspace_.get());
  if (rc != GSL_SUCCESS) return gsl_error("gsl_wavelet_transform_inverse", rc);
  return Done{};
}

// ---------------------------------------------------------------------------------------------
// wavelet_denoise

Expected<WaveletDenoised> wavelet_denoise(std::span<const double> input,
                                          const WaveletOptions& options) {
  const std::size_t n = input.size();
  if (n == 0) return Error{"input", "is empty"};
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(input[i])) {
      return Error{"input[" + std::to_string(i) + "]",
                   "is not finite (" + std::to_string(input[i]) + ")"};
    }
  }
  const int k = options.daubechies_k;
  if (!valid_daubechies_k(k)) return k_error(k, "options.daubechies_k");

  const int max_level = max_decomposition_level(n, k);
  if (options.level < 0) {
    return Error{"options.level",
                 "must be >= 1 (or 0 for automatic), got " + std::to_string(options.level)};
  }
  if (max_level < 1) {
    return Error{"options.level",
                 std::to_string(n) + " samples are too few for one level with k = " +
                     std::to_string(k) + " (need at least " + std::to_string(2 * (k - 1)) + ")"};
  }
  const int level = options.level == 0 ? std::min(kDefaultLevel, max_level) : options.level;
  if (level > max_level) {
    return Error{"options.level", "level " + std::to_string(level) + " is too deep for " +
                                      std::to_string(n) + " samples with k = " + std::to_string(k) +
                                      " (at most " + std::to_string(max_level) + ")"};
  }
  if (options.rule == ThresholdRule::kFixed &&
      (!std::isfinite(options.fixed_threshold_dps) || options.fixed_threshold_dps < 0.0)) {
    return Error{"options.fixed_threshold_dps",
                 "must be finite and >= 0, got " + std::to_string(options.fixed_threshold_dps)};
  }

  const std::size_t padded = next_power_of_two(n);
  auto transform = WaveletTransform::create(k, padded);
  if (!transform.ok()) return transform.error();

  std::size_t left = 0;
  std::vector<double> data = mirror_pad(input, padded, &left);
  if (auto st = transform.value().forward(data); !st.ok()) return st.error();

  // Noise estimate from scale 1, the finest details [N/2, N).
  std::vector<double> finest_abs;
  finest_abs.reserve(padded / 2);
  for (std::size_t i = padded / 2; i < padded; ++i) finest_abs.push_back(std::abs(data[i]));
  const double sigma = median_of(std::move(finest_abs)) / kMadToSigma;
  const double threshold = options.rule == ThresholdRule::kUniversal
                               ? sigma * std::sqrt(2.0 * std::log(static_cast<double>(n)))
                               : options.fixed_threshold_dps;

  // Scales 1..level occupy [N / 2^level, N).
  const std::size_t first = padded >> level;
  std::size_t zeroed = 0;
  for (std::size_t i = first; i < padded; ++i) {
    const double before = data[i];
    data[i] = options.mode == ThresholdMode::kSoft ? soft_threshold(before, threshold)
                                                   : hard_threshold(before, threshold);
    if (std::abs(before) <= threshold) ++zeroed;
  }

  if (auto st = transform.value().inverse(data); !st.ok()) return st.error();

  WaveletDenoised out;
  out.signal_dps.assign(data.begin() + static_cast<std::ptrdiff_t>(left),
                        data.begin() + static_cast<std::ptrdiff_t>(left + n));
  out.daubechies_k = k;
  out.level = level;
  out.rule = options.rule;
  out.mode = options.mode;
  out.sigma_dps = sigma;
  out.threshold_dps = threshold;
  out.padded_length = padded;
  out.coefficients_thresholded = zeroed;
  return out;
}

}  // namespace gyrogate::calib
