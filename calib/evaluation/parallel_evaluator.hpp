// A particle-swarm batch evaluator that spreads one swarm's evaluations over threads.
#pragma once

#include "model/training/pso.hpp"

namespace gyrogate::calib {

// Evaluates positions on `threads` threads (1: in the calling thread), each position exactly
// once; the values are the same as the serial evaluator's, so results do not depend on the
// thread count. The objective must be safe to call concurrently (the ELM search's is: it only
// reads the training set). threads <= 0 means std::thread::hardware_concurrency().
[[nodiscard]] model::training::PsoBatchEvaluator parallel_evaluator(int threads);

}  // namespace gyrogate::calib
