#include "calib/allan/allan_variance.hpp"

#include "base/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <system_error>
#include <thread>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace gyrogate::calib {
namespace {

constexpr unsigned kMaxUsefulThreads = 4;
// Below this many samples per thread, starting a thread costs more than it saves.
constexpr std::size_t kMinSamplesPerThread = std::size_t{1} << 16;
// Second differences are summed block by block, every cluster size per block, so the offsets
// k, k + m, k + 2m of all cluster sizes move through memory together.
constexpr std::size_t kSumBlock = 16384;
// The running angle is summed in double within a block of this many samples, and the blocks
// are chained in long double.
constexpr std::size_t kIntegrationBlock = 256;
// The angle buffer of a long series is aligned to and advised for 2 MiB pages: with 4 KiB
// pages, faulting in 80 MB takes longer than the whole computation.
constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;

struct FreeDeleter {
  void operator()(double* p) const { std::free(p); }
};
using AngleBuffer = std::unique_ptr<double[], FreeDeleter>;

// Uninitialised storage for `count` doubles; nullptr if the allocation fails.
AngleBuffer AllocateAngles(std::size_t count) {
  const std::size_t bytes = count * sizeof(double);
  const std::size_t alignment = bytes >= 2 * kHugePageBytes ? kHugePageBytes : 64;
  const std::size_t rounded = (bytes + alignment - 1) / alignment * alignment;
  void* memory = std::aligned_alloc(alignment, rounded);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (memory != nullptr && alignment == kHugePageBytes) {
    (void)madvise(memory, rounded, MADV_HUGEPAGE);  // advice only: failure just means 4 KiB pages
  }
#endif
  return AngleBuffer(static_cast<double*>(memory));
}

// Runs work(0) .. work(count - 1), work(0) on the calling thread. If a thread cannot be
// started, its share runs on the calling thread instead.
template <typename Work>
void RunOnThreads(unsigned count, const Work& work) {
  std::vector<std::thread> workers;
  unsigned started = 1;
  try {
    workers.reserve(count > 0 ? count - 1 : 0);
    for (; started < count; ++started) workers.emplace_back(work, started);
  } catch (const std::system_error&) {
  } catch (const std::bad_alloc&) {
  }
  for (unsigned t = started; t < count; ++t) work(t);
  work(0);
  for (std::thread& worker : workers) worker.join();
}

// [begin, end) of part `part` of `parts` equal parts of [0, size).
std::size_t PartBegin(std::size_t size, unsigned part, unsigned parts) {
  return size / parts * part + size % parts * part / parts;
}

// sum (x[i] - reference) over one integration block.
double BlockSum(const double* x, std::size_t count, double reference) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  std::size_t i = 0;
  for (; i + 4 <= count; i += 4) {
    s0 += x[i] - reference;
    s1 += x[i + 1] - reference;
    s2 += x[i + 2] - reference;
    s3 += x[i + 3] - reference;
  }
  for (; i < count; ++i) s0 += x[i] - reference;
  return (s0 + s1) + (s2 + s3);
}

// theta[i + 1] = start + sum_{j < i + 1, j in the blocks} (x[j] - reference) for the samples of
// integration blocks [first_block, end_block): a running double sum within a block on top of the
// long double chain of the sums of the blocks before it. The chain uses the block sums of pass 1,
// so a thread's part starts exactly where the part before it ends.
void Integrate(const double* x, std::size_t n, std::size_t first_block, std::size_t end_block,
               double reference, long double start, const std::vector<double>& block_sums,
               double* theta) {
  long double base = start;
  for (std::size_t block = first_block; block < end_block; ++block) {
    const std::size_t begin = block * kIntegrationBlock;
    const std::size_t end = std::min(n, begin + kIntegrationBlock);
    const double base_d = static_cast<double>(base);
    double local = 0.0;
    for (std::size_t i = begin; i < end; ++i) {
      local += x[i] - reference;
      theta[i + 1] = base_d + local;
    }
    base += block_sums[block];
  }
}

// sum_{k=0}^{count-1} (theta[k + 2m] - 2 theta[k + m] + theta[k])^2. The body is inlined into
// two builds, one for CPUs with AVX2 and FMA and one for any CPU, picked at run time.
using SecondDifferenceKernel = double (*)(const double*, std::size_t, std::size_t);

#if defined(__GNUC__)
typedef double Lanes4 __attribute__((vector_size(4 * sizeof(double)), aligned(alignof(double))));

