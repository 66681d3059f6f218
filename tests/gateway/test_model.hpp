// A small trained model file for the gateway's tests: axis x with a 2-tap delay line (so that a
// wrong sample order or a stale delay line changes the output), axis y with one tap; both fitted
// to a gyro error of scale factor, bias and a small non-linearity over +-40 deg/s (and, in
// test_model_file_xyz(), axis z with one tap). test_gyro_model_file(): a schema-2 model of
// three axes from known coefficients.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "model/elm.hpp"
#include "model/model_file.hpp"
#include "model/training/dataset.hpp"
#include "model/training/elm_training.hpp"

namespace gyrogate::testing {

inline model::ElmModel train_test_axis(int delay_taps, double scale, double bias_dps) {
  const int n = 400;
  model::training::Dataset data;
  data.inputs.resize(n, delay_taps);
  data.targets.resize(n);
  for (int i = 0; i < n; ++i) {
    const double raw = -40.0 + 80.0 * i / (n - 1);
    for (int k = 0; k < delay_taps; ++k) data.inputs(i, k) = raw - 0.1 * k;
    data.targets(i) = scale * raw + bias_dps + 0.0005 * raw * raw;
  }
  model::InputLayout layout;
  layout.delay_taps = delay_taps;
  model::training::ElmSpec spec;
  spec.hidden_neurons = 12;
  spec.seed = 7;
  auto m = model::training::train_elm(data, layout, spec);
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message());
  return std::move(m).value();
}

inline model::AxisModelFile test_model_file() {
  model::AxisModelFile file;
  model::AxisModel x;
  x.axis = "x";
  x.elm = train_test_axis(2, 0.98, 0.05);
  x.training.method = "test-elm-k2";
  model::AxisModel y;
  y.axis = "y";
  y.elm = train_test_axis(1, 1.01, -0.03);
  y.training.method = "test-elm-k1";
  file.axes = {x, y};
  return file;
}

// test_model_file() with a model for z too (one tap, its own error).
inline model::AxisModelFile test_model_file_xyz() {
  model::AxisModelFile file = test_model_file();
  model::AxisModel z;
  z.axis = "z";
  z.elm = train_test_axis(1, 0.97, 0.08);
  z.training.method = "test-elm-z";
  file.axes.push_back(z);
  return file;
}

// A schema-2 model (model/gyro_model.hpp) of x, y, z from known coefficients: a linear stage
// with temperature-free biases, cross-axis coupling and a quadratic term; residual ELMs on x
// (inputs: x with 2 taps and y, so that the sample order and the other axis matter) and on z
// (z alone); y has the linear stage only. Trained envelope: +-40 deg/s on every axis, no
// temperature (the STIM300 rate datagram has none).
inline model::GyroModelFile test_gyro_model_file(bool trained_only_on_constant_rates = false) {
  model::GyroModelFile f;
  f.axis_names = {"x", "y", "z"};
  model::GyroModel& m = f.model;
  m.linear = model::LinearStage::identity(3);
  m.linear.bias_dps[0][0] = 0.05;
  m.linear.bias_dps[1][0] = -0.03;
  m.linear.bias_dps[2][0] = 0.08;
  m.linear.scale_matrix = {{{1.02, 0.004, -0.002}, {0.003, 0.99, 0.001}, {-0.001, 0.006, 1.01}}};
  m.linear.quadratic_per_dps = {2e-4, 0.0, -1e-4};
  const auto residual = [](std::array<int, 3> taps, double amplitude) {
    model::ResidualElm r;
    r.inputs.rate_taps = taps;
    const int d = r.inputs.dimension();
    model::training::Dataset data;
    data.inputs.resize(300, d);
    data.targets.resize(300);
    for (int i = 0; i < 300; ++i) {
      for (int j = 0; j < d; ++j) data.inputs(i, j) = -40.0 + 80.0 * ((i * (j + 3)) % 300) / 299.0;
      data.targets(i) = amplitude * std::sin(data.inputs(i, 0) / 12.0);
    }
    model::training::ElmSpec spec;
    spec.hidden_neurons = 8;
    spec.seed = 5;
    spec.activation = model::Activation::improved(2.0, 0.1, 1.0);
    auto elm = model::training::train_elm(data, r.inputs.flat_layout(), spec);
    EXPECT_TRUE(elm.ok()) << (elm.ok() ? "" : elm.error().message());
    r.elm = std::move(elm).value();
    return r;
  };
  m.residual[0] = residual({2, 1, 0}, 0.2);
  m.residual[2] = residual({0, 0, 1}, 0.1);
  m.envelope.axes = 3;
  m.envelope.rate_range_dps = {model::SeenRange{-40.0, 40.0}, model::SeenRange{-40.0, 40.0},
                               model::SeenRange{-40.0, 40.0}};
  f.trained_only_on_constant_rates = trained_only_on_constant_rates;
  f.training.method = "test-gyro-v2";
  f.training.samples = 300;
  EXPECT_TRUE(m.validate().ok());
  return f;
}

}  // namespace gyrogate::testing
