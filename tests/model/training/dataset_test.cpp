#include "model/training/dataset.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace gyrogate::model::training {
namespace {

TEST(Dataset, DelayTapsRepeatTheFirstSampleAndRangesKeepTheirHistory) {
  const std::vector<double> raw = {1, 2, 3, 4, 5};
  const std::vector<double> temp = {20, 21, 22, 23, 24};
  const std::vector<double> ref = {10, 20, 30, 40, 50};
  InputLayout layout;
  layout.delay_taps = 3;
  layout.temperature = true;
  const AxisSeries all{raw, temp, ref};
  const Dataset d = make_dataset(std::span(&all, 1), layout).value();
  ASSERT_EQ(d.inputs.rows(), 5);
  ASSERT_EQ(d.inputs.cols(), 4);
  EXPECT_EQ(d.inputs.row(0), Eigen::RowVector4d(1, 1, 1, 20));
  EXPECT_EQ(d.inputs.row(1), Eigen::RowVector4d(2, 1, 1, 21));
  EXPECT_EQ(d.inputs.row(4), Eigen::RowVector4d(5, 4, 3, 24));
  EXPECT_EQ(d.targets(4), 50);
  // Rows 3..4 only, with taps from before the range.
  const AxisSeries tail{raw, temp, ref, 3, 5};
  const Dataset t = make_dataset(std::span(&tail, 1), layout).value();
  ASSERT_EQ(t.inputs.rows(), 2);
  EXPECT_EQ(t.inputs.row(0), Eigen::RowVector4d(4, 3, 2, 23));
}

TEST(Dataset, StacksSeriesInOrder) {
  const std::vector<double> a = {1, 2}, b = {7, 8, 9};
  const std::vector<AxisSeries> s = {{a, {}, a}, {b, {}, b}};
  const Dataset d = make_dataset(s, InputLayout{}).value();
  ASSERT_EQ(d.size(), 5);
  EXPECT_EQ(d.inputs(2, 0), 7);
  EXPECT_EQ(d.targets(4), 9);
}

TEST(Dataset, ErrorsNameTheSeriesAndTheSample) {
  const std::vector<double> raw = {1, NAN, 3};
  const std::vector<double> ref = {1, 2, 3};
  const std::vector<double> short_ref = {1, 2};
  const AxisSeries nan_series{raw, {}, ref};
  EXPECT_EQ(make_dataset(std::span(&nan_series, 1), InputLayout{}).error().message(),
            "series[0].sample[1]: not a finite number");
  const AxisSeries mismatch{ref, {}, short_ref};
  EXPECT_EQ(make_dataset(std::span(&mismatch, 1), InputLayout{}).error().where, "series[0]");
  InputLayout with_temp;
  with_temp.temperature = true;
  const AxisSeries no_temp{ref, {}, ref};
  EXPECT_NE(make_dataset(std::span(&no_temp, 1), with_temp).error().what.find("temperature"),
            std::string::npos);
  const AxisSeries empty{ref, {}, ref, 2, 2};
  EXPECT_EQ(make_dataset(std::span(&empty, 1), InputLayout{}).error().what, "no samples selected");
  InputLayout bad;
  bad.delay_taps = 65;
  EXPECT_EQ(make_dataset(std::span(&no_temp, 1), bad).error().where, "delay_taps");
}

}  // namespace
}  // namespace gyrogate::model::training
