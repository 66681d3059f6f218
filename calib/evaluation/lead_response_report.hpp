// What a schema-2 model's lead filter does to a servo loop, per axis, as gyrocal train and
// evaluate --model print it: on the sensor the training identified (model/sensor_dynamics.hpp),
// the raw and compensated step response (overshoot, 10-90 % rise, delay to 50 %, 2 % settling),
// the magnitude at the vibration frequencies 60, 120 and 200 Hz, the band flat within the gain
// contract, the largest gain up to Nyquist, the group delay and the lag at 10 Hz
// (model/training/lead_response.hpp). An axis without an identified sensor says so.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "model/gyro_model.hpp"
#include "model/training/lead_response.hpp"

namespace gyrogate::calib {

// Lines of text, one block per axis (axis_names[a] for axis a), each line ending in '\n'.
[[nodiscard]] std::string lead_response_text(
    const model::LeadFilter& lead, const std::vector<std::string>& axis_names,
    const model::training::ResponseContracts& contracts = {});

// Markdown: one table, a row per axis.
[[nodiscard]] std::string lead_response_markdown(
    const model::LeadFilter& lead, const std::vector<std::string>& axis_names,
    const model::training::ResponseContracts& contracts = {});

// An array, an object per axis (keys in docs/formats.md, "gyrocal evaluate --model").
[[nodiscard]] nlohmann::json lead_response_json(
    const model::LeadFilter& lead, const std::vector<std::string>& axis_names,
    const model::training::ResponseContracts& contracts = {});

}  // namespace gyrogate::calib
