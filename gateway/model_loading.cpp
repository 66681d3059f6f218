#include "gateway/model_loading.hpp"

#include <spdlog/fmt/fmt.h>

#include "base/axes.hpp"

namespace gyrogate::gateway {

PathModels path_models(const ModelStore& store) {
  return {{store.compensator(axis_name(0)), store.compensator(axis_name(1)),
           store.compensator(axis_name(2))},
          store.gyro_compensator()};
}

std::vector<ModelLogLine> model_load_report(const ModelStore& store,
                                            const protocol::FrameLayout& frame, bool compensation,
                                            const std::string& file) {
  std::vector<ModelLogLine> lines;
  const auto info = [&lines](std::string text) { lines.push_back({false, std::move(text)}); };
  const auto warn = [&lines](std::string text) { lines.push_back({true, std::move(text)}); };
  info(fmt::format("model loaded: {} (generation {}){}", store.identity(), store.generation(),
                   compensation ? "" : "; compensation is off"));
  if (store.trained_only_on_constant_rates()) {
    warn(fmt::format(
        "model file {} was trained on constant rates only (\"trained_only_on_constant_rates\": "
        "true): it has never seen motion, and on a moving platform its errors may exceed the raw "
        "gyro's; train it on recordings with motion about every axis",
        file));
  }
  const model::GyroModelFile* g = store.gyro_file();
  if (g != nullptr && frame.field_for(protocol::FrameFieldRole::kTemperature) == nullptr &&
      (g->model.linear.bias_degree > 0 || g->model.envelope.has_temperature ||
       g->model.linear.scale_temp_per_degC != decltype(g->model.linear.scale_temp_per_degC){})) {
    warn(fmt::format(
        "the gyro's frames carry no temperature, but model file {} has temperature terms: they "
        "are evaluated at its reference temperature, {} degC (a gyro far from it keeps that part "
        "of its bias)",
        file, g->model.linear.reference_temp_degC));
  }
  if (g != nullptr) {
    // What each axis' residual network takes (the residuals at work on the data path).
    if (g->model.linear.uses_acceleration()) {
      info("model: linear stage with an acceleration sensitivity (on acc_x, acc_y, acc_z)");
    }
    for (std::size_t a = 0; a < g->axis_names.size(); ++a) {
      const auto& r = g->model.residual[a];
      info(fmt::format("model axis {}: {}", g->axis_names[a],
                       r ? "residual network (L = " + std::to_string(r->elm.hidden_neurons()) +
                               ") on " + r->inputs.describe(g->axis_names)
                         : std::string("lead filter and linear stage, no residual network")));
    }
  }
  if (g != nullptr && g->model.needs_acceleration() &&
      frame.field_for(protocol::FrameFieldRole::kAccX) == nullptr) {
    warn(fmt::format(
        "the gyro's frames carry no accelerations, but model file {} has residual networks that "
        "take them: those are skipped and the output is the lead filter and linear stage's (as "
        "outside the trained envelope; Modbus status bit 9); use a frame layout with the "
        "accelerometer (e.g. stim300_rate_acc_temp)",
        file));
  }
  if (g != nullptr && g->model.linear.uses_acceleration() &&
      frame.field_for(protocol::FrameFieldRole::kAccX) == nullptr) {
    warn(fmt::format(
        "the gyro's frames carry no accelerations, but model file {}'s linear stage has an "
        "acceleration sensitivity: it is left out and the stage is the one at its calibration's "
        "rest attitude (a tilted or shaken gyro keeps that part of its bias); use a frame layout "
        "with the accelerometer (e.g. stim300_rate_acc_temp)",
        file));
  }
  if (frame.field_for(protocol::FrameFieldRole::kRateZ) != nullptr &&
      !store.has_axis(axis_name(2))) {
    warn(
        "the model file has no model for z (a two-axis model): z is published uncompensated "
        "(Modbus status bit 11)");
  }
  return lines;
}

}  // namespace gyrogate::gateway
