// The options train, evaluate and report share: which recordings, which of their rows train and
// which are scored (DataOptions), and the search settings of the methods (TrainingOptions); the
// recordings read and cut into the experiment's conditions (load_data). The command line's
// spelling of each field is in its comment; gyrocal_main.cpp adds the options.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "base/expected.hpp"
#include "calib/evaluation/experiment.hpp"
#include "calib/recording/static_recording.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::calib {

struct DataOptions {
  std::vector<std::string> recordings;        // --recording: PATH or PATH@RATES
  std::vector<std::string> holdouts;          // --holdout: test-only
  std::vector<std::string> calibration_runs;  // --calibration-run: every row trains ours only
  std::optional<double> reference_rate_dps;   // --reference-rate
  std::string reference_axes;                 // --reference x=RATE,y=RATE,z=RATE
  std::size_t train_first = 100;              // --train-first
  std::string train_range, test_range;        // --train-range, --test-range FIRST:END
  ReadingOptions reading;                     // the import options: --columns, units, --from/--to
  std::string plan;  // --plan: a turntable plan applied to each --recording
};

struct TrainingOptions {
  std::uint64_t seed = 1;         // --seed
  std::optional<int> iterations;  // --iterations; default: the paper's 100 (ours v2: its 30)
  std::optional<int> swarm;       // --swarm; default: the paper's 20
  int delay_taps = 8;             // --delay-taps
  int threads = 0;                // --threads

  [[nodiscard]] ExperimentOptions experiment() const;
};

struct LoadedData {
  std::deque<protocol::Recording> recordings;  // stable storage for ConditionInput pointers
  std::vector<ConditionInput> conditions;
};

// Reads every recording (gyrogate's own CSV, or any gyro CSV through the import options), applies
// the constant references and the plan, and sets each condition's training and test rows. Errors
// name the option or the file ("--recording: is required ...", "--train-range 5:3: ...",
// "FILE: has no reference columns: ...").
[[nodiscard]] Expected<LoadedData> load_data(const DataOptions& options);

// --method of train and --model-method of evaluate: improved_elm, elm or ours.
[[nodiscard]] Expected<Method> parse_method(const std::string& name);

}  // namespace gyrogate::calib
