// What `gyrocal simulate` simulates: its scenario options turned into recordings (writing the
// files and streaming the frames: calib/cli/simulate_command.hpp). Scenarios
// (docs/gyrocal.md):
//   paper                 the paper's five recordings (a directory)
//   constant, static      one constant rate on every axis (--rate; static: 0 deg/s)
//   profile               --profile / --profile-x / -y / -z: any rate profile per axis, TOML
//                         values (calib/sim/profile_toml.hpp); --seconds or --samples long
//   plan                  --plan FILE: the segments of a simulation plan
//   (calib/sim/simulation_plan.hpp) calibration           the lab's calibration run
//   (calib/sim/simulation_scenarios.hpp) heldout               every held-out recording (a
//   directory) heldout-sine-1hz ...  one held-out recording
// Reads the plan file; otherwise pure.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/expected.hpp"
#include "calib/sim/simulator.hpp"

namespace gyrogate::calib {

struct SimulateRequest {
  std::string scenario;  // "" = plan with plan_path, profile with a profile option, else paper
  std::string preset = "paper";
  double rate_dps = 0.0;        // constant
  std::size_t samples = 20000;  // constant, static, profile
  double seconds = 0.0;         // > 0: instead of samples
  double sample_rate_hz = kDefaultSampleRateHz;
  std::uint64_t seed = 1;
  // TOML values (calib/sim/profile_toml.hpp); empty = not given.
  std::string profile_all, profile_x, profile_y, profile_z;
  std::string temperature;  // constant, static, profile; empty = the preset's own profile
  std::string plan_path;
  // The preset's nonlinear and environmental terms (calib/sim/gyro_error_model.hpp): "all" (or
  // empty), "none", or names of NonlinearTerm separated by commas: only those kept.
  std::string errors = "all";
};

struct SimulationOutput {
  std::vector<ScenarioRecording> recordings;
  bool is_set = false;   // several recordings, written into a directory (paper, heldout)
  std::string scenario;  // the scenario run (after the defaults)
};

// Errors name the option ("--scenario", "--profile-x:12: --profile-x.frequency_hz",
// "plan.toml:3:1: segment[1].duration_s", ...).
[[nodiscard]] Expected<SimulationOutput> simulate_request(const SimulateRequest& request);

}  // namespace gyrogate::calib