[[gnu::always_inline]] inline double SecondDifferenceSum(const double* theta, std::size_t m,
                                                         std::size_t count) {
  const double* a = theta;
  const double* b = theta + m;
  const double* c = theta + 2 * m;
  constexpr std::size_t kAccumulators = 8;  // enough independent sums to hide the add latency
  constexpr std::size_t kStep = 4 * kAccumulators;
  Lanes4 acc[kAccumulators] = {};
  std::size_t k = 0;
  for (; k + kStep <= count; k += kStep) {
#pragma GCC unroll 8  // so that acc[] lives in registers
    for (std::size_t u = 0; u < kAccumulators; ++u) {
      Lanes4 va, vb, vc;
      std::memcpy(&va, a + k + 4 * u, sizeof va);
      std::memcpy(&vb, b + k + 4 * u, sizeof vb);
      std::memcpy(&vc, c + k + 4 * u, sizeof vc);
      const Lanes4 d = (vc + va) - 2.0 * vb;
      acc[u] += d * d;
    }
  }
  double tail = 0.0;
  for (; k < count; ++k) {
    const double d = (c[k] + a[k]) - 2.0 * b[k];
    tail += d * d;
  }
  const Lanes4 total =
      ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
  return tail + ((total[0] + total[1]) + (total[2] + total[3]));
}

double SecondDifferenceSumGeneric(const double* theta, std::size_t m, std::size_t count) {
  return SecondDifferenceSum(theta, m, count);
}

#if defined(__x86_64__)
__attribute__((target("avx2,fma"))) double SecondDifferenceSumAvx2(const double* theta,
                                                                   std::size_t m,
                                                                   std::size_t count) {
  return SecondDifferenceSum(theta, m, count);
}
#endif

SecondDifferenceKernel PickKernel() {
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    return &SecondDifferenceSumAvx2;
  }
#endif
  return &SecondDifferenceSumGeneric;
}
#else
double SecondDifferenceSumPortable(const double* theta, std::size_t m, std::size_t count) {
  double s[4] = {0.0, 0.0, 0.0, 0.0};
  std::size_t k = 0;
  for (; k + 4 <= count; k += 4) {
    for (std::size_t u = 0; u < 4; ++u) {
      const double d = (theta[k + u + 2 * m] + theta[k + u]) - 2.0 * theta[k + u + m];
      s[u] += d * d;
    }
  }
  for (; k < count; ++k) {
    const double d = (theta[k + 2 * m] + theta[k]) - 2.0 * theta[k + m];
    s[0] += d * d;
  }
  return (s[0] + s[1]) + (s[2] + s[3]);
}

SecondDifferenceKernel PickKernel() { return &SecondDifferenceSumPortable; }
#endif

Error BadArgument(std::string where, std::string what) {
  return Error{std::move(where), std::move(what)};
}

// The cluster sizes the options ask for, or the error that says why there are none.
Expected<std::vector<std::size_t>> ChooseClusterSizes(std::size_t n, double fs,
                                                      const AllanOptions& options) {
  const std::size_t longest_possible = n / 2;  // L - 2m >= 1 (one-term points are dropped later)
  const double duration_s = static_cast<double>(n) / fs;
  const std::string recording = std::to_string(n) + " samples (" +
                                format_number("%.6g", duration_s) + " s at " +
                                format_number("%.6g", fs) + " Hz)";
  if (options.spacing == ClusterSpacing::kList) {
    if (options.cluster_times_s.empty()) {
      return BadArgument("cluster_times_s", "is empty; give at least one cluster time");
    }
    std::vector<std::size_t> sizes;
    for (std::size_t i = 0; i < options.cluster_times_s.size(); ++i) {
      const double tau_s = options.cluster_times_s[i];
      const std::string where = "cluster_times_s[" + std::to_string(i) + "]";
      if (!std::isfinite(tau_s))
        return BadArgument(where, "is " + format_number("%.6g", tau_s) + ", not finite");
      const double m = std::round(tau_s * fs);
      if (m < 1.0) {
        return BadArgument(where, "= " + format_number("%.6g", tau_s) +
                                      " s is shorter than one sample period (" +
                                      format_number("%.6g", 1.0 / fs) + " s at " +
                                      format_number("%.6g", fs) + " Hz)");
      }
      if (m > static_cast<double>(longest_possible)) {
        return BadArgument(
            where, "= " + format_number("%.6g", tau_s) + " s needs a recording of at least " +
                       format_number("%.6g", 2.0 * m / fs) + " s (" +
                       format_number("%.6g", 2.0 * m) + " samples); the series has " + recording);
      }
      sizes.push_back(static_cast<std::size_t>(m));
    }
    std::sort(sizes.begin(), sizes.end());
    sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
    return sizes;
  }

  std::size_t longest = longest_possible;
  if (options.max_tau_s.has_value()) {
    const double max_tau_s = *options.max_tau_s;
    if (!std::isfinite(max_tau_s) || max_tau_s <= 0.0) {
      return BadArgument("max_tau_s",
                         "is " + format_number("%.6g", max_tau_s) + "; it must be finite and > 0");
    }
    // Tolerate a product like 0.3 * 10 = 2.9999999999999996 .
    const double m = std::floor(max_tau_s * fs * (1.0 + 1e-12));
    if (m < 1.0) {
      return BadArgument("max_tau_s", "= " + format_number("%.6g", max_tau_s) +
                                          " s is shorter than one sample period (" +
                                          format_number("%.6g", 1.0 / fs) + " s at " +
                                          format_number("%.6g", fs) + " Hz)");
    }
    if (m > static_cast<double>(longest_possible)) {
      return BadArgument("rate_dps", "recording too short: " + recording +
                                         "; the longest cluster time asked for, max_tau_s = " +
                                         format_number("%.6g", max_tau_s) + " s, needs at least " +
                                         format_number("%.6g", 2.0 * m) + " samples (" +
                                         format_number("%.6g", 2.0 * m / fs) + " s)");
    }
    longest = static_cast<std::size_t>(m);
  }
  if (options.spacing == ClusterSpacing::kOctave) return octave_cluster_sizes(longest);
  if (options.points_per_decade < 1) {
    return BadArgument("points_per_decade",
                       "is " + std::to_string(options.points_per_decade) + "; it must be >= 1");
  }
  return log_cluster_sizes(longest, options.points_per_decade);
}

}  // namespace

