// Plateaus of constant rate in one long turntable run (record mode through several rates), for a
// user to confirm as a plan (calib/recording/turntable_plan.hpp). Pure, any thread.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace gyrogate::calib {

struct PlateauOptions {
  double block_s = 0.1;         // the rate is averaged over blocks this long (at least 8 samples)
  double min_duration_s = 2.0;  // shorter runs of steady blocks (ramps, transitions) are dropped
  double min_step_dps = 0.05;   // a change smaller than this never ends a plateau
};

struct Plateau {
  double start_s = 0.0, end_s = 0.0;  // from the first sample's time
  std::size_t samples = 0;
  std::array<std::optional<double>, 3> mean_dps;  // measured raw mean per axis present
};

// Blocks join the current plateau while every axis' block mean stays within
// max(min_step_dps, 5 x the standard error of a block mean) of the plateau's running mean (the
// standard error from the median within-block standard deviation); a block outside starts a new
// one. rate_dps: per axis, empty where absent; all present ones as long as time_s.
[[nodiscard]] std::vector<Plateau> detect_plateaus(
    std::span<const double> time_s, const std::array<std::span<const double>, 3>& rate_dps,
    double sample_rate_hz, const PlateauOptions& options = {});

// The plateaus as a plan file to edit: settle_s, then one [[segment]] per plateau with its time
// range and the measured means as the rates, each marked for the user to replace by the
// turntable's rate.
[[nodiscard]] std::string plateaus_as_plan(const std::vector<Plateau>& plateaus, double settle_s,
                                           const std::string& source);

}  // namespace gyrogate::calib
