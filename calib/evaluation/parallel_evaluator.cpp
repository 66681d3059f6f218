#include "calib/evaluation/parallel_evaluator.hpp"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace gyrogate::calib {

model::training::PsoBatchEvaluator parallel_evaluator(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return [threads](const model::training::PsoObjective& f, std::span<const std::vector<double>> xs,
                   std::span<double> out) {
    std::atomic<std::size_t> next{0};
    const auto work = [&] {
      for (std::size_t i = next++; i < xs.size(); i = next++) out[i] = f(xs[i]);
    };
    const std::size_t helpers = std::min<std::size_t>(static_cast<std::size_t>(threads) - 1,
                                                      xs.size() > 0 ? xs.size() - 1 : 0);
    std::vector<std::jthread> pool;
    pool.reserve(helpers);
    for (std::size_t t = 0; t < helpers; ++t) pool.emplace_back(work);
    work();
  };
}

}  // namespace gyrogate::calib
