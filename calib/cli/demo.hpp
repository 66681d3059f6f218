// `gyrocal demo`: the whole calibration job on simulated data, end to end.
//   1. simulate the paper's turntable runs (0, -1, -20 deg/s at 2 kHz), a moving profile, a
//      calibration sweep, and a 10-minute static run for the Allan analysis;
//   2. train the improved ELM (the paper's preset), the standard ELM and our variant;
//   3. print the paper's Table 1 beside ours, and the Allan coefficients before and after;
//   4. a three-axis gyro (the STIM300 preset): the same turntable runs, our variant trained on
//      x, y and z into one model file, the model the live gateway runs (./run demo);
//   5. held-out dynamics (issue 15): every method tuned on a lab's calibration run of the
//      STIM300 preset, scored on fourteen held-out recordings against the noise floor, with lags;
//   6. write the recordings, the model files, the tables and the HTML report.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>

#include "base/expected.hpp"

namespace gyrogate::calib {

struct DemoOptions {
  std::filesystem::path out_dir = "demo";
  std::uint64_t seed = 1;
  int pso_iterations = 100;  // the paper's
  double static_seconds = 600.0;
  bool report = true;        // needs gnuplot
  bool interactive = false;  // output is a terminal: the progress bar redraws in place
};

struct DemoSummary {
  std::filesystem::path improved_model, ours_model, results_markdown, report_html;
  std::filesystem::path three_axis_model;  // ours v1 for the STIM300 preset: x, y and z
  // Ours v2 for the STIM300 preset (schema 2, trained on its calibration run): the live
  // gateway's model.
  std::filesystem::path live_model;
};

// Progress and tables go to `out`. Errors name the step that failed.
[[nodiscard]] Expected<DemoSummary> run_demo(const DemoOptions& options, std::ostream& out);

}  // namespace gyrogate::calib
