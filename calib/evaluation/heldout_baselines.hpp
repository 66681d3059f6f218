// The baselines of the held-out table (calib/evaluation/heldout_table.hpp), each tuned on the same
// calibration run as our model (issue 15, point 6: no method wins against a strawman):
//  - improved ELM (the paper's method, one input, L, a, b, c by PSO) and ELM (sigmoid), per axis
//    on the calibration run's rows, one in every `decimation`: the maps are memoryless, so every
//    rate and temperature of the run stays in, only fewer of its noisy repeats (the PSO's cost
//    grows with the rows), with the experiment's settings (calib/evaluation/experiment.hpp);
//  - Kalman: q tuned per axis on the whole calibration run at its own sample rate (the filter
//    has memory; a decimated run would tune it for another rate);
//  - wavelet: db4 soft thresholding with the universal threshold, per recording; it has nothing
//    to tune.
// The paper's own protocol (Table 1) keeps its own tuning: this is for the held-out recordings.
#pragma once

#include <cstddef>
#include <vector>

#include "base/expected.hpp"
#include "calib/evaluation/experiment.hpp"
#include "calib/evaluation/heldout_table.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::calib {

struct BaselineOptions {
  ExperimentOptions experiment;  // PSO seed, iterations, swarm, threads
  std::size_t decimation = 50;   // >= 1: the ELMs train on every decimation-th row
};

// improved ELM, ELM (sigmoid), Kalman, wavelet, in that order, named as to_string(Method).
// Errors: a calibration run without reference, or a failing training (named by method and
// axis).
[[nodiscard]] Expected<std::vector<HeldOutMethod>> tuned_baselines(
    const protocol::Recording& calibration, const BaselineOptions& options);

}  // namespace gyrogate::calib
