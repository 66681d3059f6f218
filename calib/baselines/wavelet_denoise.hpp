// Wavelet-threshold denoising, one of the paper's two filtering baselines.
//
// Method (VisuShrink, Donoho & Johnstone):
//   1. Extend the series to the next power of two by mirror (half-sample symmetric) extension,
//      split between both ends: left pad = (N - n) / 2, right pad = the rest, where N is the
//      smallest power of two >= n. A series whose length is already a power of two is not
//      padded. GSL's transform is periodic over the (padded) block, so an unpadded series wraps
//      its last sample onto its first.
//   2. Forward discrete wavelet transform with GSL's `gsl_wavelet_daubechies` (not the centred
//      variant), full decomposition, GSL's packed ordering: element 0 is the scaling
//      coefficient, the detail coefficients of resolution j (2^j of them) sit at [2^j, 2^(j+1)).
//   3. Threshold the detail coefficients of the `level` finest scales only: scale 1 (finest) is
//      [N/2, N), scale s is [N/2^s, N/2^(s-1)). Coarser details and the scaling coefficient are
//      never touched; because the transform is orthogonal and computed scale by scale, that is
//      exactly an s-level decomposition whose approximation is left alone.
//   4. Inverse transform and trim back to the original n samples.
//
// Threshold rule (default kUniversal): t = sigma * sqrt(2 ln n), n = the ORIGINAL length,
// sigma = median(|d|) / 0.6745 over all finest-scale (scale 1) detail coefficients d of the
// padded block (the median absolute value, which assumes zero-mean noise coefficients). One
// threshold serves every thresholded scale. kFixed uses `fixed_threshold_dps` as given (0 makes
// the whole procedure an identity up to rounding).
//
// Daubechies member numbering is GSL's: `daubechies_k` is the number of filter coefficients,
// k = 4, 6, ..., 20, giving k/2 vanishing moments. "db4" (4 vanishing moments, the default)
// is k = 8; Haar (k = 2) is a different GSL family and is refused here.
//
// GSL error handling: the first WaveletTransform::create() (and so the first wavelet_denoise())
// calls disable_gsl_abort_on_error(). From then on GSL reports errors by return code
// everywhere in the process instead of calling abort(); every GSL call in this project checks
// its return code and turns it into a gyrogate::Error.
//
// Thread-safety: free functions are re-entrant (each call owns its GSL handles).
// A WaveletTransform object owns a scratch workspace: one object must not be used by two
// threads at once; distinct objects may.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include <gsl/gsl_wavelet.h>

#include "base/expected.hpp"

namespace gyrogate::calib {

// Turns GSL's default error handler (print and abort) off for the whole process, once
// (std::call_once); later calls do nothing. Safe to call from any thread.
void disable_gsl_abort_on_error();

enum class ThresholdMode {
  kSoft,  // sign(x) * max(|x| - t, 0)
  kHard,  // x if |x| > t, else 0
};
enum class ThresholdRule {
  kUniversal,  // sigma * sqrt(2 ln n), sigma = median(|finest details|) / 0.6745
  kFixed,      // WaveletOptions::fixed_threshold_dps
};

[[nodiscard]] std::string_view to_string(ThresholdMode mode);
[[nodiscard]] std::string_view to_string(ThresholdRule rule);

// Applies a threshold t >= 0 to one coefficient.
[[nodiscard]] double soft_threshold(double x, double t);
[[nodiscard]] double hard_threshold(double x, double t);

inline constexpr int kDefaultDaubechiesK = 8;  // db4
inline constexpr int kDefaultLevel = 5;

struct WaveletOptions {
  int daubechies_k = kDefaultDaubechiesK;  // GSL member: 4, 6, ..., 20 (k/2 vanishing moments)
  int level = 0;  // scales to threshold, 1..max_decomposition_level(); 0 = automatic:
                  // min(kDefaultLevel, max_decomposition_level(n, k))
  ThresholdRule rule = ThresholdRule::kUniversal;
  double fixed_threshold_dps = 0.0;  // used only with kFixed; finite, >= 0
  ThresholdMode mode = ThresholdMode::kSoft;
};

// The deepest level allowed for n samples and a filter of k coefficients:
// floor(log2(n / (k - 1))), 0 if n < k - 1 (the rule PyWavelets' dwt_max_level uses: beyond it
// the coarsest wavelet is longer than the signal). Based on the original length, not the padded.
[[nodiscard]] int max_decomposition_level(std::size_t n, int daubechies_k);

// The smallest power of two >= n (n >= 1).
[[nodiscard]] std::size_t next_power_of_two(std::size_t n);

struct WaveletDenoised {
  std::vector<double> signal_dps;  // same length as the input
  int daubechies_k = 0;            // as used
  int level = 0;                   // as used (automatic level resolved)
  ThresholdRule rule = ThresholdRule::kUniversal;
  ThresholdMode mode = ThresholdMode::kSoft;
  double sigma_dps = 0.0;      // noise estimate (MAD of scale 1); computed for both rules
  double threshold_dps = 0.0;  // as applied
  std::size_t padded_length = 0;
  std::size_t coefficients_thresholded = 0;  // details with |d| <= threshold (set to zero)
};

// Denoises a series of rates (deg/s; any unit works, the output has the input's unit).
// Errors (Error::where names the offender): empty input; a non-finite sample ("input[i]");
// daubechies_k not in 4..20 even ("options.daubechies_k"); level < 0 or deeper than
// max_decomposition_level(n, k), or n too short for even one level ("options.level");
// fixed threshold negative or not finite ("options.fixed_threshold_dps"); a GSL failure.
[[nodiscard]] Expected<WaveletDenoised> wavelet_denoise(std::span<const double> input,
                                                        const WaveletOptions& options = {});

// A Daubechies DWT of one power-of-two length, owning its GSL wavelet and workspace.
// Move-only; a moved-from object must not be used except to be destroyed or assigned.
class WaveletTransform {
 public:
  // length: a power of two >= 2. Errors: bad k ("daubechies_k"), bad length ("length"), GSL
  // allocation failure.
  [[nodiscard]] static Expected<WaveletTransform> create(int daubechies_k, std::size_t length);

  WaveletTransform(WaveletTransform&&) noexcept;
  WaveletTransform& operator=(WaveletTransform&&) noexcept;
  WaveletTransform(const WaveletTransform&) = delete;
  WaveletTransform& operator=(const WaveletTransform&) = delete;
  ~WaveletTransform();

  [[nodiscard]] std::size_t length() const { return length_; }
  [[nodiscard]] int daubechies_k() const { return k_; }

  // In place, GSL's packed ordering (see the top of this file). data.size() must equal
  // length(); otherwise, or if GSL fails, an error and `data` is unspecified.
  [[nodiscard]] Status forward(std::span<double> data);
  [[nodiscard]] Status inverse(std::span<double> data);

 private:
  struct WaveletDeleter {
    void operator()(gsl_wavelet* w) const;
  };
  struct WorkspaceDeleter {
    void operator()(gsl_wavelet_workspace* w) const;
  };
  WaveletTransform(int k, std::size_t length, std::unique_ptr<gsl_wavelet, WaveletDeleter> w,
                   std::unique_ptr<gsl_wavelet_workspace, WorkspaceDeleter> work);

  int k_ = 0;
  std::size_t length_ = 0;
  std::unique_ptr<gsl_wavelet, WaveletDeleter> wavelet_;
  std::unique_ptr<gsl_wavelet_workspace, WorkspaceDeleter> workspace_;
};

}  // namespace gyrogate::calib
