// `gyrocal demo` in small (few PSO iterations, a short static run, no report): it writes the
// three-axis model the live gateway runs, with a model for x, y and z, and prints z's figures.
#include "calib/cli/demo.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "model/model_file.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::calib {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Demo, WritesTheThreeAxisModelOfTheLiveGateway) {
  DemoOptions o;
  o.out_dir = fs::path(GYROGATE_BINARY_DIR) / "test-output" / "demo-small";
  fs::remove_all(o.out_dir);
  o.pso_iterations = 2;
  o.static_seconds = 5.0;
  o.report = false;
  std::ostringstream out;
  auto summary = run_demo(o, out);
  ASSERT_TRUE(summary.ok()) << summary.error().message();
  EXPECT_EQ(summary.value().three_axis_model, o.out_dir / "model-stim300-ours.json");

  auto file = model::parse_axis_model_file(read(summary.value().three_axis_model));
  ASSERT_TRUE(file.ok()) << file.error().message();
  ASSERT_EQ(file.value().axes.size(), 3u);
  EXPECT_EQ(file.value().axes[2].axis, "z");
  EXPECT_EQ(file.value().axes[2].elm->layout.delay_taps, 8);  // our variant
  // The paper's models keep two axes.
  auto paper = model::parse_axis_model_file(read(summary.value().ours_model));
  ASSERT_TRUE(paper.ok()) << paper.error().message();
  EXPECT_EQ(paper.value().axes.size(), 2u);

  // The three-axis recordings it trained on.
  std::ifstream csv(o.out_dir / "recordings" / "stim300" / "rate_m20.csv");
  auto rec = protocol::read_recording(csv, "rate_m20.csv");
  ASSERT_TRUE(rec.ok()) << rec.error().message();
  EXPECT_TRUE(rec.value().has_z);

  const std::string text = out.str();
  EXPECT_THAT(text, HasSubstr("== 5. A three-axis gyro, our variant per axis on the paper's runs "
                              "(gyro preset 'stim300', seed 1)"));
  EXPECT_THAT(text, HasSubstr("| z | rate_m20 | 2201 | "));
  EXPECT_THAT(text, HasSubstr("| z | moving | 20000 | "));
  EXPECT_THAT(text, HasSubstr("model-stim300-ours.json (ours v1, x, y and z"));
  EXPECT_THAT(text, HasSubstr("model-stim300-ours-v2.json (ours v2 of the STIM300 preset: the "
                              "live gateway's)"));
  EXPECT_EQ(summary.value().live_model, o.out_dir / "model-stim300-ours-v2.json");

  // Issue 15, held-out dynamics: every method, tuned on the calibration run, on the
  // held-out recordings against the floor, written beside the schema-2 model it trained.
  EXPECT_THAT(text, HasSubstr("== 6. Held-out dynamics"));
  EXPECT_THAT(text, HasSubstr("gyro preset 'mpu6000'"));
  EXPECT_FALSE(read(o.out_dir / "heldout-mpu6000.md").empty());
  const std::string heldout = read(o.out_dir / "heldout-stim300.md");
  for (const char* name :
       {"heldout-sine-1hz", "heldout-sine-10hz", "heldout-steps", "heldout-chirp", "heldout-ramp",
        "heldout-one-axis", "heldout-two-axes", "heldout-outside-range", "heldout-thermal-ramp",
        "heldout-shocks", "heldout-vibration-60hz", "heldout-vibration-120hz",
        "heldout-vibration-200hz", "heldout-broadband"}) {
    EXPECT_THAT(heldout, HasSubstr(std::string(name) + " (floor MSE x ")) << name;
  }
  for (const char* method : {"| raw |", "| improved ELM (paper) |", "| ELM (sigmoid) |",
                             "| Kalman |", "| wavelet |", "| ours |"}) {
    EXPECT_THAT(heldout, HasSubstr(method));
  }
  EXPECT_THAT(heldout, HasSubstr("x: lag [samples]"));
  auto v2 = model::parse_gyro_model_file(read(o.out_dir / "model-stim300-ours-v2.json"));
  ASSERT_TRUE(v2.ok()) << v2.error().message();
  EXPECT_EQ(v2.value().axis_names, (std::vector<std::string>{"x", "y", "z"}));
  EXPECT_FALSE(v2.value().trained_only_on_constant_rates);
}

}  // namespace
}  // namespace gyrogate::calib
