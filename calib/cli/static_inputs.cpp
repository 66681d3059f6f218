#include "calib/cli/static_inputs.hpp"

#include <utility>

#include "base/axes.hpp"
#include "calib/cli/model_option.hpp"
#include "calib/evaluation/model_evaluation.hpp"

namespace gyrogate::calib {

Expected<StaticInputs> read_static_inputs(const std::string& recording,
                                          const ReadingOptions& reading,
                                          const std::string& model_path, std::FILE* err) {
  auto model = load_model_option(model_path);
  if (!model) return model.error();
  auto read = read_static_recording(recording, reading);
  if (!read) return read.error();
  if (model.value() && read.value().recording.temp_degC.empty()) {
    return Error{recording, "--model needs the temperature column (--columns temp=...)"};
  }
  StaticInputs in{std::move(model).value(), std::move(read).value(), {}};
  if (in.model) {
    const ImportedRecording& r = in.recording.recording;
    std::vector<std::vector<double>> raw;
    for (std::size_t a = 0; a < 3 && r.has_axis[a]; ++a) raw.push_back(r.rate_dps[a]);
    for (std::size_t a = raw.size(); a < 3; ++a) {
      if (r.has_axis[a]) {
        return Error{recording, "--model needs the axes x, y(, z) in order; axis " +
                                    std::string(axis_name(a)) + " follows a missing one"};
      }
    }
    std::vector<std::string> raw_axes;
    // An imported CSV carries no accelerometer columns: residuals that take them are skipped.
    auto c = compensate_axes(*in.model, raw, r.temp_degC, {}, &raw_axes);
    if (!c) return Error{model_path + ": " + c.error().where, c.error().what};
    for (const std::string& axis : raw_axes) {
      // As the gateway: an axis without a model is passed raw, with a warning.
      std::fprintf(err,
                   "gyrocal: warning: model file %s has no model for axis %s: %s is analysed "
                   "uncompensated (after = before), as the gateway publishes it\n",
                   model_path.c_str(), axis.c_str(), axis.c_str());
    }
    for (std::size_t a = 0; a < c.value().size(); ++a) in.compensated[a] = std::move(c.value()[a]);
  }
  return in;
}

}  // namespace gyrogate::calib
