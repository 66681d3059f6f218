// The held-out table: the raw gyro and a method with a known error and a known delay on a
// synthetic sine recording with a floor column; the ratio, the lag and the markdown by value.
#include "calib/evaluation/heldout_table.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace gyrogate::calib {
namespace {

using ::testing::HasSubstr;

// Two axes at 1 kHz: reference 10 sin(2 pi 10 t) and -10 sin(...), raw = reference + floor,
// floor = +-0.1 alternating (MSE 0.01).
HeldOutRecording sine_recording() {
  HeldOutRecording h;
  h.name = "heldout-sine-10hz";
  h.sine_hz = held_out_sine_hz(h.name);
  protocol::Recording& r = h.recording;
  r.has_reference = r.has_floor = true;
  for (int i = 0; i < 2000; ++i) {
    const double t = i / 1000.0;
    const double ref = 10.0 * std::sin(2.0 * std::numbers::pi * 10.0 * t);
    const double floor = (i % 2 == 0) ? 0.1 : -0.1;
    r.time_s.push_back(t);
    r.temp_degC.push_back(25.0);
    r.ref_x_dps.push_back(ref);
    r.ref_y_dps.push_back(-ref);
    r.floor_x_dps.push_back(floor);
    r.floor_y_dps.push_back(floor);
    r.raw_x_dps.push_back(ref + floor);
    r.raw_y_dps.push_back(-ref + floor);
  }
  return h;
}

// The raw rates two samples late, plus 0.2: MSE over the floor well above 1, lag 2.
HeldOutMethod late_method() {
  return {"late", [](const protocol::Recording& r) -> Expected<std::vector<std::vector<double>>> {
            std::vector<std::vector<double>> out;
            for (std::size_t a = 0; a < r.axis_count(); ++a) {
              const auto& raw = r.raw_dps(a);
              std::vector<double> o(raw.size());
              for (std::size_t i = 0; i < raw.size(); ++i) o[i] = raw[i < 2 ? 0 : i - 2] + 0.2;
              out.push_back(std::move(o));
            }
            return out;
          }};
}

TEST(HeldOutTable, RawSitsAtTheFloorWithoutLagAndALateMethodShowsItsLag) {
  const auto rows = held_out_table({sine_recording()}, {raw_method(), late_method()});
  ASSERT_TRUE(rows) << rows.error().message();
  ASSERT_EQ(rows.value().size(), 4U);  // 2 axes x 2 methods
  const HeldOutRow& raw_x = rows.value()[0];
  EXPECT_EQ(raw_x.method, "raw");
  EXPECT_EQ(raw_x.axis, 0U);
  EXPECT_NEAR(raw_x.floor_mse_dps2, 0.01, 1e-12);
  EXPECT_NEAR(raw_x.mse_over_floor, 1.0, 1e-9);
  ASSERT_TRUE(raw_x.lag_samples);
  EXPECT_NEAR(*raw_x.lag_samples, 0.0, 0.01);
  const HeldOutRow& late_y = rows.value()[3];
  EXPECT_EQ(late_y.method, "late");
  EXPECT_EQ(late_y.axis, 1U);
  EXPECT_GT(late_y.mse_over_floor, 10.0);
  ASSERT_TRUE(late_y.lag_samples);
  EXPECT_NEAR(*late_y.lag_samples, 2.0, 0.05);
}

TEST(HeldOutTable, MarkdownHasOneTablePerRecordingWithRatiosAndLags) {
  const auto rows = held_out_table({sine_recording()}, {raw_method(), late_method()});
  ASSERT_TRUE(rows);
  const std::string md = held_out_markdown(rows.value());
  EXPECT_THAT(md, HasSubstr("heldout-sine-10hz (floor MSE x 0.01 (deg/s)^2, y 0.01 (deg/s)^2)"));
  EXPECT_THAT(md, HasSubstr("| method | x: MSE / floor | x: lag [samples] | y: MSE / floor | "
                            "y: lag [samples] |"));
  EXPECT_THAT(md, HasSubstr("| raw | 1 | 0.00 | 1 | 0.00 |"));
  EXPECT_THAT(md, HasSubstr("| late | "));
}

TEST(HeldOutTable, TheThermalRampShowsHowFarTheMeanErrorDrifts) {
  HeldOutRecording h;
  h.name = "heldout-thermal-ramp";
  protocol::Recording& r = h.recording;
  r.has_reference = r.has_floor = true;
  for (int i = 0; i < 1000; ++i) {
    const double floor = (i % 2 == 0) ? 0.1 : -0.1;
    r.time_s.push_back(i / 1000.0);
    r.temp_degC.push_back(5.0 + 0.04 * i);
    r.ref_x_dps.push_back(0.0);
    r.ref_y_dps.push_back(0.0);
    r.floor_x_dps.push_back(floor);
    r.floor_y_dps.push_back(floor);
    r.raw_x_dps.push_back(floor + 0.001 * i);  // the bias drifts with the temperature
    r.raw_y_dps.push_back(floor);
  }
  const HeldOutMethod floor_only{
      "floor-only",
      [](const protocol::Recording& rec) -> Expected<std::vector<std::vector<double>>> {
        return std::vector<std::vector<double>>{rec.floor_x_dps, rec.floor_y_dps};
      }};
  const auto rows = held_out_table({h}, {raw_method(), floor_only});
  ASSERT_TRUE(rows) << rows.error().message();
  // Mean over samples 900..999 minus over 0..99: 0.9495 - 0.0495.
  EXPECT_NEAR(rows.value()[0].mean_error_drift_dps, 0.9, 1e-12);  // raw, x
  EXPECT_NEAR(rows.value()[1].mean_error_drift_dps, 0.0, 1e-12);  // floor-only, x
  EXPECT_NEAR(rows.value()[2].mean_error_drift_dps, 0.0, 1e-12);  // raw, y
  const std::string md = held_out_markdown(rows.value());
  EXPECT_THAT(md, HasSubstr("x: mean error drift [deg/s] |"));
  EXPECT_THAT(md, HasSubstr("| raw | "));
  EXPECT_THAT(md, HasSubstr(" | 0.9 | "));
}

TEST(HeldOutTable, ErrorsNameTheRecordingAndTheMethod) {
  HeldOutMethod wrong{
      "one-axis", [](const protocol::Recording& r) -> Expected<std::vector<std::vector<double>>> {
        return std::vector<std::vector<double>>{r.raw_x_dps};
      }};
  const auto rows = held_out_table({sine_recording()}, {wrong});
  ASSERT_FALSE(rows);
  EXPECT_THAT(rows.error().message(), HasSubstr("heldout-sine-10hz: one-axis"));
  EXPECT_THAT(rows.error().message(), HasSubstr("gave 1 axes for a recording of 2"));
  EXPECT_FALSE(held_out_sine_hz("heldout-steps"));
}

}  // namespace
}  // namespace gyrogate::calib
