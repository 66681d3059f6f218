// The gyrocal command line, run as a user would: the real binary, real files, a real pty.
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "calib/evaluation/experiment.hpp"
#include "model/model_file.hpp"
#include "protocol/frame_decoder.hpp"
#include "protocol/frame_presets.hpp"
#include "protocol/recording_csv.hpp"

namespace {

namespace fs = std::filesystem;

struct CommandRun {
  int exit_code;
  std::string output;  // stdout and stderr
};

class GyrocalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(GYROGATE_BINARY_DIR) / "test-output" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }

  CommandRun gyrocal(const std::string& args) const {
    const fs::path log = dir_ / "output.txt";
    const std::string cmd = "cd '" + dir_.string() +
                            "' && '" GYROGATE_BINARY_DIR "/calib/gyrocal' " + args + " > '" +
                            log.string() + "' 2>&1";
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read(log)};
  }

  static std::string read(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static std::size_t lines(const fs::path& p) {
    const std::string t = read(p);
    return static_cast<std::size_t>(std::count(t.begin(), t.end(), '\n'));
  }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
  }

  fs::path dir_;
};

TEST_F(GyrocalCli, SimulateTrainEvaluateAllan) {
  CommandRun r = gyrocal("simulate --scenario paper --seed 4 --out paper");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(lines(dir_ / "paper/rate_0.csv"), 1u + 20100u);
  EXPECT_EQ(lines(dir_ / "paper/rate_m20.csv"), 1u + 2301u);
  EXPECT_EQ(lines(dir_ / "paper/moving.csv"), 1u + 20000u);
  EXPECT_EQ(lines(dir_ / "paper/sweep.csv"), 1u + 10400u);

  r = gyrocal(
      "train --method improved_elm -r paper/rate_0.csv -r paper/rate_m1.csv "
      "-r paper/rate_m20.csv --iterations 5 --out model.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("axis x: improved-elm"), std::string::npos) << r.output;
  auto model = gyrogate::model::parse_axis_model_file(read(dir_ / "model.json"));
  ASSERT_TRUE(model.ok()) << model.error().message();
  ASSERT_EQ(model.value().axes.size(), 2u);
  EXPECT_EQ(model.value().axes[0].training.samples, 300u);
  EXPECT_EQ(model.value().axes[0].training.convergence_mse_dps2.size(), 6u);

  r = gyrocal(
      "evaluate -r paper/rate_0.csv -r paper/rate_m1.csv -r paper/rate_m20.csv "
      "--holdout paper/moving.csv --calibration-run paper/sweep.csv --iterations 3 "
      "--format csv --out table.csv --save-model ours.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(lines(dir_ / "table.csv"), 1u + 2 * 4 * 6);
  EXPECT_NE(read(dir_ / "table.csv").find("x,moving,20000,ours,"), std::string::npos);
  auto ours = gyrogate::model::parse_axis_model_file(read(dir_ / "ours.json"));
  ASSERT_TRUE(ours.ok());
  EXPECT_EQ(ours.value().axes[0].elm->layout.delay_taps, 8);

  r = gyrocal("simulate --scenario static --seconds 20 --seed 5 --out still.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = gyrocal("allan -r still.csv --model model.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("| N [deg/sqrt(h)] |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("X before"), std::string::npos);

  // The two-axis model on a three-axis recording: z passes raw with a warning, as the gateway
  // publishes it (not a refusal), for allan and for bias.
  r = gyrocal("simulate --scenario static --preset stim300 --seconds 20 --seed 5 --out xyz.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* verb : {"allan", "bias"}) {
    r = gyrocal(std::string(verb) + " -r xyz.csv --model model.json");
    ASSERT_EQ(r.exit_code, 0) << verb << ": " << r.output;
    EXPECT_NE(r.output.find("gyrocal: warning: model file model.json has no model for axis z: z "
                            "is analysed uncompensated (after = before), as the gateway "
                            "publishes it"),
              std::string::npos)
        << verb << ": " << r.output;
    EXPECT_EQ(r.output.find("has no model for axis x"), std::string::npos) << r.output;
  }
}

// Issue 15's simulator from the command line: a plan file, profiles per axis, the calibration
// scenario and the held-out set, each recording with its floor columns; errors name the place.
TEST_F(GyrocalCli, SimulatePlanProfilesCalibrationAndHeldOut) {
  write(
      "plan.toml",
      "[[segment]]\nduration_s = 0.5\nx = { kind = \"sine\", amplitude_dps = 50.0, "
      "frequency_hz = 2.0 }\ntemperature_degC = 40.0\n"
      "[[segment]]\nduration_s = 0.25\ny = -20.0\n"
      "temperature = { kind = \"ramp\", from_degC = 5.0, to_degC = 45.0, degC_per_min = 60.0 }\n");
  CommandRun r = gyrocal("simulate --plan plan.toml --preset mpu6000 --seed 3 --out run.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir_ / "run.csv");
  auto run = gyrogate::protocol::read_recording(in, "run.csv");
  ASSERT_TRUE(run.ok()) << run.error().message();
  ASSERT_EQ(run.value().size(), 1500u);
  EXPECT_TRUE(run.value().has_floor);
  EXPECT_EQ(run.value().temp_degC[999], 40.0);
  EXPECT_EQ(run.value().ref_y_dps[1000], -20.0);
  EXPECT_EQ(run.value().temp_degC[1000], 5.0);

  r = gyrocal(
      "simulate --preset stim300 --profile-x '{kind = \"ramp\", start_dps = -10, end_dps = 10, "
      "duration_s = 1}' --profile-z 7.5 --seconds 1 --out profile.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream pin(dir_ / "profile.csv");
  auto profile = gyrogate::protocol::read_recording(pin, "profile.csv");
  ASSERT_TRUE(profile.ok());
  EXPECT_DOUBLE_EQ(profile.value().ref_x_dps[1000], 0.0);
  EXPECT_EQ(profile.value().ref_z_dps[1], 7.5);

  r = gyrocal("simulate --scenario calibration --preset stim300 --rate-hz 1000 --out cal.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(lines(dir_ / "cal.csv"), 1u + 151300u);
  r = gyrocal("simulate --scenario heldout --preset mpu6000 --seed 7 --out heldout");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* name :
       {"heldout-sine-1hz", "heldout-sine-10hz", "heldout-steps", "heldout-chirp", "heldout-ramp",
        "heldout-one-axis", "heldout-two-axes", "heldout-outside-range", "heldout-thermal-ramp",
        "heldout-shocks", "heldout-vibration-60hz", "heldout-vibration-120hz",
        "heldout-vibration-200hz", "heldout-broadband"}) {
    EXPECT_TRUE(fs::exists(dir_ / "heldout" / (std::string(name) + ".csv"))) << name;
  }
  r = gyrocal("simulate --scenario heldout-sine-10hz --preset mpu6000 --seed 7 --out one.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read(dir_ / "one.csv"), read(dir_ / "heldout/heldout-sine-10hz.csv"));

  write("bad.toml", "[[segment]]\nduration_s = 1\nx = { kind = \"sine\", amplitude_dps = 1 }\n");
  r = gyrocal("simulate --plan bad.toml --out bad.csv");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("bad.toml:3:5: segment[1].x.frequency_hz: is missing"), std::string::npos)
      << r.output;
  r = gyrocal(
      "simulate --profile-y '{kind = \"sine\", amplitude_dps = 1, frequency_hz = 1, "
      "phase = 2}' --out bad.csv");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--profile-y:62: --profile-y.phase: unknown key (known here: kind, "
                          "amplitude_dps, frequency_hz, offset_dps, phase_rad)"),
            std::string::npos)
      << r.output;
  // evaluate's JSON: the floor of each scored recording and each method's MSE over it.
  r = gyrocal("simulate --scenario paper --seed 4 --out paper");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = gyrocal(
      "evaluate -r paper/rate_0.csv -r paper/rate_m1.csv -r paper/rate_m20.csv "
      "--holdout paper/moving.csv --iterations 2 --swarm 4 --format json --out table.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json table = nlohmann::json::parse(read(dir_ / "table.json"));
  const nlohmann::json& x = table["axes"]["x"];
  // The paper preset's floor is its white noise, 2.4e-3 deg/s per sample.
  const double floor = x["floor_mse_dps2"]["moving"].get<double>();
  EXPECT_NEAR(floor, 2.4e-3 * 2.4e-3, 0.1 * 2.4e-3 * 2.4e-3);
  EXPECT_NEAR(x["raw"]["moving"]["mse_over_floor"].get<double>(),
              x["raw"]["moving"]["mse_dps2"].get<double>() / floor, 1e-9);
  EXPECT_GT(x["raw"]["rate_m20"]["mse_over_floor"].get<double>(), 1000.0);  // -0.72 deg/s

  r = gyrocal("simulate --scenario heldout-sine-3hz --out bad.csv");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("heldout-thermal-ramp"), std::string::npos) << r.output;
}

// A three-axis gyro (the STIM300 preset): simulate writes three-axis recordings, train writes a
// model for x, y and z into one file, evaluate scores z as well; the z model compensates z.
TEST_F(GyrocalCli, ThreeAxisSimulateTrainEvaluate) {
  CommandRun r = gyrocal("simulate --scenario paper --preset stim300 --seed 4 --out xyz");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string header = read(dir_ / "xyz/rate_m20.csv").substr(0, 200);
  // The STIM300 has an accelerometer: the acc columns after the temperature.
  EXPECT_EQ(header.substr(0, header.find('\n')),
            gyrogate::protocol::recording_header(true, true, true, true));

  r = gyrocal(
      "train --method improved_elm -r xyz/rate_0.csv -r xyz/rate_m1.csv -r xyz/rate_m20.csv "
      "--iterations 3 --out model.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("axis z: improved-elm"), std::string::npos) << r.output;
  auto model = gyrogate::model::parse_axis_model_file(read(dir_ / "model.json"));
  ASSERT_TRUE(model.ok()) << model.error().message();
  ASSERT_EQ(model.value().axes.size(), 3u);
  EXPECT_EQ(model.value().axes[2].axis, "z");
  ASSERT_NE(model.value().find("z"), nullptr);
  EXPECT_EQ(model.value().find("z")->training.samples, 300u);

  // The z model, applied to the -20 deg/s test rows, is far closer to the turntable than raw z.
  std::ifstream csv(dir_ / "xyz/rate_m20.csv");
  auto rec = gyrogate::protocol::read_recording(csv, "rate_m20.csv");
  ASSERT_TRUE(rec.ok()) << rec.error().message();
  ASSERT_TRUE(rec.value().has_z);
  const std::vector<double> compensated = gyrogate::calib::compensate_series(
      *model.value().find("z"), rec.value().raw_z_dps, rec.value().temp_degC);
  double raw_error = 0.0, compensated_error = 0.0;
  for (std::size_t i = 100; i < rec.value().size(); ++i) {
    raw_error += std::abs(rec.value().raw_z_dps[i] - rec.value().ref_z_dps[i]);
    compensated_error += std::abs(compensated[i] - rec.value().ref_z_dps[i]);
  }
  EXPECT_LT(compensated_error, 0.5 * raw_error);

  r = gyrocal(
      "evaluate -r xyz/rate_0.csv -r xyz/rate_m1.csv -r xyz/rate_m20.csv "
      "--holdout xyz/moving.csv --calibration-run xyz/sweep.csv --iterations 3 "
      "--format csv --out table.csv --save-model ours.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(lines(dir_ / "table.csv"), 1u + 3 * 4 * 6);
  EXPECT_NE(read(dir_ / "table.csv").find("z,moving,20000,ours,"), std::string::npos);
  EXPECT_NE(read(dir_ / "table.csv").find("z,rate_m20,2201,raw,"), std::string::npos);
  auto ours = gyrogate::model::parse_axis_model_file(read(dir_ / "ours.json"));
  ASSERT_TRUE(ours.ok()) << ours.error().message();
  ASSERT_EQ(ours.value().axes.size(), 3u);
  EXPECT_EQ(ours.value().axes[2].axis, "z");

  r = gyrocal("evaluate -r xyz/rate_m20.csv --iterations 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Axis z: MAE [deg/s] and MSE"), std::string::npos) << r.output;

  // Two-axis and three-axis recordings do not mix.
  r = gyrocal("simulate --scenario constant --rate -1 --samples 300 --out xy.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = gyrocal("train -r xyz/rate_m20.csv -r xy.csv --iterations 2 --out mixed.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("xy.csv: has 2 axes, the first recording 3: all recordings need the "
                          "same axes"),
            std::string::npos)
      << r.output;
}

// Without --method, train makes ours v2: one schema-2 model for the gyro. On the paper's three
// constant rates it says (and its file says) that it has seen no motion; with the sweep it has.
// evaluate --model scores it per axis, in and out of its envelope apart.
TEST_F(GyrocalCli, TrainWithoutMethodTrainsOursV2) {
  // The linear gyro (--errors none: without the acceleration and thermal terms of issue 27,
  // which the paper's rest-and-constant-rate recordings do not excite apart): the figures below
  // are those of the linear stage.
  CommandRun r =
      gyrocal("simulate --scenario paper --preset mpu6000 --seed 4 --errors none --out xyz");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string rates = "-r xyz/rate_0.csv -r xyz/rate_m1.csv -r xyz/rate_m20.csv ";
  r = gyrocal("train " + rates + "--out constant.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("ours v2, 3 axes, 300 training samples"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("warning: the training recordings hold only constant rates"),
            std::string::npos)
      << r.output;
  auto constant = gyrogate::model::parse_gyro_model_file(read(dir_ / "constant.json"));
  ASSERT_TRUE(constant.ok()) << constant.error().message();
  EXPECT_TRUE(constant.value().trained_only_on_constant_rates);
  EXPECT_EQ(constant.value().training.method, "ours-v2");
  EXPECT_EQ(constant.value().axis_names.size(), 3u);

  r = gyrocal("train " + rates + "--calibration-run xyz/sweep.csv --iterations 5 --out v2.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
  auto v2 = gyrogate::model::parse_gyro_model_file(read(dir_ / "v2.json"));
  ASSERT_TRUE(v2.ok()) << v2.error().message();
  EXPECT_FALSE(v2.value().trained_only_on_constant_rates);
  EXPECT_EQ(v2.value().training.samples, 300u + 10400u);

  // The moving profile stays within the sweep's rates: every sample inside the envelope, and
  // ours below half of raw on every axis (the MPU-6000's bias and scale errors; the paper's runs
  // turn the axes together, so its 1 % couplings stay, and the sensor's lag: 1.2 to 1.9 times
  // the floor).
  r = gyrocal("evaluate --model v2.json --holdout xyz/moving.csv --format json --out v2eval.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(read(dir_ / "v2eval.json"));
  EXPECT_EQ(j["schema_version"], 2);
  ASSERT_EQ(j["recordings"].size(), 1u);
  EXPECT_EQ(j["recordings"][0]["name"], "moving");
  ASSERT_EQ(j["recordings"][0]["axes"].size(), 3u);
  for (const auto& axis : j["recordings"][0]["axes"]) {
    EXPECT_EQ(axis["samples"], 20000);
    EXPECT_EQ(axis["in_envelope"]["samples"], 20000) << axis;
    EXPECT_EQ(axis["out_of_envelope"]["samples"], 0);
    EXPECT_LT(axis["model_mse_dps2"].get<double>(), 0.5 * axis["raw_mse_dps2"].get<double>())
        << axis;
    // The simulator's floor columns give the floor and each MSE over it.
    EXPECT_NEAR(axis["floor_mse_dps2"].get<double>(), 0.05, 0.005) << axis;
    EXPECT_LT(axis["model_mse_over_floor"].get<double>(), 2.5) << axis;
    EXPECT_GT(axis["raw_mse_over_floor"].get<double>(), axis["model_mse_over_floor"].get<double>());
  }
  // A window of the holdout (--from/--to, the import path) keeps the reference and the floor:
  // the floor is the mean square of the floor column over the rows kept (2 <= t <= 6 s).
  r = gyrocal(
      "evaluate --model v2.json --holdout xyz/moving.csv --from 2 --to 6 --format json "
      "--out window.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto w = nlohmann::json::parse(read(dir_ / "window.json"));
  ASSERT_EQ(w["recordings"].size(), 1u);
  std::ifstream moving_in(dir_ / "xyz/moving.csv");
  auto moving = gyrogate::protocol::read_recording(moving_in, "moving.csv");
  ASSERT_TRUE(moving.ok());
  ASSERT_EQ(w["recordings"][0]["axes"].size(), 3u);
  for (std::size_t a = 0; a < 3; ++a) {
    const auto& axis = w["recordings"][0]["axes"][a];
    double sum = 0.0;
    std::size_t kept = 0;
    const std::vector<double>& floor = a == 0   ? moving.value().floor_x_dps
                                       : a == 1 ? moving.value().floor_y_dps
                                                : moving.value().floor_z_dps;
    for (std::size_t i = 0; i < moving.value().size(); ++i) {
      const double t = moving.value().time_s[i] - moving.value().time_s[0];
      if (t < 2.0 || t > 6.0) continue;
      sum += floor[i] * floor[i];
      ++kept;
    }
    EXPECT_NEAR(static_cast<double>(kept), 8001.0, 1.0);
    EXPECT_EQ(axis["samples"].get<std::size_t>(), kept) << axis;
    ASSERT_TRUE(axis.contains("floor_mse_dps2")) << axis;
    ASSERT_TRUE(axis.contains("model_mse_over_floor")) << axis;
    ASSERT_TRUE(axis.contains("raw_mse_over_floor")) << axis;
    const double floor_mse = axis["floor_mse_dps2"].get<double>();
    EXPECT_NEAR(floor_mse, sum / static_cast<double>(kept), 1e-9 * floor_mse) << axis;
    EXPECT_NEAR(axis["model_mse_over_floor"].get<double>(),
                axis["model_mse_dps2"].get<double>() / floor_mse, 1e-9)
        << axis;
    EXPECT_NEAR(axis["raw_mse_over_floor"].get<double>(),
                axis["raw_mse_dps2"].get<double>() / floor_mse, 1e-9)
        << axis;
    EXPECT_GT(axis["raw_mse_dps2"].get<double>(), axis["model_mse_dps2"].get<double>()) << axis;
  }
  // +40 deg/s on every axis is beyond every rate trained: each sample is outside the envelope,
  // counted apart, and corrected by the linear stage alone, better than raw.
  r = gyrocal(
      "simulate --scenario constant --preset mpu6000 --rate 40 --samples 4000 --seed 9 "
      "--errors none --out fast.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = gyrocal("evaluate --model v2.json --holdout fast.csv --format json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto fast = nlohmann::json::parse(r.output);
  for (const auto& axis : fast["recordings"][0]["axes"]) {
    EXPECT_EQ(axis["out_of_envelope"]["samples"], 4000) << axis;
    EXPECT_EQ(axis["in_envelope"]["samples"], 0) << axis;
    EXPECT_LT(axis["out_of_envelope"]["model_mse_dps2"].get<double>(),
              axis["out_of_envelope"]["raw_mse_dps2"].get<double>())
        << axis;
  }
  // bias and allan take the schema-2 file too: the MPU-6000's 0.8 deg/s bias is gone after it.
  r = gyrocal(
      "simulate --scenario static --preset mpu6000 --seconds 20 --seed 11 --errors none "
      "--out still.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto bias_of = [](const std::string& out, const std::string& axis) {
    const std::size_t at = out.find("# " + axis + ": bias ");
    return at == std::string::npos ? 1e9 : std::stod(out.substr(at + axis.size() + 9));
  };
  r = gyrocal("bias -r still.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string raw_bias = r.output;
  r = gyrocal("bias -r still.csv --model v2.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("after --model's compensation"), std::string::npos) << r.output;
  for (const char* axis : {"x", "y", "z"}) {
    EXPECT_GT(std::abs(bias_of(raw_bias, axis)), 0.3) << raw_bias;
    EXPECT_LT(std::abs(bias_of(r.output, axis)), 0.05) << r.output;
  }
  r = gyrocal("allan -r still.csv --model v2.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("## Table 3: before and after\n\n"), std::string::npos) << r.output;
  // A schema-1 file: no envelope, every sample counts as inside.
  r = gyrocal("train --method improved_elm " + rates + "--iterations 2 --out v1.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = gyrocal("evaluate --model v1.json -r xyz/rate_m20.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("| rate_m20 | z | 2201 |"), std::string::npos) << r.output;
  // Errors: an unknown method, a format evaluate --model does not write.
  r = gyrocal("train --method paper " + rates + "--out m.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--method: unknown method 'paper' (known: ours, ours_v1, "
                          "improved_elm, elm)"),
            std::string::npos)
      << r.output;
  r = gyrocal("evaluate --model v2.json --holdout xyz/moving.csv --format csv");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--format: with --model: markdown or json"), std::string::npos)
      << r.output;
}

TEST_F(GyrocalCli, ConstantRateRecordingWithoutReferenceColumns) {
  write("run.csv",
        "time_s,raw_x_dps,raw_y_dps,temp_degc\n"
        "0,-20.5,-20.4,25\n0.0005,-20.6,-20.3,25\n0.001,-20.4,-20.5,25\n0.0015,-20.5,-20.4,25\n"
        "0.002,-20.6,-20.5,25\n0.0025,-20.5,-20.4,25\n");
  CommandRun r = gyrocal("train -r run.csv --train-first 6 --iterations 2 --out m.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("has no reference columns: give PATH@RATE, PATH@x=RATE,y=RATE,z=RATE"),
            std::string::npos)
      << r.output;
  r = gyrocal("train -r run.csv@-20 --train-first 6 --iterations 2 --out m.json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = gyrocal("train -r run.csv --reference-rate -20 --train-first 6 --iterations 2 --out m.json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // A three-axis recording of the gateway (no reference): the rate is z's reference too.
  write("xyz.csv",
        "time_s,raw_x_dps,raw_y_dps,raw_z_dps,temp_degc\n"
        "0,-20.5,-20.4,-19.5,25\n0.0005,-20.6,-20.3,-19.6,25\n0.001,-20.4,-20.5,-19.4,25\n"
        "0.0015,-20.5,-20.4,-19.5,25\n0.002,-20.6,-20.5,-19.6,25\n0.0025,-20.5,-20.4,-19.4,25\n");
  r = gyrocal(
      "train --method improved_elm -r xyz.csv@-20 --train-first 6 --iterations 2 --out xyz.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto xyz = gyrogate::model::parse_axis_model_file(read(dir_ / "xyz.json"));
  ASSERT_TRUE(xyz.ok()) << xyz.error().message();
  ASSERT_EQ(xyz.value().axes.size(), 3u);
  EXPECT_EQ(xyz.value().axes[2].training.samples, 6u);
  // The z model maps about -19.5 to about -20: it was trained on the reference -20.
  const std::vector<double> raw_z = {-19.5, -19.5, -19.5, -19.5};
  const std::vector<double> temp(raw_z.size(), 25.0);
  const std::vector<double> z =
      gyrogate::calib::compensate_series(xyz.value().axes[2], raw_z, temp);
  EXPECT_NEAR(z.back(), -20.0, 0.2);
  r = gyrocal("train -r run.csv@fast --out m.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("expected PATH@RATE"), std::string::npos) << r.output;
  // Per axis, on the path or as an option; an axis without a rate is named.
  r = gyrocal("train -r run.csv@x=-20,y=-20.1 --train-first 6 --iterations 2 --out m.json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = gyrocal(
      "train -r run.csv --reference x=-20,y=-20 --train-first 6 --iterations 2 --out m.json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = gyrocal("train -r run.csv@x=-20 --out m.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("run.csv: has axis y but the reference gives it no rate"),
            std::string::npos)
      << r.output;
  r = gyrocal("train -r run.csv@x=-20,w=3 --out m.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("'w=3' is not AXIS=RATE"), std::string::npos) << r.output;
  // '@' in a path that exists is part of the path.
  fs::copy_file(dir_ / "run.csv", dir_ / "lab@2.csv");
  r = gyrocal("train -r lab@2.csv@-20 --train-first 6 --iterations 2 --out m.json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = gyrocal(
      "train -r lab@2.csv --reference-rate -20 --train-first 6 --iterations 2 --out m.json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(GyrocalCli, BadInputGetsAClearError) {
  write("bad.csv",
        "time_s,raw_x_dps,raw_y_dps,temp_degc,ref_x_dps,ref_y_dps\n"
        "0,1,1,25,0,0\n0.0005,nan,1,25,0,0\n");
  CommandRun r = gyrocal("train -r bad.csv --out m.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("bad.csv:3:2 (raw_x_dps)"), std::string::npos) << r.output;

  write("short.csv", "time_s,raw_x_dps\n0,1\n");
  r = gyrocal("allan -r short.csv");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("short.csv:1"), std::string::npos) << r.output;

  r = gyrocal("simulate --scenario constant --preset navigation-grade --out x.csv");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("known: paper, stim300, mpu6000"), std::string::npos) << r.output;

  r = gyrocal("simulate --scenario static --samples 2000 --out still.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = gyrocal("allan -r still.csv --max-tau 100");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("2000"), std::string::npos) << r.output;

  r = gyrocal("train -r missing.csv --out m.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("missing.csv: cannot be opened for reading"), std::string::npos)
      << r.output;
  r = gyrocal("evaluate -r still.csv --format xml");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("unknown format 'xml'"), std::string::npos) << r.output;
}

// gyrocal allan and bias on a CSV of another tool: the column mapping, the JSON on stdout alone,
// the curve as CSV, one axis, '@' in a path, gaps and motion refused with the time and the rule.
TEST_F(GyrocalCli, AllanAndBiasReadAnyGyroCsv) {
  std::string text = "Time (s),Gyroscope X (deg/s),Accelerometer X (g)\n";
  char line[128];
  std::uint64_t state = 88172645463325252ULL;  // xorshift: uniform noise, our own numbers
  auto noise = [&] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5;
  };
  for (int i = 0; i < 4000; ++i) {
    std::snprintf(line, sizeof line, "%.5f,%.6f,1.0\n", i * 0.01 + 0.0001 * noise(),
                  0.25 + 0.1 * noise());
    text += line;
  }
  write("run@lab.csv", text);
  const std::string map = " --columns 'time=Time (s),x=Gyroscope X (deg/s)'";
  // stdout alone into out.json (the fixture's gyrocal() mixes in stderr).
  const std::string json_cmd = "cd '" + dir_.string() +
                               "' && '" GYROGATE_BINARY_DIR "/calib/gyrocal' allan -r run@lab.csv" +
                               map + " --format json > out.json 2> err.txt";
  ASSERT_EQ(std::system(json_cmd.c_str()), 0) << read(dir_ / "err.txt");
  const std::string json = read(dir_ / "out.json");
  ASSERT_FALSE(json.empty());
  EXPECT_EQ(json.front(), '{') << json.substr(0, 200);
  EXPECT_NE(json.find("\"adev_low_dps\""), std::string::npos);
  EXPECT_NE(json.find("\"sample_rate_hz\": 100."), std::string::npos) << json.substr(0, 600);
  EXPECT_NE(read(dir_ / "err.txt").find("at 100"), std::string::npos);  // said on stderr

  CommandRun r = gyrocal("allan -r run@lab.csv" + map + " --format csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("axis,series,tau_s,cluster_size,adev_dps,adev_low_dps"),
            std::string::npos);
  EXPECT_NE(r.output.find("\nx,raw,0.01"), std::string::npos) << r.output;

  r = gyrocal("bias -r run@lab.csv" + map);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("bias_trim_x_dps = 0.25"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("holding 10 (bias_trim_x_dps) = 25"), std::string::npos) << r.output;

  // A 5 s hole after t = 20 s: refused with its time, or split.
  std::string gap = "Time (s),Gyroscope X (deg/s)\n";
  for (int i = 0; i < 4000; ++i) {
    std::snprintf(line, sizeof line, "%.2f,%.6f\n", i * 0.01 + (i >= 2000 ? 5.0 : 0.0),
                  0.1 * noise());
    gap += line;
  }
  write("gap.csv", gap);
  const std::string gap_map = " --columns 'time=Time (s),x=Gyroscope X (deg/s)'";
  r = gyrocal("allan -r gap.csv" + gap_map);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("gap.csv: gap at t = 25 s (line 2002)"), std::string::npos) << r.output;
  r = gyrocal("allan -r gap.csv" + gap_map + " --gaps split");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("analysed the longest part without a gap"), std::string::npos);

  // A step of 1 deg/s: not static.
  std::string moving = "t,g\n";
  for (int i = 0; i < 4000; ++i) {
    std::snprintf(line, sizeof line, "%.2f,%.6f\n", i * 0.01,
                  (i > 2000 ? 1.0 : 0.0) + 0.1 * noise());
    moving += line;
  }
  write("moving.csv", moving);
  r = gyrocal("allan -r moving.csv --columns time=t,x=#2");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("moving.csv: axis x is not static"), std::string::npos) << r.output;
  r = gyrocal("allan -r moving.csv --columns time=t,x=#2 --allow-motion");
  EXPECT_EQ(r.exit_code, 0) << r.output;

  // Few samples: the curve and the fit, the slope method not available.
  write("tiny.csv", "t,g\n0,0.1\n0.1,0.3\n0.2,0.2\n0.3,0.25\n0.4,0.1\n0.5,0.2\n0.6,0.3\n");
  r = gyrocal("allan -r tiny.csv --columns time=t,x=g");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("slope method: not available"), std::string::npos) << r.output;

  r = gyrocal("allan -r run@lab.csv" + map + " --rate-unit furlong/s");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--rate-unit: unknown unit 'furlong/s'"), std::string::npos);
  r = gyrocal("allan -r run@lab.csv --columns 'time=Time (s),x=Gyro'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("run@lab.csv:1: no column 'Gyro' for x"), std::string::npos) << r.output;
  for (const char* bad : {"0", "-5", "nan"}) {
    r = gyrocal("allan -r run@lab.csv" + map + " --max-tau " + bad);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.output.find("--max-tau: is"), std::string::npos) << r.output;
  }
  // The same reading options on train: the mapping is read, and what training lacks is named.
  r = gyrocal("train -r run@lab.csv" + map + " --reference-rate 0 --out m.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("run@lab.csv: training needs the x and y rates"), std::string::npos)
      << r.output;
  r = gyrocal("allan -r run@lab.csv" + map + " --format xml");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("unknown format 'xml' (known: markdown, csv, json)"), std::string::npos);
}

// One record-mode style run through 0, -20 and +10 deg/s with 1 s ramps between: the plateaus
// found and printed as a plan; the plan (rates set to the turntable's) cuts the run for training.
TEST_F(GyrocalCli, PlateausOfOneLongRunAndAPlanThatCutsIt) {
  std::string text = "time_s,raw_x_dps,raw_y_dps,temp_degc\n";
  char line[160];
  std::uint64_t state = 2463534242ULL;
  auto noise = [&] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5;
  };
  auto rate_at = [](double t) {  // 0 until 10 s, ramp to -20 by 11 s, -20 until 20 s, ...
    if (t < 10.0) return 0.0;
    if (t < 11.0) return -20.0 * (t - 10.0);
    if (t < 20.0) return -20.0;
    if (t < 21.0) return -20.0 + 30.0 * (t - 20.0);
    return 10.0;
  };
  for (int i = 0; i < 3000; ++i) {
    const double t = i * 0.01;
    const double w = rate_at(t);
    std::snprintf(line, sizeof line, "%.2f,%.6f,%.6f,25\n", t, 1.03 * w + 0.2 + 0.05 * noise(),
                  0.98 * w - 0.1 + 0.05 * noise());
    text += line;
  }
  write("run.csv", text);
  CommandRun r = gyrocal("plateaus -r run.csv --settle 0.5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Plateaus detected in run.csv: 3."), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("start_s = 0.000"), std::string::npos) << r.output;
  const std::size_t at = r.output.find("plateau 11.000 .. 19.990 s: x ");
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_NEAR(std::stod(r.output.substr(at + 30)), 1.03 * -20.0 + 0.2, 0.01) << r.output;
  EXPECT_NE(r.output.find("plateau 21."), std::string::npos) << r.output;

  write("plan.toml",
        "settle_s = 0.5\n"
        "[[segment]]\nstart_s = 0\nend_s = 9.9\nx_dps = 0\ny_dps = 0\n"
        "[[segment]]\nstart_s = 11\nend_s = 19.9\nx_dps = -20\ny_dps = -20\n"
        "[[segment]]\nstart_s = 21\nend_s = 29.99\nx_dps = 10\ny_dps = 10\n");
  r = gyrocal("evaluate -r run.csv --plan plan.toml --train-first 300 --iterations 2 --format csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("run_seg2_x-20_y-20"), std::string::npos) << r.output;

  write("bad.toml", "[[segment]]\nstart_s = 5\nend_s = 4\nx_dps = 0\ny_dps = 0\n");
  r = gyrocal("train -r run.csv --plan bad.toml --out m.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("bad.toml: segment[1].end_s: = 4 s must be after"), std::string::npos)
      << r.output;
  write("noy.toml", "[[segment]]\nstart_s = 0\nend_s = 4\nx_dps = 0\n");
  r = gyrocal("train -r run.csv --plan noy.toml --out m.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("segment 1 (0 .. 4 s): gives no rate for axis y"), std::string::npos)
      << r.output;
}

// gyrocal streams into a pty it creates; a reader opens the link and decodes every frame.
// Opens the pty `link` that gyrocal streams into and decodes what it sends until gyrocal closes
// it (after everything was read), a minute at most between two reads.
void read_until_hangup(const std::string& link, gyrogate::protocol::FrameDecoder& decoder,
                       std::vector<gyrogate::protocol::GyroSample>& samples) {
  const int fd = ::open(link.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  EXPECT_GE(fd, 0) << link << ": " << std::strerror(errno);
  if (fd < 0) return;
  std::array<std::uint8_t, 4096> buffer{};
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 60'000) == 0) {
      ADD_FAILURE() << "no hangup";
      break;
    }
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n > 0) {
      decoder.feed(std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)),
                   [&](const gyrogate::protocol::GyroSample& s) { samples.push_back(s); });
    } else if ((p.revents & POLLHUP) != 0) {
      break;
    }
  }
  ::close(fd);
}

TEST_F(GyrocalCli, SimulateStreamsIntoAPty) {
  const std::string link = (dir_ / "gyro").string();
  const std::string err = (dir_ / "stderr.txt").string();
  // --reader-timeout only so that a broken test cannot leave gyrocal waiting for ever.
  const std::string cmd = "cd '" + dir_.string() +
                          "' && '" GYROGATE_BINARY_DIR
                          "/calib/gyrocal' simulate --scenario constant --rate -20 --samples 500 "
                          "--seed 3 --out rec.csv --pty '" +
                          link + "' --format stim300_rate --reader-timeout 60 2> '" + err + "'";
  FILE* out = ::popen(cmd.c_str(), "r");
  ASSERT_NE(out, nullptr);
  std::string announced;
  std::array<char, 512> line{};
  while (std::fgets(line.data(), line.size(), out) != nullptr) {
    announced = line.data();
    if (announced.rfind("gyrocal: streaming on ", 0) == 0) break;
  }
  EXPECT_EQ(announced.rfind("gyrocal: streaming on " + link + " (/dev/pts/", 0), 0u) << announced;

  gyrogate::protocol::FrameDecoder decoder(gyrogate::protocol::stim300_rate_layout());
  std::vector<gyrogate::protocol::GyroSample> samples;
  read_until_hangup(link, decoder, samples);
  const int status = ::pclose(out);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read(err);
  EXPECT_NE(read(err).find("gyrocal: streamed 500 frames (9000 bytes) in "), std::string::npos)
      << read(err);
  EXPECT_FALSE(fs::exists(fs::symlink_status(link))) << "the link is removed at exit";

  EXPECT_EQ(decoder.counters().good_frames, 500u);
  EXPECT_EQ(decoder.counters().lost_frames, 0u);
  EXPECT_EQ(decoder.counters().damaged_frames(), 0u);
  EXPECT_EQ(decoder.counters().bytes_skipped, 0u);
  std::ifstream csv(dir_ / "rec.csv");
  auto rec = gyrogate::protocol::read_recording(csv, "rec.csv");
  ASSERT_TRUE(rec.ok()) << rec.error().message();
  ASSERT_EQ(samples.size(), rec.value().size());
  const double lsb = gyrogate::protocol::kStim300RateScaleDpsPerLsb;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].counter, i % 256) << i;
    EXPECT_EQ(samples[i].rate_x_dps, std::nearbyint(rec.value().raw_x_dps[i] / lsb) * lsb) << i;
    EXPECT_EQ(samples[i].rate_y_dps, std::nearbyint(rec.value().raw_y_dps[i] / lsb) * lsb) << i;
  }
}

// The simulator sends the STIM300's other datagrams too (here 0xA7, with temperatures), so the
// live path can be tried with them: every frame decodes with its preset, all six status bytes
// OK, the temperature (the gyro temperatures' mean) as recorded.
TEST_F(GyrocalCli, SimulateStreamsStim300DatagramA7IntoAPty) {
  const std::string link = (dir_ / "gyro").string();
  const std::string err = (dir_ / "stderr.txt").string();
  const std::string cmd = "cd '" + dir_.string() +
                          "' && '" GYROGATE_BINARY_DIR
                          "/calib/gyrocal' simulate --scenario constant --rate 15 --samples 300 "
                          "--preset stim300 --seed 4 --out rec.csv --pty '" +
                          link + "' --format stim300_rate_acc_incl_temp --reader-timeout 60 2> '" +
                          err + "'";
  FILE* out = ::popen(cmd.c_str(), "r");
  ASSERT_NE(out, nullptr);
  std::array<char, 512> line{};
  while (std::fgets(line.data(), line.size(), out) != nullptr) {
    if (std::string(line.data()).rfind("gyrocal: streaming on ", 0) == 0) break;
  }
  const auto layout = gyrogate::protocol::find_frame_preset("stim300_rate_acc_incl_temp");
  ASSERT_TRUE(layout.has_value());
  gyrogate::protocol::FrameDecoder decoder(*layout);
  std::vector<gyrogate::protocol::GyroSample> samples;
  read_until_hangup(link, decoder, samples);
  const int status = ::pclose(out);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read(err);
  EXPECT_NE(read(err).find("gyrocal: streamed 300 frames (17700 bytes) in "), std::string::npos)
      << read(err);
  EXPECT_EQ(decoder.counters().good_frames, 300u);
  EXPECT_EQ(decoder.counters().bytes_skipped, 0u);
  std::ifstream csv(dir_ / "rec.csv");
  auto rec = gyrogate::protocol::read_recording(csv, "rec.csv");
  ASSERT_TRUE(rec.ok()) << rec.error().message();
  ASSERT_EQ(samples.size(), rec.value().size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_TRUE(samples[i].status_ok) << i;
    EXPECT_NEAR(samples[i].temp_degC, rec.value().temp_degC[i], 0.5 / 256) << i;
    EXPECT_NEAR(samples[i].rate_z_dps, rec.value().raw_z_dps[i], 0.5 / 16384) << i;
  }
}

TEST_F(GyrocalCli, StreamingOptionsAreChecked) {
  CommandRun r = gyrocal(
      "simulate --scenario constant --samples 10 --stream /nonexistent/tty0 "
      "--format stim300_rate");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("/nonexistent/tty0: open("), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(ENOENT)"), std::string::npos) << r.output;
  r = gyrocal("simulate --scenario constant --samples 10 --pty gyro --format stim301");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("unknown frame preset 'stim301'"), std::string::npos) << r.output;
  r = gyrocal("simulate --scenario constant --samples 10 --pty gyro");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--format: is required with --stream/--pty"), std::string::npos)
      << r.output;
  r = gyrocal("simulate --scenario constant --samples 10 --out x.csv --realtime");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--realtime: needs --stream or --pty"), std::string::npos) << r.output;
  r = gyrocal("simulate --pty gyro --format stim300_rate");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("use --scenario constant or static"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(fs::symlink_status(dir_ / "gyro")));
}

}  // namespace