std::vector<std::size_t> octave_cluster_sizes(std::size_t max_cluster_size) {
  std::vector<std::size_t> sizes;
  for (std::size_t m = 1; m != 0 && m <= max_cluster_size; m *= 2) sizes.push_back(m);
  return sizes;
}

std::vector<std::size_t> log_cluster_sizes(std::size_t max_cluster_size, int points_per_decade) {
  std::vector<std::size_t> sizes;
  if (points_per_decade < 1) return sizes;
  for (int i = 0;; ++i) {
    const double m = std::round(std::pow(10.0, static_cast<double>(i) / points_per_decade));
    if (m > static_cast<double>(max_cluster_size)) break;
    const auto size = static_cast<std::size_t>(m);
    if (sizes.empty() || sizes.back() != size) sizes.push_back(size);
  }
  return sizes;
}

unsigned default_allan_threads() {
  const unsigned hardware = std::thread::hardware_concurrency();
  return std::clamp(hardware, 1u, kMaxUsefulThreads);
}

Expected<AllanCurve> compute_allan_deviation(std::span<const double> rate_dps,
                                             double sample_rate_hz, const AllanOptions& options) {
  const std::size_t n = rate_dps.size();
  if (!std::isfinite(sample_rate_hz) || sample_rate_hz <= 0.0) {
    return BadArgument("sample_rate_hz", "is " + format_number("%.6g", sample_rate_hz) +
                                             "; it must be finite and > 0");
  }
  if (n < 3) {
    return BadArgument("rate_dps", "has " + std::to_string(n) +
                                       " samples; the Allan variance needs at least 3 (two "
                                       "second differences)");
  }
  Expected<std::vector<std::size_t>> chosen = ChooseClusterSizes(n, sample_rate_hz, options);
  if (!chosen.ok()) return chosen.error();
  // A cluster of half the series (N even) has one term: one second difference says nothing about
  // its own spread, so that point is dropped (its tau is still accepted as asked for).
  std::vector<std::size_t>& sizes = chosen.value();
  while (!sizes.empty() && n + 1 - 2 * sizes.back() < 2) sizes.pop_back();

  unsigned threads = options.threads == 0 ? default_allan_threads() : options.threads;
  threads = static_cast<unsigned>(
      std::clamp<std::size_t>(std::min<std::size_t>(threads, n / kMinSamplesPerThread), 1, 64));

  // The integrated rate is taken about a reference near its mean, so that a large bias does not
  // make the angle large (sigma^2 does not depend on the reference). The mean of the first
  // samples is close enough: what matters is that the angle stays far below 1 / epsilon times
  // its second differences.
  const double* x = rate_dps.data();
  const std::size_t head = std::min<std::size_t>(n, kIntegrationBlock * 16);
  long double head_sum = 0.0L;
  for (std::size_t i = 0; i < head; ++i) head_sum += x[i];
  const auto reference = static_cast<double>(head_sum / static_cast<long double>(head));

  // Pass 1: the sum of every integration block about the reference, and of each thread's part
  // (whole blocks); a non-finite sample makes its part's sum non-finite.
  const std::size_t blocks = (n + kIntegrationBlock - 1) / kIntegrationBlock;
  std::vector<double> block_sums(blocks);
  std::vector<long double> part_sums(threads, 0.0L);
  RunOnThreads(threads, [&](unsigned t) {
    long double sum = 0.0L;
    for (std::size_t b = PartBegin(blocks, t, threads); b < PartBegin(blocks, t + 1, threads);
         ++b) {
      const std::size_t begin = b * kIntegrationBlock;
      block_sums[b] =
          BlockSum(x + begin, std::min(n, begin + kIntegrationBlock) - begin, reference);
      sum += block_sums[b];
    }
    part_sums[t] = sum;
  });
  long double total = 0.0L;
  for (long double s : part_sums) total += s;
  if (!std::isfinite(total)) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(x[i])) {
        return BadArgument("rate_dps[" + std::to_string(i) + "]",
                           "is " + format_number("%.6g", x[i]) + "; every sample must be finite");
      }
    }
    return BadArgument("rate_dps", "the sum of the samples overflows");
  }

  // Pass 2: the running angle, in deg/s times sample periods.
  const std::size_t l = n + 1;
  AngleBuffer theta = AllocateAngles(l);
  if (!theta) {
    return BadArgument("rate_dps", "cannot allocate " + std::to_string(l * sizeof(double)) +
                                       " bytes for the integrated angle");
  }
  std::vector<long double> part_start(threads, 0.0L);
  for (unsigned t = 1; t < threads; ++t) part_start[t] = part_start[t - 1] + part_sums[t - 1];
  theta[0] = 0.0;
  RunOnThreads(threads, [&](unsigned t) {
    Integrate(x, n, PartBegin(blocks, t, threads), PartBegin(blocks, t + 1, threads), reference,
              part_start[t], block_sums, theta.get());
  });

  // Pass 3: the sums of squared second differences, the range of k split across threads so
  // that each gets the same number of terms (a long cluster has terms only at small k).
  const SecondDifferenceKernel kernel = PickKernel();
  std::vector<std::size_t> k_split(threads + 1, 0);
  {
    const auto terms_below = [&](std::size_t k) {  // terms of all cluster sizes at indices < k
      std::size_t sum = 0;
      for (std::size_t m : sizes) sum += std::min(k, l - 2 * m);
      return sum;
    };
    const std::size_t k_count = l - 2 * sizes.front();
    const std::size_t all_terms = terms_below(k_count);
    for (unsigned t = 1; t < threads; ++t) {
      const std::size_t wanted = PartBegin(all_terms, t, threads);
      std::size_t lo = k_split[t - 1], hi = k_count;  // smallest k with terms_below(k) >= wanted
      while (lo < hi) {
        const std::size_t mid = lo + (hi - lo) / 2;
        if (terms_below(mid) < wanted) {
          lo = mid + 1;
        } else {
          hi = mid;
        }
      }
      k_split[t] = lo;
    }
    k_split[threads] = k_count;
  }
  std::vector<double> partial(static_cast<std::size_t>(threads) * sizes.size(), 0.0);
  RunOnThreads(threads, [&](unsigned t) {
    const std::size_t k_begin = k_split[t];
    const std::size_t k_end = k_split[t + 1];
    double* sums = partial.data() + static_cast<std::size_t>(t) * sizes.size();
    for (std::size_t block = k_begin; block < k_end; block += kSumBlock) {
      const std::size_t block_end = std::min(k_end, block + kSumBlock);
      for (std::size_t j = 0; j < sizes.size(); ++j) {
        const std::size_t terms = l - 2 * sizes[j];
        if (block >= terms) break;  // sizes ascend: no later one has terms here either
        sums[j] += kernel(theta.get() + block, sizes[j], std::min(block_end, terms) - block);
      }
    }
  });
  theta.reset();

  AllanCurve curve;
  curve.sample_rate_hz = sample_rate_hz;
  curve.sample_count = n;
  curve.points.reserve(sizes.size());
  for (std::size_t j = 0; j < sizes.size(); ++j) {
    double sum = 0.0;
    for (unsigned t = 0; t < threads; ++t) sum += partial[t * sizes.size() + j];
    const std::size_t m = sizes[j];
    const std::size_t terms = l - 2 * m;
    const double md = static_cast<double>(m);
    AllanPoint point;
    point.cluster_size = m;
    point.tau_s = md / sample_rate_hz;
    // theta is in units of (deg/s) * (1/fs), so tau^2 in those units is m^2.
    point.adev_dps = std::sqrt(sum / (2.0 * md * md * static_cast<double>(terms)));
    point.independent_clusters = n / m;
    point.overlapping_terms = terms;
    point.relative_error =
        1.0 / std::sqrt(2.0 * (static_cast<double>(point.independent_clusters) - 1.0));
    curve.points.push_back(point);
  }
  return curve;
}

}  // namespace gyrogate::calib
